"""Start-up: the light commands load neither numba nor matplotlib; the public names stay."""

import json
import subprocess
import sys

import pytest

PROBE = """
import contextlib, io, json, sys
from nspmr.cli import main
with contextlib.redirect_stdout(io.StringIO()) as out:
    try:
        code = main({argv!r})
    except SystemExit as e:
        code = e.code
heavy = sorted({{m.split('.')[0] for m in sys.modules}} & {{'numba', 'matplotlib', 'dask',
                                                           'distributed', 'shapely'}})
print(json.dumps({{"code": code, "heavy": heavy, "out": len(out.getvalue())}}))
"""


@pytest.mark.parametrize("argv", [["--help"], ["list"], ["run", "--help"], ["bench", "--help"]])
def test_light_commands_import_neither_numba_nor_matplotlib(argv):
    p = subprocess.run([sys.executable, "-c", PROBE.format(argv=argv)], capture_output=True,
                       text=True, timeout=120, check=True)
    got = json.loads(p.stdout.strip().splitlines()[-1])
    assert got["code"] in (0, None)
    assert got["out"] > 0                       # it printed its help or its list
    assert got["heavy"] == [], f"nspmr {' '.join(argv)} imported {got['heavy']}"


def test_import_nspmr_is_light_and_the_public_names_work():
    code = """
import sys
import nspmr
light = 'numba' not in sys.modules and 'matplotlib' not in sys.modules
from nspmr.world import PolygonWorld
from nspmr import PolygonWorld as P2, simulate, PLANNERS, Status
assert P2 is PolygonWorld and nspmr.PolygonWorld is PolygonWorld
assert 'bug2' in PLANNERS and PLANNERS['bug2'].name == 'bug2'
from nspmr.planners import Bug2, NSPMR
assert Bug2 is PLANNERS['bug2']
w = PolygonWorld([[(0, 0), (1, 0), (1, 1)]])
assert w.collides((-1, 0.5), (2, 0.5))
print(light)
"""
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120, check=True)
    assert p.stdout.strip() == "True"


def test_unknown_names_still_raise_attribute_error():
    import nspmr
    import nspmr.planners
    import nspmr.world

    for mod in (nspmr, nspmr.world, nspmr.planners):
        with pytest.raises(AttributeError):
            _ = mod.NoSuchThing


def test_worlds_survive_pickling():
    import pickle

    import numpy as np

    import nspmr
    from nspmr.world.grid import GridMap, GridWorld

    w = pickle.loads(pickle.dumps(nspmr.load_scenario("paper-1").world()))
    assert w.collides((0.0, 0.0), (25.0, 25.0))
    g = pickle.loads(pickle.dumps(GridWorld(GridMap(np.eye(4, dtype=bool)))))
    assert g.collides((0.5, 1.5), (3.5, 1.5))


def test_a_cold_run_says_it_compiles_and_does_not_count_it_as_planning(tmp_path):
    """With numba's cache empty the first run compiles; that is set-up, not planning time."""
    import os

    nspmr = os.path.join(os.path.dirname(sys.executable), "nspmr")
    env = {k: v for k, v in os.environ.items() if k != "NSPMR_QUIET_COMPILE"}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba")

    def planning(planner: str) -> tuple[float, str]:
        p = subprocess.run([nspmr, "run", "paper-1", "-p", planner, "--json"], env=env,
                           capture_output=True, text=True, timeout=600, check=True)
        return json.loads(p.stdout)["planning_time_s"], p.stderr

    for planner in ("nspmr", "bug2"):
        cold, said = planning(planner)
        warm, quiet = planning(planner)
        assert "compiling the" in said and "kernels once" in said, said
        assert len(said.splitlines()) <= 3, said      # one line per kernel module at most
        assert "compiling" not in quiet, quiet
        # cold runs spend 5-30 s compiling; what is left must be the planning itself.  A
        # warm run plans in milliseconds, where one preemption of a shared machine is tens
        # of them: 0.1 s of slack, still far below any compilation
        assert cold <= 3 * warm + 0.1, (planner, cold, warm)
