"""The virtual best of ``nspmr report --paired`` (evaluation/paired.py), on a hand-made
bench database: every run typed in, so each figure of the table is known in advance."""

from __future__ import annotations

import json
import sqlite3

import pytest

from nspmr.cli import main
from nspmr.evaluation import paired
from nspmr.evaluation.bench import schema

# (planner, options, map, row, status, length, optimum, planning s, steps)
RUNS = [
    # row 0: both reach, field-dstar shorter -> its run
    ("dstar-lite", {"rays": 8}, "m", 0, "reached", 12.0, 10.0, 0.2, 20),
    ("field-dstar", {"rays": 8}, "m", 0, "reached", 11.0, 10.0, 0.8, 20),
    # row 1: only dstar-lite reaches -> its run
    ("dstar-lite", {"rays": 8}, "m", 1, "reached", 15.0, 10.0, 0.1, 10),
    ("field-dstar", {"rays": 8}, "m", 1, "collision", 3.0, 10.0, 0.4, 10),
    # row 2: equal lengths -> dstar-lite's (the tie rule)
    ("dstar-lite", {"rays": 8}, "m", 2, "reached", 13.0, 10.0, 0.3, 30),
    ("field-dstar", {"rays": 8}, "m", 2, "reached", 13.0, 10.0, 0.9, 30),
    # row 3: field-dstar alone ran it -> not in the virtual best
    ("field-dstar", {"rays": 8}, "m", 3, "reached", 10.0, 10.0, 0.1, 10),
    # the default ring (72 rays): a virtual best of its own, never mixed with rays=8
    ("dstar-lite", {}, "m", 0, "reached", 10.5, 10.0, 0.2, 20),
    ("field-dstar", {}, "m", 0, "reached", 10.2, 10.0, 0.7, 20),
    # A: nspmr-m with 8 rays
    ("nspmr-m", {}, "m", 0, "reached", 11.5, 10.0, 0.05, 20),    # loses to 11.0
    ("nspmr-m", {}, "m", 1, "reached", 14.0, 10.0, 0.05, 10),    # wins against 15.0
    ("nspmr-m", {}, "m", 2, "reached", 13.05, 10.0, 0.05, 30),   # ties 13.0
    ("nspmr-m", {}, "m", 3, "reached", 10.0, 10.0, 0.05, 10),
]


def hand_made_db(path: str, runs: list | None = None) -> str:
    with sqlite3.connect(path) as c:
        c.executescript(schema.SCHEMA)
        c.execute("INSERT INTO meta VALUES ('schema_version', ?)", (str(schema.SCHEMA_VERSION),))
        c.execute("INSERT INTO experiments VALUES (1, 'e', 't', 't', '0.3.0', '3.11', 'h', "
                  "'by hand')")
        configs: dict[tuple[str, str], int] = {}
        for k, (planner, opts, mp, row, status, length, opt, ptime, steps) in enumerate(
                RUNS if runs is None else runs):
            o = json.dumps(opts, sort_keys=True)
            if (planner, o) not in configs:
                configs[(planner, o)] = len(configs) + 1
                c.execute("INSERT INTO planner_configs VALUES (?, ?, ?, ?, NULL, '0.3.0')",
                          (configs[(planner, o)], json.dumps([planner, o, None, "0.3.0"]),
                           planner, o))
            c.execute("INSERT INTO runs (experiment_id, config_id, task_key, map, row, source, "
                      "seed, reachable, status, path_length, optimal_length, steps, "
                      "planning_time_s, noise, finished_at) VALUES (1, ?, ?, ?, ?, 'x', 0, 1, ?, "
                      "?, ?, ?, ?, '{}', 't')",
                      (configs[(planner, o)], f"k{k}", mp, row, status, length, opt, steps,
                       ptime))
    return path


def test_the_virtual_best_takes_per_row_the_better_baseline_at_the_same_ring(tmp_path):
    runs = paired.load_runs(hand_made_db(str(tmp_path / "h.sqlite")))
    vb = runs["virtual-best:rays=8"]
    assert sorted(vb) == [("m", 0, ""), ("m", 1, ""), ("m", 2, "")]     # rows both ran
    assert (vb[("m", 0, "")].length, vb[("m", 0, "")].planning_s) == (11.0, 0.8)
    assert (vb[("m", 1, "")].status, vb[("m", 1, "")].length) == ("reached", 15.0)
    assert vb[("m", 2, "")].planning_s == 0.3                           # a tie: dstar-lite's
    assert list(runs["virtual-best"]) == [("m", 0, "")]
    assert runs["virtual-best"][("m", 0, "")].length == 10.2            # its own ring only
    (m,) = paired.compare(runs["nspmr-m"], vb)
    assert (m.rows, m.wins, m.ties, m.losses, m.a_ok, m.b_ok) == (3, 1, 1, 1, 3, 3)
    assert m.ratios_b == pytest.approx([1.1, 1.5, 1.3])
    assert m.step_time("b") == pytest.approx((0.8 + 0.1 + 0.3) / 60)


def test_report_paired_prints_the_virtual_best_table(tmp_path, capsys):
    db = hand_made_db(str(tmp_path / "h.sqlite"))
    assert main(["report", db, "--paired", "nspmr-m", "virtual-best:rays=8"]) == 0
    out = capsys.readouterr().out
    assert "B = `virtual-best:rays=8`" in out
    # medians of 1.15, 1.4, 1.305 and 1.1, 1.5, 1.3; planning per step 0.15 / 60 over 1.2 / 60
    assert ("| m | 3 | 3 | 3 | 1 | 1 | 1 | 1.305 [1.150, 1.400] | 1.300 [1.100, 1.500] | "
            "1.381 | 1.460 | 0.125 |") in out
    assert main(["report", db, "--paired", "nspmr-m", "virtual-best:rays=16"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "virtual-best:rays=8" in err[0]      # the known labels name it


def test_better_prefers_the_run_that_reached_then_the_shorter():
    R = paired.Run
    a, b = R("reached", 12.0, 10.0, 0.1, 1), R("reached", 11.0, 10.0, 0.2, 1)
    assert paired.better(a, b) is b and paired.better(b, a) is b
    fail = R("timeout", None, 10.0, 0.1, 1)
    assert paired.better(fail, a) is a and paired.better(a, fail) is a
    assert paired.better(fail, R("collision", 2.0, 10.0, 0.1, 1)) is fail


def test_the_goals_table_of_the_comparison_script(tmp_path):
    """benchmarks/nspmr_m_vs_baselines.py's goals (issue 23) from a hand-made database: two
    dev-map rows and a traps suite, nspmr-m ahead in length, behind in planning time."""
    import importlib.util
    import pathlib
    path = pathlib.Path(__file__).resolve().parents[2] / "benchmarks" / "nspmr_m_vs_baselines.py"
    spec = importlib.util.spec_from_file_location("nspmr_m_vs_baselines", path)
    script = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(script)
    runs = []
    for mp, row in (("a.map", 0), ("a.map", 1), ("traps-s1", 0)):
        runs += [("nspmr-m", {}, mp, row, "reached", 10.5, 10.0, 0.3, 10),
                 ("dstar-lite", {"rays": 8}, mp, row, "reached", 12.0, 10.0, 0.2, 10),
                 ("field-dstar", {"rays": 8}, mp, row, "reached", 11.0, 10.0, 0.9, 10)]
    runs.append(("nspmr-m", {}, "dynamic-s10", 0, "collision", 1.0, 10.0, 0.1, 5))
    text = script.goals(hand_made_db(str(tmp_path / "g.sqlite"), runs))
    lines = text.splitlines()

    def row(start):
        (hit,) = [x for x in lines if x.startswith("| " + start)]
        return hit

    assert row("8 rays, dev maps pooled: median ÷ opt of `nspmr-m` ≤ `virtual-best:rays=8`"
               ).endswith("| 1.050 vs 1.100 (2 paired rows) | yes |")
    assert row("8 rays vs `field-dstar:rays=8`: wins ≥ losses").endswith("| 1/1 | yes |")
    assert row("8 rays, dev maps pooled: planning per step ≤ 1/3 of `dstar-lite:rays=8`"
               ).endswith("= 1.50 | **no** |")
    assert row("8 rays, traps-s1: median of `nspmr-m`").endswith(
        "| 1.050 vs 1.100 (`field-dstar:rays=8`) | yes |")
    assert row("`nspmr-m` on the dynamic suite dynamic-s10").endswith(
        "| 0/1 = 0.0 % (collision 1) | **no** |")
