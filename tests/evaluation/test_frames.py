"""Results as data: Result.summary, nspmr.evaluation.frame, Parquet and the OMPL benchmark log."""

from __future__ import annotations

import importlib.util
import re
import sys

import pytest

import nspmr
from nspmr.cli import main
from nspmr.evaluation import bench as b


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    """A small database: two worlds (one unreachable), two planner configurations."""
    path = str(tmp_path_factory.mktemp("frames") / "r.sqlite")
    worlds = b.scenario_tasks("paper-1") + b.scenario_tasks("walled-goal")
    configs = [nspmr.PlannerConfig.parse("bug2"), nspmr.PlannerConfig.parse("nspmr-m")]
    tasks = b.make_tasks(worlds, configs, [None], None, [None], 1)
    b.bench(path, tasks, name="two words", workers=1, progress=False)
    return path


def test_result_summary_has_no_trajectory_and_no_events():
    r = nspmr.simulate("paper-1", "bug2")
    s = r.summary()
    assert "trajectory" not in s and "events" not in s and "believed_trajectory" not in s
    assert s["status"] == "reached" and s["path_length"] == pytest.approx(r.path_length)
    assert len(repr(s)) < 1000 < len(repr(r.to_dict()))
    assert {k for k in r.to_dict()} - set(s) == {"trajectory", "events"}


def test_frame_is_one_row_per_run(db):
    pd = pytest.importorskip("pandas")
    df = nspmr.evaluation.frame(db)
    assert isinstance(df, pd.DataFrame) and len(df) == 4
    assert set(df["planner"]) == {"bug2", "nspmr-m"} and set(df["experiment"]) == {"two words"}
    paper = df[df["map"] == "paper-1"]
    assert (paper["status"] == "reached").all()
    assert paper["ratio"].tolist() == pytest.approx(
        (paper["path_length"] / paper["optimal_length"]).tolist())
    walled = df[df["map"] == "walled-goal"]
    assert walled["ratio"].isna().all() and (walled["reachable"] == 0).all()
    assert nspmr.evaluation.frame(db, "two words").shape == df.shape
    with pytest.raises(nspmr.InputError, match="no experiment"):
        nspmr.evaluation.frame(db, "other")


def test_frame_without_pandas_names_the_extra(db, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=re.escape("pip install 'nspmr[data]'")) as e:
        nspmr.evaluation.frame(db)
    assert not isinstance(e.value, ModuleNotFoundError)


@pytest.mark.skipif(importlib.util.find_spec("pyarrow") is None, reason="pyarrow is not installed")
def test_report_parquet(db, tmp_path, capsys):
    pd = pytest.importorskip("pandas")
    out = str(tmp_path / "r.parquet")
    assert main(["report", db, "--parquet", out]) == 0
    back = pd.read_parquet(out)
    assert len(back) == 4 and list(back.columns) == list(nspmr.evaluation.frame(db).columns)


def test_report_parquet_without_an_engine_is_one_error_line(db, tmp_path, capsys, monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda n, *a: None if n in ("pyarrow", "fastparquet") else real(n, *a))
    assert main(["report", db, "--parquet", str(tmp_path / "r.parquet")]) == 2
    out, err = capsys.readouterr()
    assert err.strip().splitlines() == [f"error: {tmp_path / 'r.parquet'}: --parquet: needs a "
                                        "Parquet engine, which is not installed: pip install "
                                        "pyarrow"]
    assert out == ""                                     # refused before any work


# -- the OMPL benchmark log: a parser of the grammar OMPL documents (EBNF, "The benchmark
# logfile format" in OMPL's "How to Benchmark Planners"), strict about every line ------------

NUM = r"[-+]?(?:\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)"
WORD = r"\S+"
TYPES = ("BOOLEAN", "INTEGER", "REAL", "ENUM")     # ENUM: what OMPL's Benchmark writes for status


def parse_ompl_log(text: str) -> dict:
    lines = text.split("\n")
    assert lines[-1] == "", "the log ends with EOL"
    lines = lines[:-1]
    pos = 0

    def take(pattern: str, optional: bool = False):
        nonlocal pos
        m = re.fullmatch(pattern, lines[pos]) if pos < len(lines) else None
        if m is None:
            assert optional, f"line {pos + 1}: {lines[pos] if pos < len(lines) else 'EOF'!r} " \
                             f"does not match {pattern!r}"
            return None
        pos += 1
        return m

    def multi_line():
        take(r"<<<\|")
        body = []
        while lines[pos] != "|>>>":
            body.append(lines[pos])
            take(r".*")
        take(r"\|>>>")
        return body

    log = {}
    v = take(rf"({WORD}) version ({WORD})", optional=True)
    log["version"] = v.groups() if v else None
    log["experiment"] = take(rf"Experiment ({WORD})").group(1)
    n = take(r"(\d+) experiment properties", optional=True)
    for _ in range(int(n.group(1)) if n else 0):
        take(rf"{WORD} {WORD}={NUM}")
    log["host"] = take(rf"Running on ({WORD})").group(1)
    log["date"] = take(rf"Starting at ({WORD})").group(1)
    log["setup"] = multi_line()
    if lines[pos] == "<<<|":
        log["cpuinfo"] = multi_line()
    log["seed"] = int(take(r"(\d+) is the random seed").group(1))
    float(take(rf"({NUM}) seconds per run").group(1))
    float(take(rf"({NUM}) MB per run").group(1))
    runs = take(r"(\d+) runs per planner", optional=True)
    log["runs_per_planner"] = int(runs.group(1)) if runs else None
    float(take(rf"({NUM}) seconds spent to collect the data").group(1))
    log["enums"] = {}
    e = take(rf"({NUM}) enum type", optional=True)
    for _ in range(int(e.group(1)) if e else 0):
        name, *values = take(rf"{WORD}(?:\|{WORD})+").group(0).split("|")
        log["enums"][name] = values
    planners = int(take(r"(\d+) planners").group(1))
    log["planners"] = {}
    for _ in range(planners):
        name = take(rf"({WORD})").group(1)
        common = {}
        for _ in range(int(take(r"(\d+) common properties").group(1))):
            k, val = take(rf"(.+) = ({WORD})").groups()
            common[k] = val
        props = []
        for _ in range(int(take(r"(\d+) properties for each run").group(1))):
            pname, ptype = take(rf"(.+) ({'|'.join(TYPES)})").groups()
            props.append((pname, ptype))
        runs = []
        data = rf"(?:{NUM}|inf|nan|)"
        for _ in range(int(take(r"(\d+) runs").group(1))):
            line = take(rf"(?:{data}; )+").group(0)
            values = line.split("; ")[:-1]
            assert len(values) == len(props), line
            runs.append(dict(zip([p for p, _ in props], values)))
        take(r"\.")
        log["planners"][name] = {"common": common, "properties": props, "runs": runs}
    assert pos == len(lines), f"{len(lines) - pos} lines after the last planner"
    return log


def test_ompl_log_follows_the_grammar_and_holds_the_runs(db, tmp_path, capsys):
    out = str(tmp_path / "r.log")
    assert main(["report", db, "--ompl-log", out]) == 0
    assert f"wrote 4 runs to {out}" in capsys.readouterr().out
    log = parse_ompl_log(open(out, encoding="utf-8").read())
    assert log["version"] == ("nspmr", nspmr.__version__)
    assert log["experiment"] == "two_words" and log["runs_per_planner"] == 2
    assert log["enums"]["world"] == ["paper-1", "walled-goal"]
    statuses = log["enums"]["status"]
    assert set(log["planners"]) == {"bug2", "nspmr-m"}
    for name, p in log["planners"].items():
        assert p["common"]["planner"] == name
        assert ("status", "ENUM") in p["properties"] and ("time", "REAL") in p["properties"]
        by_world = {log["enums"]["world"][int(r["world"])]: r for r in p["runs"]}
        reached = by_world["paper-1"]
        assert statuses[int(reached["status"])] == "reached" and reached["solved"] == "1"
        assert float(reached["length ratio"]) == pytest.approx(
            float(reached["solution length"]) / float(reached["optimal length"]))
        walled = by_world["walled-goal"]
        assert statuses[int(walled["status"])] == "unreachable"
        assert walled["solved"] == "0" and walled["correct verdict"] == "1"
        assert walled["solution length"] == "" and walled["radius"] == ""


def test_ompl_log_needs_one_experiment(db, tmp_path, capsys):
    two = str(tmp_path / "two.sqlite")
    tasks = b.make_tasks(b.scenario_tasks("paper-1"), [nspmr.PlannerConfig.parse("bug2")],
                         [None], None, [None], 1)
    for name in ("a", "b"):
        b.bench(two, tasks, name=name, workers=1, progress=False)
    assert main(["report", two, "--ompl-log", str(tmp_path / "x.log")]) == 2
    assert "one experiment; choose one of a, b" in capsys.readouterr().err
    assert main(["report", two, "--ompl-log", str(tmp_path / "x.log"), "--name", "b"]) == 0
    assert parse_ompl_log(open(tmp_path / "x.log").read())["experiment"] == "b"


def test_the_grammar_parser_refuses_what_the_grammar_does_not_allow(db):
    from nspmr.evaluation.ompl_log import log_text

    good = log_text(db)
    parse_ompl_log(good)
    for broken in (good.replace("2 planners", "3 planners"),
                   good.replace("Running on", "Running at"),
                   good.replace(" runs per planner", " runs for each planner"),
                   good.replace("; \n", ";\n", 1),
                   good.replace("\n.\n", "\n", 1)):
        with pytest.raises(AssertionError):
            parse_ompl_log(broken)


def test_ompl_logs_of_one_database_share_the_world_enum(tmp_path):
    """The script keeps the first enum of each name in a database: the logs of two
    experiments over different worlds must list the same worlds, so that each run's
    index names its own world however the logs are combined."""
    from nspmr.evaluation.ompl_log import log_text

    path = str(tmp_path / "two.sqlite")
    config = [nspmr.PlannerConfig.parse("bug2")]
    for name, world in (("a", "paper-1"), ("b", "walled-goal")):
        tasks = b.make_tasks(b.scenario_tasks(world), config, [None], None, [None], 1)
        b.bench(path, tasks, name=name, workers=1, progress=False)
    logs = {name: parse_ompl_log(log_text(path, name)) for name in ("a", "b")}
    assert logs["a"]["enums"]["world"] == logs["b"]["enums"]["world"] == [
        "paper-1", "walled-goal"]
    for name, world in (("a", "paper-1"), ("b", "walled-goal")):
        (run,) = logs[name]["planners"]["bug2"]["runs"]
        assert logs[name]["enums"]["world"][int(run["world"])] == world


def test_ompl_log_setup_never_ends_early(db, tmp_path):
    """A stored command that starts like the end of the setup block (``|>>>``) is written
    so that the block still ends where the log ends it."""
    import shutil
    import sqlite3

    from nspmr.evaluation.ompl_log import log_text

    path = str(tmp_path / "odd.sqlite")
    shutil.copy(db, path)
    conn = sqlite3.connect(path)
    with conn:
        conn.execute("UPDATE experiments SET command = '|>>> 5 planners'")
    conn.close()
    log = parse_ompl_log(log_text(path))
    assert log["setup"][1] == "command: |>>> 5 planners"
    assert set(log["planners"]) == {"bug2", "nspmr-m"}
