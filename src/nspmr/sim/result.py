"""The outcome of one run, with everything needed to say how it was obtained."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from nspmr._version import __version__
from nspmr.sim.noise import Noise
from nspmr.core.observation import Point, SensorConfig
from nspmr.core.actions import Event
from nspmr.core.status import Status


@dataclass
class Result:
    scenario: str
    planner: str
    status: Status
    path_length: float
    travel_time_s: float        # elapsed simulated time: length / speed, plus any waits
    steps: int
    planning_time_s: float
    trajectory: list[Point]
    sensor: SensorConfig
    start: Point
    goal: Point
    step: float
    speed: float
    max_steps: int
    message: str = ""
    events: list[Event] = field(default_factory=list)
    planner_options: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)
    noise: "Noise | None" = None
    believed_trajectory: list[Point] | None = None   # with odometry noise: where it thought it was
    times: list[float] | None = None                 # simulated time at each trajectory point

    @property
    def reached(self) -> bool:
        return self.status is Status.REACHED

    def to_dict(self, trajectory: bool = True) -> dict:
        d = {
            "scenario": self.scenario,
            "planner": self.planner,
            "status": self.status.value,
            "path_length": _num(self.path_length),
            "travel_time_s": _num(self.travel_time_s),
            "steps": self.steps,
            "planning_time_s": self.planning_time_s,
            "sensor": self.sensor.to_dict(),
            "robot": {"step": self.step, "speed": self.speed},
            "start": list(self.start),
            "goal": list(self.goal),
            "max_steps": self.max_steps,
            "message": self.message,
            "planner_options": {k: _jsonable(v) for k, v in self.planner_options.items()},
            "stats": self.stats,
            "events": [e.to_dict() for e in self.events],
            "nspmr_version": __version__,
        }
        if self.noise is not None:
            d["noise"] = self.noise.to_dict()
        if trajectory:
            d["trajectory"] = [[x, y] for x, y in self.trajectory]
            if self.believed_trajectory is not None:
                d["believed_trajectory"] = [[x, y] for x, y in self.believed_trajectory]
        return d


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _jsonable(v):
    if isinstance(v, (bool, int, float, str)) or v is None:
        return v
    return repr(v)
