"""``nspmr bench`` and ``nspmr report``: storage, resume after SIGKILL, Dask, bad input."""

import csv
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from helpers import DEV, requires_movingai  # noqa: E402
from nspmr.cli import main
from nspmr.evaluation import bench as b
from nspmr.evaluation.report import CSV_COLUMNS, load_groups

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
        opt = c.execute("SELECT DISTINCT optimal_length, octile_length FROM runs "
                        "WHERE row = 0").fetchall()
    assert n_exp == 1 and n_cfg == 2
    # the any-angle optimum (open map: the straight line), the .scen's octile length beside it
    assert opt == [(pytest.approx(7.810249675906654), pytest.approx(8.07106781))]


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
    for name in ("report.md", "lengths.png"):
        assert (out / name).stat().st_size > 300
    # a success figure only where some configuration fell short of 100 %
    short = any(g.success < 1 for g in load_groups(db))
    assert (out / "success.png").exists() == short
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
    assert (counts.total, counts.skipped, counts.ran, counts.elsewhere) == (10, 0, 10, 0)
    assert rows(dask) == rows(local)


@pytest.mark.parametrize("argv, needle", [
    (["bench", "--map", "tiny.map", "--scen", "tiny.scen", "--db", "/proc/nope/x.sqlite"],
     "does not exist"),
    (["bench", "--map", "tiny.map", "--db", "x.sqlite"], "pairs"),
    (["bench", "--db", "x.sqlite"], "nothing to run"),
    (["bench", "--suite", "caves:3", "--db", "x.sqlite"], "KIND:COUNT"),
    (["bench", "--scenario", "paper-1", "-p", "nspmr", "-o", "bug2.standoff=1", "--db",
      "x.sqlite"], "not among --planners"),
    (["bench", "--scenario", "paper-1", "--sensor-range", "1,-2", "--db", "x.sqlite"],
     "--sensor-range"),
    (["report", "no-such.sqlite"], "no such database"),
])
def test_bench_bad_input(argv, needle, capsys, tmp_path, monkeypatch):
    """Needs no shared data: the MovingAI files are a tiny map written here."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tiny.map").write_text("type octile\nheight 4\nwidth 4\nmap\n" + "....\n" * 4)
    (tmp_path / "tiny.scen").write_text("version 1\n0\ttiny.map\t4\t4\t0\t0\t3\t0\t3.00000000\n")
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and needle in err[0], err


@pytest.mark.parametrize("where, needle", [
    ("dir", "is a directory"),
    ("/proc/version", "cannot be opened"),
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


# -- experiments, schema, claims, timeouts (issue 10 items 4 and 11, issue 11 item 6) ---------

def _bench(db, *more, name=None):
    argv = ["bench", "--scenario", "paper-1", "--scenario", "walled-goal", "-p", "bug2",
            "--db", db, "--no-progress", "--workers", "1", *more]
    return main(argv + (["--name", name] if name else []))


def test_experiments_are_separate_and_resumes_are_recorded(tmp_path, capsys):
    db = str(tmp_path / "e.sqlite")
    assert _bench(db, name="a") == 0
    assert "2 run now, 0 already stored" in capsys.readouterr().out
    assert _bench(db, name="b") == 0                 # another experiment: runs again, in full
    assert "2 run now, 0 already stored" in capsys.readouterr().out
    capsys.readouterr()
    assert _bench(db, "--max-steps", "100000", name="a") == 2  # other tasks: refused ...
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "holds other tasks" in err[0] and "--name" in err[0], err
    assert "--extend" in err[0] and "nspmr bench --scenario paper-1" in err[0]
    assert _bench(db, "--max-steps", "100000", "--extend", name="a") == 0  # ... unless said
    capsys.readouterr()
    with sqlite3.connect(db) as c:
        per = dict(c.execute("SELECT e.name, count(*) FROM runs r JOIN experiments e "
                             "ON e.id = r.experiment_id GROUP BY e.name").fetchall())
        commands = dict(c.execute("SELECT name, command FROM experiments").fetchall())
        resumes = c.execute("SELECT e.name, r.command FROM resumes r JOIN experiments e "
                            "ON e.id = r.experiment_id").fetchall()
    assert per == {"a": 4, "b": 2}
    assert "--max-steps" not in commands["a"]        # the first command is kept
    assert len(resumes) == 1 and resumes[0][0] == "a" and "--max-steps" in resumes[0][1]
    assert main(["report", db, "--name", "b"]) == 0
    out = capsys.readouterr().out
    assert "| paper-1 | bug2 |" in out and "a/" not in out and "b/" not in out
    assert main(["report", db]) == 0                 # all experiments, each labelled
    out = capsys.readouterr().out
    assert "| paper-1 | a/bug2 |" in out and "| paper-1 | b/bug2 |" in out
    assert main(["report", db, "--name", "c"]) == 2
    assert "no experiment named 'c' (experiments: a, b)" in capsys.readouterr().err
    csv_path = str(tmp_path / "e.csv")
    assert main(["report", db, "--name", "a", "--csv", csv_path]) == 0
    with open(csv_path) as f:
        got = list(csv.DictReader(f))
    assert len(got) == 4 and {r["experiment"] for r in got} == {"a"}


def test_a_new_database_carries_its_schema_version(tmp_path):
    db = str(tmp_path / "v.sqlite")
    b.Store(db).close()
    with sqlite3.connect(db) as c:
        assert c.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone() == (
            str(b.SCHEMA_VERSION),)


# the layout nspmr 0.1 wrote (release ea8e2b4, src/nspmr/bench.py), to test the migration
V01 = """
CREATE TABLE experiments (id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE,
    created_at TEXT NOT NULL, updated_at TEXT NOT NULL, nspmr_version TEXT NOT NULL,
    python TEXT NOT NULL, host TEXT NOT NULL, command TEXT NOT NULL);
CREATE TABLE planner_configs (id INTEGER PRIMARY KEY, key TEXT NOT NULL UNIQUE,
    planner TEXT NOT NULL, options TEXT NOT NULL, sensor_range REAL);
CREATE TABLE runs (id INTEGER PRIMARY KEY,
    experiment_id INTEGER NOT NULL REFERENCES experiments(id),
    config_id INTEGER NOT NULL REFERENCES planner_configs(id), task_key TEXT NOT NULL UNIQUE,
    map TEXT NOT NULL, row INTEGER NOT NULL, source TEXT NOT NULL, seed INTEGER NOT NULL,
    reachable INTEGER, status TEXT NOT NULL, path_length REAL, optimal_length REAL,
    steps INTEGER, planning_time_s REAL, travel_time_s REAL, sensor_rays INTEGER,
    sensor_range REAL, step REAL, noise TEXT NOT NULL, wall_time_s REAL, message TEXT,
    finished_at TEXT NOT NULL);
CREATE INDEX runs_by_config ON runs (config_id, map);
"""


def test_a_0_1_database_is_migrated_and_resumes(tmp_path, capsys):
    db = str(tmp_path / "old.sqlite")
    (task,) = b.make_tasks(b.scenario_tasks("paper-1"), ["bug2"])
    with sqlite3.connect(db) as c:
        c.executescript(V01)
        c.execute("INSERT INTO experiments VALUES (1, 'bench', 't', 't', '0.1.0', '3.11', 'h', "
                  "'nspmr bench --scenario paper-1 -p bug2')")
        c.execute("INSERT INTO planner_configs VALUES (1, '[\"bug2\", \"{}\", null]', 'bug2', "
                  "'{}', NULL)")
        c.execute("INSERT INTO runs (experiment_id, config_id, task_key, map, row, source, seed, "
                  "reachable, status, path_length, steps, noise, finished_at) VALUES (1, 1, ?, "
                  "'paper-1', 0, 'paper-1', 0, 1, 'reached', 40.5, 300, '{}', 't')", (task.key,))
    assert main(["report", db]) == 0                 # read as it is
    assert "| paper-1 | bug2 | 1 |" in capsys.readouterr().out
    # the stored run is 0.1.0's: this release's runs of the same configuration do not join it
    assert main(["bench", "--scenario", "paper-1", "-p", "bug2", "--db", db,
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "0.1.0" in err and "--name" in err, err
    with sqlite3.connect(db) as c:
        assert c.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone() == (str(b.SCHEMA_VERSION),)
        assert "radius" in {r[1] for r in c.execute("PRAGMA table_info(runs)")}
        assert c.execute("SELECT nspmr_version, planner_version, path_length FROM runs"
                         ).fetchall() == [("0.1.0", "0.1.0", 40.5)]
        assert c.execute("SELECT version FROM planner_configs").fetchall() == [("0.1.0",)]


def test_a_version_2_database_gets_radius_and_trajectories(tmp_path, capsys):
    db = str(tmp_path / "v2.sqlite")
    assert main(["bench", "--scenario", "paper-1", "-p", "bug2", "--db", db, "--no-trajectories",
                 "--no-progress"]) == 0
    with sqlite3.connect(db) as c:                   # back to the layout of version 2
        c.execute("DROP TABLE trajectories")
        c.execute("ALTER TABLE runs DROP COLUMN radius")
        c.execute("UPDATE meta SET value = '2' WHERE key = 'schema_version'")
    capsys.readouterr()
    assert main(["bench", "--scenario", "paper-1", "-p", "bug2,bug1", "--db", db,
                 "--no-progress", "--extend"]) == 0
    assert "1 run now, 1 already stored" in capsys.readouterr().out
    with sqlite3.connect(db) as c:
        assert c.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone() == (str(b.SCHEMA_VERSION),)
        assert c.execute("SELECT value FROM meta WHERE key='migrated_from'").fetchone() == ("2",)
        assert c.execute("SELECT count(*) FROM trajectories").fetchone() == (1,)


def test_a_newer_or_foreign_database_is_refused_with_one_line(tmp_path, capsys):
    newer = str(tmp_path / "newer.sqlite")
    b.Store(newer).close()
    with sqlite3.connect(newer) as c:
        c.execute("UPDATE meta SET value = '99' WHERE key = 'schema_version'")
    foreign = str(tmp_path / "foreign.sqlite")
    with sqlite3.connect(foreign) as c:
        c.execute("CREATE TABLE runs (id INTEGER, athlete TEXT, km REAL)")
        c.execute("INSERT INTO runs VALUES (1, 'x', 5.0)")
    for db, needle in ((newer, "written by a newer nspmr"),
                       (foreign, "not an nspmr bench database")):
        for argv in (["report", db], ["bench", "--scenario", "paper-1", "-p", "bug2", "--db", db,
                                      "--no-progress"]):
            assert main(argv) == 2
            err = capsys.readouterr().err.strip().splitlines()
            assert len(err) == 1 and err[0].startswith(f"error: {db}: ") and needle in err[0], err


def test_a_resume_with_another_version_is_refused(tmp_path, capsys):
    db = str(tmp_path / "m.sqlite")
    assert _bench(db) == 0
    with sqlite3.connect(db) as c:
        c.execute("UPDATE runs SET nspmr_version = '0.0.9'")
        c.execute("UPDATE planner_configs SET version = '0.0.9'")
    capsys.readouterr()
    assert _bench(db) == 2
    err = capsys.readouterr().err
    assert "would mix" in err and "0.0.9" in err and "--name" in err
    with sqlite3.connect(db) as c:
        assert c.execute("SELECT count(*) FROM runs").fetchone() == (2,)
    assert _bench(db, name="new") == 0              # a new experiment is fine


def test_claims_of_live_and_dead_processes(tmp_path):
    db = str(tmp_path / "c.sqlite")
    store = b.Store(db)
    exp = store.experiment("x", "cmd")
    host = __import__("socket").gethostname()
    parent = os.getppid()
    dead, live = f"{host}:999999999:1", f"{host}:{parent}:{b.store._started(parent)}"
    reused = f"{host}:{parent}:1"                              # the pid, started another time
    assert store.claim(exp, ["k1", "k2"], me=dead) == (["k1", "k2"], 0, 0)
    assert store.claim(exp, ["k3"], me=live) == (["k3"], 0, 0)
    assert store.claim(exp, ["k4"], me=reused) == (["k4"], 0, 0)
    mine, stored, held = store.claim(exp, ["k1", "k2", "k3", "k4"])
    assert (mine, stored, held) == (["k1", "k2", "k4"], 0, 1)  # the dead ones' are taken over
    store.close()


def test_a_suite_too_big_is_refused_at_once(capsys):
    t0 = time.perf_counter()
    assert main(["bench", "--suite", "indoor:1000000000", "--db", "x.sqlite"]) == 2
    assert time.perf_counter() - t0 < 5
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: indoor:1000000000: --suite: ") and "100,000" in err
    assert main(["bench", "--suite", "indoor:100000", "--seeds", "100", "--noise",
                 "range_sigma=0.1", "--db", "x.sqlite"]) == 2
    assert "at most 2,000,000" in capsys.readouterr().err


def test_timeouts_are_stored_reported_apart_and_run_again(tmp_path, capsys):
    db = str(tmp_path / "t.sqlite")
    argv = ["bench", "--scenario", "office", "-p", "tangentbug", "--db", db, "--no-progress",
            "--workers", "1", "--timeout", "0.001"]
    assert main(argv) == 0
    assert "1 run now (1 stopped by --timeout)" in capsys.readouterr().out
    with sqlite3.connect(db) as c:
        ((status, message),) = c.execute("SELECT status, message FROM runs").fetchall()
        assert status == "timeout" and "0.001 s" in message
    assert main(["report", db]) == 0
    out = capsys.readouterr().out
    assert "| reached | timeout |" in out and "| 0 | 1 |" in out
    assert main(argv + ["--keep-timeouts"]) == 0
    assert "0 run now, 1 already stored" in capsys.readouterr().out
    assert main(argv[:-1] + ["600"]) == 0             # run again, now within its bound
    assert "1 run now, 0 already stored" in capsys.readouterr().out
    with sqlite3.connect(db) as c:
        ((status,),) = c.execute("SELECT status FROM runs").fetchall()
    assert status != "timeout"


def _session_processes(sid):
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    fields_ = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields_[3]) == sid and fields_[0] != "Z":
                out.append(int(d))
    return out


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sigkill_of_bench_leaves_no_worker_behind(tmp_path):
    db = str(tmp_path / "k.sqlite")
    argv = [sys.executable, "-m", "nspmr", "bench", "--suite", "indoor:40:3", "-p",
            "nspmr,bug2", "--db", db, "--workers", "2", "--no-progress"]
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.time() + 120
        while time.time() < deadline and len(_session_processes(proc.pid)) < 3:
            time.sleep(0.1)
        while time.time() < deadline:             # the workers are at work
            try:
                if os.path.exists(db) and len(rows(db)) >= 2:
                    break
            except sqlite3.OperationalError:
                pass
            time.sleep(0.1)
        assert len(_session_processes(proc.pid)) >= 3, "the workers never started"
        os.kill(proc.pid, signal.SIGKILL)          # the parent only
        proc.wait()
        t0 = time.time()
        while time.time() - t0 < 5 and _session_processes(proc.pid):
            time.sleep(0.1)
        left = _session_processes(proc.pid)
        assert not left, f"processes left {time.time() - t0:.1f} s after SIGKILL: {left}"
    finally:
        for pid in _session_processes(proc.pid):
            os.kill(pid, signal.SIGKILL)


@requires_movingai
def test_two_writers_share_the_work_and_print_true_counts(tmp_path):
    db = str(tmp_path / "two.sqlite")
    argv = [sys.executable, "-m", "nspmr", "bench", "--map", ROOM[0], "--scen", ROOM[1],
            "--planners", "nspmr,bug2", "--limit", "40", "--db", db, "--workers", "1",
            "--no-progress"]
    b.Store(db).close()
    procs = [subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    outs = [p.communicate(timeout=600) for p in procs]
    assert all(p.returncode == 0 for p in procs), outs
    ran = []
    for out, _ in outs:
        line = next(x for x in out.splitlines() if x.startswith("done: "))
        numbers = [int(n) for n in __import__("re").findall(r"(\d+) (?:run now|already|being|in)",
                                                            line)]
        assert sum(numbers[:-1]) == numbers[-1] == 80, line
        ran.append(numbers[0])
    assert sum(ran) == 80 and min(ran) > 0, outs
    final = rows(db)
    assert len(final) == 80 and len({k for k, *_ in final}) == 80
    with sqlite3.connect(db) as c:
        assert c.execute("SELECT count(*) FROM claims").fetchone() == (0,)


def test_shipped_files_are_written_once_per_digest(tmp_path, monkeypatch):
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    files = [("/far/away/m.map", "abc123", b"type octile\n"), ("/far/s.scen", "def456", b"v 1\n")]
    got = b.worker._materialize(files)
    assert got == {"/far/away/m.map": str(tmp_path / "nspmr-bench-abc123" / "m.map"),
                   "/far/s.scen": str(tmp_path / "nspmr-bench-def456" / "s.scen")}
    assert (tmp_path / "nspmr-bench-abc123" / "m.map").read_bytes() == b"type octile\n"
    os.utime(got["/far/s.scen"], (0, 0))
    assert b.worker._materialize(files[1:]) == {"/far/s.scen": got["/far/s.scen"]}
    assert os.stat(got["/far/s.scen"]).st_mtime == 0          # not written again


def _counting(monkeypatch, module, name, calls):
    real = getattr(module, name)

    def counted(*args, **kwargs):
        calls[name] = calls.get(name, 0) + 1
        return real(*args, **kwargs)

    monkeypatch.setattr(module, name, counted)


def test_a_worker_builds_each_world_once_and_never_checks_it_again(monkeypatch):
    import nspmr.evaluation.optimum as optimum
    import nspmr.scenarios.spec as spec
    import nspmr.scenarios.validate as validate
    from nspmr.evaluation.bench import records, worker

    worker._scenario_at.cache_clear()
    worker._optimum.cache_clear()
    records._scenario.cache_clear()
    calls: dict = {}
    for module, name in ((validate, "check_built"), (optimum, "shortest_path"),
                         (spec, "validate_placement")):
        _counting(monkeypatch, module, name, calls)
    cases = b.scenario_tasks("u-cup") + b.suite_tasks("indoor:2:3")
    tasks = b.make_tasks(cases, ["bug2", "nspmr", "bug1:standoff=0.2"], radii=(0.05,),
                         sensor_ranges=(None, 1.5), trajectories=False)
    first = {}
    for t in tasks:
        row = b.run_task(t)
        assert row["status"] == "reached", row
        first.setdefault(t.case, dict(calls))
    assert calls.get("check_built", 0) == 0            # the hand-built check is simulate's
    assert calls["shortest_path"] == len(cases)        # the optimum once per world
    # the placement is checked while a world is loaded (its first task), never after
    assert calls["validate_placement"] == list(first.values())[-1]["validate_placement"]


def test_a_bench_row_is_the_run_that_simulate_makes():
    import nspmr

    task = b.make_tasks(b.scenario_tasks("u-cup"), ["bug2:standoff=0.2"], sensor_ranges=(1.5,),
                        radii=(0.05,), max_steps=400, trajectories=False)[0]
    row = b.run_task(task)
    r = nspmr.simulate("u-cup", "bug2:standoff=0.2", sensor_range=1.5, radius=0.05,
                       max_steps=400)
    assert (row["status"], row["steps"], row["path_length"], row["sensor_range"],
            row["sensor_rays"], row["step"], row["radius"]) == \
        (r.status.value, r.steps, r.path_length, r.sensor.range, r.sensor.rays, r.step, 0.05)
    from nspmr.evaluation.optimum import shortest_path

    opt = shortest_path(nspmr.load_scenario("u-cup").with_overrides(radius=0.05))
    assert row["optimal_length"] == opt.length
