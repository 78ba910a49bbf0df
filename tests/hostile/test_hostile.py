"""Hostile input, one regression test per class of issue 11's table (the exact examples).

Each bad input gets exit 2 and exactly one ``error:`` line naming the key, within
seconds, and never a traceback; what must work (negative coordinates) works.
"""

import math
import os
import threading
import time

import pytest

import nspmr
from helpers import BOX_YAML  # noqa: E402
from nspmr.cli import main
from nspmr.core.errors import InputError
from nspmr.core.limits import MAX_CELLS, MAX_SWEPT_TESTS

BIG = "9" * 400                       # a 400-digit integer
BOX = BOX_YAML
# a "billion laughs" value: 9^10 leaves from ~600 bytes, all inside the one value
LAUGHS = "[&l0 [1, 1, 1, 1, 1, 1, 1, 1, 1], " + ", ".join(
    f"&l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]" for i in range(1, 10)) + "]"
MAP = "type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n"


@pytest.fixture(autouse=True)
def _in_tmp(tmp_path, monkeypatch):
    """Files are named relative to tmp_path, so that a needle never matches the test's
    own directory name."""
    monkeypatch.chdir(tmp_path)


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_bytes(text.encode() if isinstance(text, str) else text)
    return name


def refused(capsys, argv, *needles, seconds=20.0):
    """Run the CLI in-process: exit 2, one ``error:`` line holding every needle, quickly."""
    t0 = time.perf_counter()
    code = main(argv)
    took = time.perf_counter() - t0
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    for n in needles:
        assert n in lines[0], (n, lines[0])
    assert len(lines[0]) < 1200
    assert took < seconds, f"{took:.1f} s"   # a hang detector, not a speed test
    return lines[0]


# -- numbers too big for a float ------------------------------------------------------------

def test_a_400_digit_integer(tmp_path, capsys):
    path = write(tmp_path, "s.yaml", BOX.replace("start: [0, 0]", f"start: [{BIG}, 0]"))
    line = refused(capsys, ["run", path], path, ": start:", "too large")
    assert BIG not in line                                    # the value is not echoed whole
    path = write(tmp_path, "n.yaml", BOX + f"noise: {{range_sigma: {BIG}}}\n")
    refused(capsys, ["run", path], "noise.range_sigma")
    path = write(tmp_path, "o.yaml", BOX.replace("start: [0, 0]", f"start: [{BIG}, 0]"))
    refused(capsys, ["optimal", path], ": start:")


def test_an_integer_too_long_for_python(tmp_path, capsys):
    """Over 4,300 digits, YAML's own int() raises ValueError: still one line."""
    path = write(tmp_path, "s.yaml", BOX.replace("start: [0, 0]", f"start: [{'7' * 5000}, 0]"))
    refused(capsys, ["run", path], path, "malformed YAML")


def test_ros_resolution_overflow(tmp_path, capsys):
    pgm = b"P5\n2 2\n255\n" + bytes([254] * 4)
    write(tmp_path, "f.pgm", pgm)
    for res in (BIG, "1e300"):
        y = write(tmp_path, "f.yaml", f"image: f.pgm\nresolution: {res}\norigin: [0, 0, 0]\n"
                  "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
        refused(capsys, ["run", y, "--start", "0.5,0.5", "--goal", "1,1"], y, "resolution")


# -- a world too big to size ----------------------------------------------------------------

def test_a_goal_at_1e300(tmp_path, capsys):
    text = "start: [0, 0]\ngoal: [1e300, 0]\nobstacles: []\n"
    refused(capsys, ["run", write(tmp_path, "g.yaml", text)], ": goal:", "must lie in [-1e+06, 1e+06]")
    text = "start: [0, 0]\ngoal: [1, 0]\nbounds: [[-1e200, -1e200], [1e200, 1e200]]\nobstacles: []\n"
    refused(capsys, ["run", write(tmp_path, "b.yaml", text)], "bounds[0]")


# -- a step too small to divide by ------------------------------------------------------------

def test_a_step_of_1e_200(tmp_path, capsys):
    path = write(tmp_path, "s.yaml", BOX.replace("step: 0.2", "step: 1e-200"))
    refused(capsys, ["run", path], "robot.step")
    refused(capsys, ["run", "paper-1", "--step", "1e-200"], "--step")
    # above the absolute minimum but below 1e-6 of the world's 25 m
    refused(capsys, ["run", "paper-1", "--step", "1e-5"], "step", "world's size")


# -- deep nesting -----------------------------------------------------------------------------

def test_a_20000_deep_list(tmp_path, capsys):
    deep = "[" * 20000 + "]" * 20000
    path = write(tmp_path, "d.yaml", f"start: {deep}\ngoal: [1, 1]\nobstacles: []\n")
    refused(capsys, ["run", path], "start[0]", "nested more than")
    # the same value from Python: the message echoes a bounded part of it
    value: list = []
    for _ in range(20000):
        value = [value]
    with pytest.raises(InputError, match="start"):
        nspmr.scenarios.spec.scenario_from_dict({"start": value, "goal": [1, 1],
                                                 "obstacles": []})


# -- YAML alias bombs -------------------------------------------------------------------------

@pytest.mark.parametrize("key", ["sensor.rays", "start", "obstacles[0]"])
def test_billion_laughs(tmp_path, capsys, key):
    if key == "sensor.rays":
        text = BOX.replace("rays: 8", f"rays: {LAUGHS}")
    elif key == "start":
        text = BOX.replace("start: [0, 0]", f"start: {LAUGHS}")
    else:
        text = BOX.split("obstacles:")[0] + f"obstacles: [{LAUGHS}]\n"
    path = write(tmp_path, "bomb.yaml", text)
    assert os.path.getsize(path) < 2000
    line = refused(capsys, ["run", path], f": {key}[", "YAML aliases", seconds=10)
    assert len(line) < 300


# -- fast movers, slow robot --------------------------------------------------------------------

MOVER = "dynamic_obstacles:\n  - {polygon: [[4, 2], [5, 2], [5, 3], [4, 3]], velocity: [%s, 0]}\n"


def test_a_mover_at_1e12_m_per_s(tmp_path, capsys):
    path = write(tmp_path, "m.yaml", BOX + MOVER % "1e12")
    refused(capsys, ["run", path], "dynamic_obstacles[0].velocity")


def test_a_robot_at_1e_6_m_per_s(tmp_path, capsys):
    path = write(tmp_path, "r.yaml", BOX.replace("speed: 10", "speed: 1e-6") + MOVER % "1")
    refused(capsys, ["run", path], "dynamic_obstacles[0].velocity", "robot.speed")


def test_the_swept_check_is_bounded_from_the_api():
    """Built directly (no scenario file), a 1e12 m/s mover and a 1e-6 m/s robot still
    give a swept check of at most MAX_SWEPT_TESTS segment tests."""
    from nspmr.world.dynamic import DynamicWorld, MovingObstacle
    from nspmr.world.polygon import PolygonWorld

    box = ((4.0, 2.0), (5.0, 2.0), (5.0, 3.0), (4.0, 3.0))
    world = DynamicWorld(PolygonWorld([]), [MovingObstacle(box, velocity=(1e12, 0.0),
                                                           period=4.0)])
    t0 = time.perf_counter()
    world.contact((0.0, 0.0), (0.2, 0.0), 0.0, 0.2 / 1e-6)
    assert time.perf_counter() - t0 < 20
    from nspmr.world.polygon import _load_kernels
    kernels = _load_kernels()                  # the module the swept check calls into
    calls = []
    orig = kernels.brute_segment_hits
    kernels.brute_segment_hits = lambda *a: calls.append(1) or orig(*a)
    try:
        world.contact((0.0, -5.0), (0.2, -5.0), 0.0, 1e5)
    finally:
        kernels.brute_segment_hits = orig
    assert len(calls) == MAX_SWEPT_TESTS


# -- huge rings -------------------------------------------------------------------------------

def test_a_billion_rays_in_yaml(tmp_path, capsys):
    path = write(tmp_path, "r.yaml", BOX.replace("rays: 8", "rays: 1000000000"))
    refused(capsys, ["run", path], "sensor.rays", "100,000")
    path = write(tmp_path, "r30.yaml", BOX.replace("rays: 8", "rays: 1000000000000000000000000000000"))
    refused(capsys, ["run", path], "sensor.rays")


# -- bad PGM pixels, pixels above maxval ----------------------------------------------------------

def test_a_p2_pgm_with_a_non_numeric_pixel(tmp_path, capsys):
    path = write(tmp_path, "p.pgm", "P2\n3 2\n255\n255 255 255\n255 x 255\n")
    refused(capsys, ["run", path, "--resolution", "1", "--start", "0.5,0.5", "--goal", "2.5,1.5"],
            path, "pixel 4 (row 1, column 1)", "'x'")


def test_pgm_pixels_above_maxval(tmp_path, capsys):
    path = write(tmp_path, "p.pgm", "P2\n3 2\n100\n100 100 100\n100 250 100\n")
    refused(capsys, ["run", path, "--resolution", "1", "--start", "0.5,0.5", "--goal", "2.5,1.5"],
            "pixel 4", "above the header's maxval 100")
    path = write(tmp_path, "p5.pgm", b"P5\n3 1\n100\n" + bytes([100, 101, 0]))
    refused(capsys, ["run", path, "--resolution", "1", "--start", "0.5,0.5", "--goal", "2.5,0.5"],
            "pixel 1", "maxval")


# -- output paths -----------------------------------------------------------------------------

@pytest.mark.parametrize("flag, name", [("--plot", "plot.png"), ("--animate", "anim.gif")])
def test_an_output_path_that_is_a_directory(tmp_path, capsys, flag, name):
    d = tmp_path / name
    d.mkdir()
    # refused before the run: a slow run would otherwise go first (office, bug1, long)
    refused(capsys, ["run", "office", "-p", "bug1", flag, name], flag, "is a directory",
            seconds=10)
    refused(capsys, ["compare", "office", flag, name], flag, "is a directory", seconds=10)


# -- noise seeds ------------------------------------------------------------------------------

def test_a_negative_noise_seed(tmp_path, capsys):
    refused(capsys, ["run", "paper-1", "--noise", "range_sigma=0.1,seed=-1"], "noise.seed")
    path = write(tmp_path, "n.yaml", BOX + "noise: {range_sigma: 0.1, seed: -1}\n")
    refused(capsys, ["run", path], "noise.seed")


# -- special files ------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["zero.yaml", "zero.map", "zero.pgm"])
def test_a_link_to_dev_zero(tmp_path, capsys, name):
    link = tmp_path / name
    link.symlink_to("/dev/zero")
    argv = ["run", name, "--start", "0,0", "--goal", "1,1", "--resolution", "1"]
    if name.endswith(".yaml"):
        argv = ["run", name]
    refused(capsys, argv, "not a regular file", seconds=10)


@pytest.mark.parametrize("name", ["fifo.yaml", "fifo.map"])
def test_a_fifo(tmp_path, name):
    fifo = str(tmp_path / name)
    os.mkfifo(fifo)
    argv = ["run", fifo] if name.endswith(".yaml") else ["run", fifo, "--start", "0,0",
                                                         "--goal", "1,1"]
    got = {}

    def call():
        import contextlib
        import io
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            got["code"] = main(argv)
        got["err"] = err.getvalue()

    th = threading.Thread(target=call, daemon=True)
    th.start()
    th.join(20)
    if th.is_alive():                      # unblock the reader so the thread can end
        with open(fifo, "w"):
            pass
        pytest.fail("reading a FIFO blocked")
    assert got["code"] == 2
    lines = got["err"].strip().splitlines()
    assert len(lines) == 1 and "not a regular file" in lines[0]


def test_an_oversized_file(tmp_path, capsys):
    from nspmr.core.limits import MAX_YAML_BYTES
    path = write(tmp_path, "big.yaml", BOX + "#" * (MAX_YAML_BYTES + 1) + "\n")
    refused(capsys, ["run", path], "above the limit")


# -- silent acceptance ------------------------------------------------------------------------

def test_waypoints_that_are_one_point(tmp_path, capsys):
    mover = ("dynamic_obstacles:\n  - {polygon: [[4, 2], [5, 2], [5, 3], [4, 3]], "
             "waypoints: [[4, 2], [4, 2], [4, 2]], speed: 1}\n")
    refused(capsys, ["run", write(tmp_path, "w.yaml", BOX + mover)],
            "dynamic_obstacles[0].waypoints", "no motion")


@pytest.mark.parametrize("row, needle", [
    ("0\tother.map\t4\t3\t0\t0\t3\t2\t3.8\n", "is for map 'other.map'"),
    ("0\tm.map\t40\t3\t0\t0\t3\t2\t3.8\n", "40x3"),
    ("0\tm.map\t4\t30\t0\t0\t3\t2\t3.8\n", "4x30"),
])
def test_scen_rows_that_disagree_with_the_map(tmp_path, capsys, row, needle):
    mp = write(tmp_path, "m.map", MAP)
    sc = write(tmp_path, "m.scen", "version 1\n" + row)
    refused(capsys, ["run", mp, "--scen", sc, "--row", "0"], sc, "row 0", needle)


def test_a_moving_ai_path_in_the_scen_is_the_same_map(tmp_path, capsys):
    mp = write(tmp_path, "m.map", MAP)
    sc = write(tmp_path, "m.scen", "version 1\n0\tmaps/street/m.map\t4\t3\t0\t0\t3\t2\t3.8\n")
    assert main(["run", mp, "--scen", sc, "--row", "0", "-p", "bug2"]) == 0


# -- wrong key named ----------------------------------------------------------------------------

def test_the_key_at_fault_is_named(tmp_path, capsys):
    mover = ("dynamic_obstacles:\n  - {polygon: [[4, 2], [5, 2], [5], [4, 3]], "
             "velocity: [1, 0]}\n")
    refused(capsys, ["run", write(tmp_path, "k.yaml", BOX + mover)],
            "dynamic_obstacles[0].polygon[2]")
    refused(capsys, ["run", write(tmp_path, "r.yaml", BOX.replace("rays: 8", "rays: 1e30"))],
            "sensor.rays", "whole number")


# -- negative coordinates ---------------------------------------------------------------------

def test_negative_coordinates_on_the_command_line(tmp_path, capsys):
    path = write(tmp_path, "neg.yaml", "start: [0, 0]\ngoal: [1, 1]\n"
                 "bounds: [[-10, -10], [10, 10]]\nobstacles: [[[5, 5], [6, 5], [6, 6]]]\n")
    assert main(["run", path, "--start", "-4,-4", "--goal", "-1.5,-2", "-p", "bug2",
                 "--json"]) == 0
    import json
    d = json.loads(capsys.readouterr().out)
    assert d["trajectory"][0] == [-4.0, -4.0] and d["trajectory"][-1] == [-1.5, -2.0]
    assert d["status"] == "reached"
    refused(capsys, ["run", path, "--start", "-4e9,-4"], "--start", "limited")


# -- the Python API: a NaN start ------------------------------------------------------------------

def test_a_nan_start_given_to_load_scenario(tmp_path):
    with pytest.raises(InputError, match=r"start: .*must be finite"):
        nspmr.load_scenario("paper-1", start=(math.nan, 0.0))
    mp = write(tmp_path, "m.map", MAP)
    with pytest.raises(InputError, match=r"start: .*must be finite"):
        nspmr.load_scenario(mp, start=(math.nan, 0.0), goal=(3, 2))


# -- tiny cells, generators ---------------------------------------------------------------------

def test_dstar_lite_with_a_tiny_cell(capsys):
    refused(capsys, ["run", "paper-1", "-p", "dstar-lite", "-o", "cell=0.001"], "cell",
            f"{MAX_CELLS:,} cells", seconds=10)


@pytest.mark.parametrize("call, key", [
    (lambda g: g.random_polygons(10**9), "n"),
    (lambda g: g.maze(200, 200), "rows x cols"),
    (lambda g: g.triangles(10**12), "n"),
    (lambda g: g.cup_row(10**9), "n"),
    (lambda g: g.spiral(10**9), "turns"),
    (lambda g: g.indoor(1, rooms_x=200, rooms_y=200), "rooms_x x rooms_y"),
    (lambda g: g.dynamic_world(1, movers=10**9), "movers"),
    (lambda g: g.indoor(-1), "seed"),
    (lambda g: g.random_polygons(10, density=1e-300), "density"),
])
def test_generators_with_any_count_are_bounded(call, key):
    from nspmr.scenarios import generate
    t0 = time.perf_counter()
    with pytest.raises(InputError, match=key):
        call(generate)
    assert time.perf_counter() - t0 < 5


# -- a bug is not bad input ------------------------------------------------------------------------

def test_a_bug_prints_a_traceback_and_exit_1(monkeypatch, capsys):
    from nspmr.cli import commands

    def broken(args):
        raise ZeroDivisionError("a planted bug")

    monkeypatch.setitem(commands.COMMANDS, "list", broken)
    assert main(["list"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" in err and "ZeroDivisionError: a planted bug" in err
    assert err.strip().splitlines()[-1].endswith("and the traceback above")
    assert "please report this" in err
