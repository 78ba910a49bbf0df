"""``nspmr bench`` and ``nspmr report``: storage, resume after SIGKILL, Dask, bad input."""

import csv
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from nspmr.evaluation import bench as b
from nspmr.cli import main
from nspmr.evaluation.report import CSV_COLUMNS, load_groups

from helpers import DEV, requires_movingai  # noqa: E402
EMPTY = (f"{DEV}/empty-16-16.map", f"{DEV}/empty-16-16-even-10.scen")
ROOM = (f"{DEV}/room-32-32-4.map", f"{DEV}/room-32-32-4-even-10.scen")


def rows(db):
    with sqlite3.connect(db) as c:
        return c.execute("SELECT task_key, status, path_length, steps FROM runs "
                         "ORDER BY task_key").fetchall()


def test_spread_takes_every_kth_row():
    assert b.spread(10, None) == list(range(10))
    assert b.spread(10, 20) == list(range(10))
    picked = b.spread(461, 50)
    assert len(picked) == 50 and picked[0] == 0 and picked[-1] == 460
    gaps = {y - x for x, y in zip(picked, picked[1:])}
    assert gaps <= {9, 10}


@requires_movingai
def test_bench_stores_runs_and_resumes(tmp_path, capsys):
    db = str(tmp_path / "r.sqlite")
    argv = ["bench", "--map", EMPTY[0], "--scen", EMPTY[1], "--planners", "nspmr,bug2",
            "--limit", "6", "--db", db, "--workers", "2", "--no-progress"]
    assert main(argv) == 0
    first = rows(db)
    assert len(first) == 12 and len({k for k, *_ in first}) == 12
    assert main(argv) == 0                     # everything is stored: nothing runs again
    assert "0 run now, 12 already stored" in capsys.readouterr().out
    assert rows(db) == first
    with sqlite3.connect(db) as c:
        (n_exp,) = c.execute("SELECT count(*) FROM experiments").fetchone()
        (n_cfg,) = c.execute("SELECT count(*) FROM planner_configs").fetchone()
        opt = c.execute("SELECT DISTINCT optimal_length FROM runs WHERE row = 0").fetchall()
    assert n_exp == 1 and n_cfg == 2
    assert opt[0][0] == pytest.approx(8.07106781)   # the .scen's own optimum


@requires_movingai
def test_report_table_csv_and_plots(tmp_path, capsys):
    db = str(tmp_path / "r.sqlite")
    assert main(["bench", "--map", ROOM[0], "--scen", ROOM[1], "--scenario", "paper-1",
                 "--planners", "nspmr,bug2", "--limit", "5", "--db", db, "--no-progress"]) == 0
    capsys.readouterr()
    out = tmp_path / "rep"
    csv_path = tmp_path / "runs.csv"
    assert main(["report", db, "--out", str(out), "--csv", str(csv_path)]) == 0
    text = capsys.readouterr().out
    assert "| room-32-32-4.map | nspmr | 5 |" in text and "| paper-1 | bug2 | 1 |" in text
    assert "| (all maps) | nspmr | 6 | 100.0 % |" in text      # pooled: each run once
    with open(csv_path) as f:
        data = list(csv.reader(f))
    assert data[0] == CSV_COLUMNS and len(data) == 1 + 12
    assert {r[0] for r in data[1:]} == {"room-32-32-4.map", "paper-1"}
    assert sorted({int(r[1]) for r in data[1:] if r[0] == "room-32-32-4.map"}) == \
        b.spread(130, 5)
    for name in ("report.md", "lengths.png", "success.png"):
        assert (out / name).stat().st_size > 300
    assert main(["report", db, "--pivot"]) == 0
    piv = capsys.readouterr().out.splitlines()
    assert piv[0] == "| map | nspmr | bug2 |"
    assert any(line.startswith("| paper-1 | 1.07 |") for line in piv)
    assert any(line.startswith("| room-32-32-4.map | 100 % / ") for line in piv)
    assert piv[-1].startswith("| (all maps) | 100 % / ")
    groups = {(g.map, g.planner): g for g in load_groups(db)}
    g = groups[("paper-1", "nspmr")]
    assert g.success == 1.0 and g.quantile(0.5) == pytest.approx(38.81 / 36.318, abs=1e-3)


def test_report_counts_a_correct_unreachable_verdict_as_success(tmp_path, capsys):
    # walled-goal is labelled unreachable by the reference planner: Bug2's
    # verdict there is the right answer, and a step limit would be a failure.
    db = str(tmp_path / "w.sqlite")
    assert main(["bench", "--scenario", "walled-goal", "--scenario", "paper-1", "-p", "bug2",
                 "--db", db, "--no-progress"]) == 0
    with sqlite3.connect(db) as c:
        labels = dict(c.execute("SELECT map, reachable FROM runs").fetchall())
    assert labels == {"walled-goal": 0, "paper-1": 1}
    groups = {g.map: g for g in load_groups(db)}
    assert groups["walled-goal"].success == 1.0 and groups["walled-goal"].ratios == []
    capsys.readouterr()
    assert main(["report", db, "--pivot"]) == 0
    assert "| walled-goal | unreachable ✓ |" in capsys.readouterr().out
    capped = str(tmp_path / "c.sqlite")
    assert main(["bench", "--scenario", "walled-goal", "-p", "bug2", "--max-steps", "20",
                 "--db", capped, "--no-progress"]) == 0
    (g,) = load_groups(capped)
    assert g.success == 0.0 and g.statuses == {"step_limit": 1}


@requires_movingai
def test_sigkill_halfway_then_resume_gives_one_row_per_run(tmp_path):
    db = str(tmp_path / "k.sqlite")
    argv = [sys.executable, "-m", "nspmr", "bench", "--map", ROOM[0], "--scen", ROOM[1],
            "--planners", "nspmr,bug2", "--limit", "60", "--db", db, "--workers", "1",
            "--no-progress"]
    total = 60 * 2
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.time() + 120
        while time.time() < deadline:
            if os.path.exists(db):
                try:
                    if len(rows(db)) >= 30:
                        break
                except sqlite3.OperationalError:
                    pass
            time.sleep(0.2)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    partial = len(rows(db))
    assert 30 <= partial < total
    done = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    final = rows(db)
    assert len(final) == total
    assert len({k for k, *_ in final}) == total
    assert f"{partial} already stored" in done.stdout


@requires_movingai
def test_dask_local_cluster_gives_the_local_results(tmp_path):
    pytest.importorskip("distributed")
    tasks = b.make_tasks(b.movingai_tasks(*EMPTY, 5), [("nspmr", {}), ("bug2", {})])
    local, dask = str(tmp_path / "local.sqlite"), str(tmp_path / "dask.sqlite")
    b.bench(local, tasks, workers=2, progress=False)
    counts = b.bench(dask, tasks, workers=2, dask="local", progress=False)
    assert counts == {"total": 10, "skipped": 0, "ran": 10}
    assert rows(dask) == rows(local)


@pytest.mark.parametrize("argv, needle", [
    (["bench", "--map", EMPTY[0], "--scen", EMPTY[1], "--db", "/proc/nope/x.sqlite"],
     "does not exist"),
    (["bench", "--map", EMPTY[0], "--db", "x.sqlite"], "pairs"),
    (["bench", "--db", "x.sqlite"], "nothing to run"),
    (["bench", "--suite", "caves:3", "--db", "x.sqlite"], "KIND:COUNT"),
    (["bench", "--scenario", "paper-1", "-p", "nspmr", "-o", "bug2.standoff=1", "--db",
      "x.sqlite"], "not among --planners"),
    (["bench", "--scenario", "paper-1", "--sensor-range", "1,-2", "--db", "x.sqlite"],
     "--sensor-range"),
    (["report", "no-such.sqlite"], "no such database"),
])
def test_bench_bad_input(argv, needle, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and needle in err[0], err


@pytest.mark.parametrize("where, needle", [
    ("dir", "is a directory"),
    ("/proc/version", "not a usable SQLite database"),
    ("file-as-dir", "does not exist"),
])
def test_database_paths_that_cannot_be_written(where, needle, tmp_path, capsys):
    if where == "dir":
        db = str(tmp_path)
    elif where == "file-as-dir":
        (tmp_path / "f").write_text("x")
        db = str(tmp_path / "f" / "x.sqlite")
    else:
        db = where
    assert main(["bench", "--scenario", "paper-1", "--db", db]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and db in err[0] and needle in err[0], err


def test_suites_are_labelled_by_the_reference_planner(tmp_path):
    worlds = b.suite_tasks("indoor:3:1")
    tasks = b.make_tasks(worlds, [("bug2", {})])
    db = str(tmp_path / "s.sqlite")
    b.bench(db, tasks, workers=1, progress=False)
    with sqlite3.connect(db) as c:
        got = c.execute("SELECT map, row, reachable, optimal_length FROM runs").fetchall()
    assert {(m, r) for m, r, *_ in got} == {("indoor-s1", k) for k in range(3)}
    assert all(reach == 1 and opt > 0 for _, _, reach, opt in got)
