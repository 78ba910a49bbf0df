"""Stored trajectories: ``bench`` keeps each run's path, ``nspmr show`` draws it again."""

import csv
import json
import sqlite3

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from nspmr.api import load_scenario, simulate
from nspmr.cli import main
from nspmr.evaluation import bench as b
from nspmr.evaluation import trajectories as tr
from nspmr.evaluation.report import CSV_COLUMNS


def run_ids(db):
    with sqlite3.connect(db) as c:
        return {(m, p): i for i, m, p in c.execute(
            "SELECT r.id, r.map, c.planner FROM runs r JOIN planner_configs c "
            "ON c.id = r.config_id")}


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("show") / "b.sqlite")
    assert main(["bench", "--scenario", "paper-1", "--suite", "dynamic:1:2",
                 "--planners", "nspmr,bug2", "--db", path, "--workers", "1",
                 "--no-progress"]) == 0
    return path


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, st.integers(0, 300),
              elements=st.floats(allow_nan=False, allow_infinity=False, width=64)))
def test_pack_round_trip_is_exact(values):
    back = tr.unpack(tr.pack(values), len(values))
    assert back.tobytes() == values.astype("<f8").tobytes()


def test_stored_run_is_the_run(db):
    ids = run_ids(db)
    fresh = simulate("paper-1", "bug2")
    r, scen = b.load_run(db, ids[("paper-1", "bug2")])
    assert r.trajectory == fresh.trajectory            # exact, every vertex
    assert r.times == fresh.times
    assert [e.to_dict() for e in r.events] == [e.to_dict() for e in fresh.events]
    assert (r.status, r.steps, r.path_length) == (fresh.status, fresh.steps, fresh.path_length)
    assert scen.name == "paper-1" and scen.obstacles == load_scenario("paper-1").obstacles


def test_show_draws_what_run_draws(db, tmp_path, capsys):
    from nspmr.viz.plots import plot_runs

    ids = run_ids(db)
    shown, ran = tmp_path / "show.png", tmp_path / "run.png"
    assert main(["show", db, str(ids[("paper-1", "nspmr")]), "--plot", str(shown)]) == 0
    assert main(["run", "paper-1", "-p", "nspmr", "--plot", str(ran)]) == 0
    out = capsys.readouterr()
    assert f"run {ids[('paper-1', 'nspmr')]}: nspmr on paper-1: reached" in out.out
    assert f"wrote {shown}" in out.err
    assert shown.read_bytes() == ran.read_bytes()      # the Agg PNG is deterministic
    # and the drawn path's vertices are the run's own
    r, scen = b.load_run(db, ids[("paper-1", "nspmr")])
    fig = plot_runs(scen, [r])
    line = next(ln for ln in fig.axes[0].lines if ln.get_label().startswith("nspmr:"))
    assert np.array_equal(line.get_xydata(), np.asarray(simulate("paper-1", "nspmr").trajectory))


def test_show_animates_a_moving_world(db, tmp_path, capsys):
    ids = run_ids(db)
    (mp,) = {m for m, _ in ids if m != "paper-1"}
    gif = tmp_path / "a.gif"
    assert main(["show", db, str(ids[(mp, "bug2")]), "--animate", str(gif), "--frames", "12",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["run_id"] == ids[(mp, "bug2")] and len(d["trajectory"]) == d["steps"] + 1
    assert gif.read_bytes()[:6] == b"GIF89a"


def test_no_trajectories_and_bad_ids(tmp_path, capsys):
    path = str(tmp_path / "n.sqlite")
    assert main(["bench", "--scenario", "paper-1", "--planners", "bug2", "--db", path,
                 "--no-trajectories", "--no-progress", "--workers", "1"]) == 0
    with sqlite3.connect(path) as c:
        assert c.execute("SELECT count(*) FROM trajectories").fetchone() == (0,)
    capsys.readouterr()
    for argv, words in ((["show", path, "1"], "no stored trajectory"),
                        (["show", path, "7"], "no run 7"),
                        (["show", path, "x"], "RUN_ID"),
                        (["show", str(tmp_path / "missing.sqlite"), "1"], "no such database"),
                        (["show", path, "1", "--plot", str(tmp_path / "a.xyz")], "--plot")):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error: ") and words in err[0], err


def test_csv_has_experiment_sensor_seed_noise(tmp_path, capsys):
    path = str(tmp_path / "c.sqlite")
    assert main(["bench", "--scenario", "paper-1", "--planners", "nspmr", "--db", path,
                 "--noise", "range_sigma=0.01", "--seeds", "2", "--sensor-range", "1.5",
                 "--name", "noisy", "--no-progress", "--workers", "1"]) == 0
    out = tmp_path / "runs.csv"
    assert main(["report", path, "--csv", str(out)]) == 0
    with open(out) as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == CSV_COLUMNS
    assert {r["experiment"] for r in rows} == {"noisy"}
    assert {(r["sensor_rays"], r["sensor_range"]) for r in rows} == {("8", "1.5")}
    assert sorted(json.loads(r["noise"])["seed"] for r in rows) == [0, 1]
    assert {r["seed"] for r in rows} == {"0"} and {r["radius"] for r in rows} == {""}
    for r in rows:                                     # the run ids are what show takes
        capsys.readouterr()
        assert main(["show", path, r["run_id"]]) == 0
        assert f"run {r['run_id']}: nspmr on paper-1" in capsys.readouterr().out


def test_an_older_database_gains_the_new_columns(tmp_path):
    """A database from before runs had a radius (schema version 2) is read as it is and
    migrated when written."""
    from nspmr.evaluation import bench as b
    from nspmr.evaluation.report import load_groups

    path = str(tmp_path / "old.sqlite")
    b.Store(path).conn.close()
    with sqlite3.connect(path) as c:
        c.execute("DROP TABLE trajectories")
        c.execute("ALTER TABLE runs DROP COLUMN radius")
        c.execute("UPDATE meta SET value = '2' WHERE key = 'schema_version'")
    assert load_groups(path) == []
    with pytest.raises(Exception, match="no run 1"):
        b.load_run(path, 1)
    b.Store(path).conn.close()
    with sqlite3.connect(path) as c:
        assert "radius" in {col[1] for col in c.execute("PRAGMA table_info(runs)")}
        assert tr.has_table(c, "trajectories")


def test_show_draws_a_body_as_run_draws_it(tmp_path, capsys):
    path = str(tmp_path / "r.sqlite")
    assert main(["bench", "--scenario", "paper-1", "--planners", "bug2", "--radius", "0.3",
                 "--db", path, "--no-progress", "--workers", "1"]) == 0
    shown, ran = tmp_path / "show.png", tmp_path / "run.png"
    assert main(["show", path, "1", "--plot", str(shown)]) == 0
    assert "robot radius  0.3 m" in capsys.readouterr().out
    assert main(["run", "paper-1", "-p", "bug2", "--radius", "0.3", "--plot", str(ran)]) == 0
    assert shown.read_bytes() == ran.read_bytes()


METRIC_LINES = ("  travel time ", "  clearance ", "  smoothness ")


def test_show_prints_the_runs_metrics_as_run_does(db, capsys):
    """Issue 22: travel time, clearance min/mean, smoothness and sharp turns, the lines
    'nspmr run' prints, and in --json the values the bench stored."""
    ids = run_ids(db)
    for planner in ("nspmr", "bug2"):
        run_id = ids[("paper-1", planner)]
        assert main(["show", db, str(run_id)]) == 0
        shown = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith(METRIC_LINES)]
        assert main(["run", "paper-1", "-p", planner]) == 0
        ran = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith(METRIC_LINES)]
        assert len(shown) == 3 and shown == ran, (shown, ran)
        assert main(["show", db, str(run_id), "--json"]) == 0
        d = json.loads(capsys.readouterr().out)
        with sqlite3.connect(db) as c:
            stored = c.execute("SELECT clearance_min_m, clearance_mean_m, heading_change_per_m, "
                               "sharp_turns, travel_time_s FROM runs WHERE id = ?",
                               (run_id,)).fetchone()
        got = (d["clearance_min_m"], d["clearance_mean_m"], d["heading_change_per_m"],
               d["sharp_turns"], d["travel_time_s"])
        assert got == pytest.approx(stored, rel=1e-12), (got, stored)
        assert d["clearance_min_m"] > 0 and d["sharp_turns"] >= 0
