"""The records of a sweep: a :class:`Case` (one world), a :class:`Task` (one run to make)
and the :class:`Counts` of a ``bench`` call.

A task is a plain picklable record: it travels to a worker process (or a Dask
worker) and back comes a row.  Its :attr:`Task.key` names the run within its
experiment; the layout of the key is 0.1's, so that 0.1 databases resume.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache

from nspmr._version import __version__
from nspmr.core.errors import ScenarioError
from nspmr.planners.registry import PlannerConfig

#: at most this many worlds in one ``--suite KIND:COUNT``
MAX_SUITE_WORLDS = 100_000
#: at most this many runs in one sweep (worlds x configs x ranges x noise x seeds)
MAX_TASKS = 2_000_000
#: stopped by ``--timeout``, not by the planner: stored apart, run again on resume
TIMEOUT = "timeout"
#: the run could not be made (its set-up failed, or its worker died): the row says why
ERROR = "error"


@dataclass(frozen=True)
class Case:
    """One world of a sweep: a .scen row, a scenario, or a suite member."""

    kind: str                      # "movingai", "scenario" or "suite"
    source: str                    # map path, scenario name/path, or suite kind
    world_id: str                  # content-derived identity of the world (for the key)
    map: str                       # name stored in runs.map
    row: int
    scen: str | None = None        # the .scen path of a MovingAI row
    optimal: float | None = None   # the .scen column: MovingAI's octile length
    seed: int = 0                  # the suite's seed
    cells: tuple | None = None     # a MovingAI row's (start, goal) cells, read once per sweep


@dataclass(frozen=True)
class Task:
    """One run to make: a case, a planner configuration, a sensor setting, seeds."""

    case: Case
    config: PlannerConfig
    sensor_range: float | None = None
    max_steps: int | None = None
    noise: str = "{}"              # JSON of nspmr.sim.noise.Noise fields, "{}" for none
    timeout: float | None = None   # wall-clock seconds for the run (not part of the key)
    radius: float | None = None    # the robot's radius (m); None: the world's own
    trajectories: bool = True      # store the run's trajectory and events (not in the key)

    @property
    def planner(self) -> str:
        return self.config.name

    @property
    def options(self) -> str:
        return self.config.options_json()

    @property
    def key(self) -> str:
        """The run's key within its experiment (the 0.1 layout, so that 0.1 runs resume)."""
        w = self.case
        parts = [w.world_id, w.row, self.config.name, self.options, self.sensor_range,
                 w.seed, self.max_steps]
        if self.noise != "{}":
            parts.append(self.noise)
        if self.radius is not None:
            parts.append({"radius": self.radius})
        return json.dumps(parts)

    @property
    def world_record(self) -> dict:
        """How to rebuild this task's world (stored with its trajectory, for ``nspmr show``)."""
        w = self.case
        return {"kind": w.kind, "source": w.source, "scen": w.scen, "row": w.row,
                "seed": w.seed, "radius": self.radius}


@dataclass
class Counts:
    """What one ``bench`` call did: ``ran + skipped + elsewhere == total``."""

    total: int
    skipped: int = 0          # stored before this call (or meanwhile by another process)
    ran: int = 0              # run and stored by this call
    elsewhere: int = 0        # claimed by another live process, left to it
    timeouts: int = 0         # of ``ran``, stopped by the timeout
    errors: int = 0           # of ``ran``, stored as ``error`` (bad set-up, a dead worker)
    no_optimum: int = 0       # of ``ran``, whose optimum was not computed
    no_optimum_why: str = ""  # the first reason

    def __getitem__(self, key: str) -> int:
        """``counts["ran"]``, as the dict that ``bench`` returned before 0.2."""
        return self.as_dict()[key]

    def as_dict(self) -> dict:
        return {"total": self.total, "skipped": self.skipped, "ran": self.ran,
                "elsewhere": self.elsewhere, "timeouts": self.timeouts, "errors": self.errors}


def version_of(config: PlannerConfig) -> str:
    """The planner's version: a plugin's own, nspmr's for a built-in planner."""
    return config.version or __version__


@lru_cache(maxsize=64)
def _scenario(kind: str, source: str, scen: str | None, row: int, seed: int,
              cells: tuple | None = None):
    """The scenario of a case; a MovingAI row with its ``cells`` is built without reading
    its .scen file again (the coordinator read it once for the whole sweep)."""
    import dataclasses
    import os

    from nspmr.api import load_map_scenario, load_scenario
    from nspmr.scenarios.generate import SUITES

    if kind == "movingai" and cells is not None:
        built = load_map_scenario(source, start=cells[0], goal=cells[1])
        return dataclasses.replace(built, name=f"{os.path.basename(source)}#{row}")
    if kind == "movingai":
        return load_map_scenario(source, scen=scen, row=row)
    if kind == "suite":
        return SUITES[source](seed * 100_003 + row)
    return load_scenario(source)


def scenario_of(world: dict, db: str = ""):
    """The scenario of a stored run's ``world`` record (see :attr:`Task.world_record`).

    Raises
    ------
    ScenarioError
        The record is malformed, or its world cannot be rebuilt (a moved map file).
    """
    if not isinstance(world, dict) or world.get("kind") not in ("movingai", "scenario", "suite"):
        raise ScenarioError(db, "RUN_ID", "the run's stored world record is not one nspmr "
                            "writes")
    try:
        kind, source, scen, row, seed = (world["kind"], world["source"], world.get("scen"),
                                         world["row"], world.get("seed", 0))
        if not isinstance(source, str) or not (scen is None or isinstance(scen, str)) or \
                type(row) is not int or type(seed) is not int:
            raise TypeError("a field of the wrong type")
        radius = world.get("radius")
        if radius is not None and (type(radius) not in (int, float) or not 0 <= radius < 1e6):
            raise TypeError("a bad radius")
        built = _scenario(kind, source, scen, row, seed)
    except (KeyError, TypeError) as e:
        raise ScenarioError(db, "RUN_ID", f"the run's stored world record is malformed "
                            f"({e})") from None
    except ScenarioError as e:
        raise ScenarioError(db, "RUN_ID", f"cannot rebuild the run's world: {e}") from None
    return built.with_overrides(radius=radius)
