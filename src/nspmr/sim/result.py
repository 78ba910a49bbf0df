"""The outcome of one run, with everything needed to say how it was obtained."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from nspmr._version import __version__
from nspmr.core.actions import Event
from nspmr.core.observation import Point, SensorConfig
from nspmr.core.status import Status
from nspmr.sim.noise import Noise


@dataclass(repr=False)
class Result:
    """One run: how it ended, its measures, its trajectory and how it was obtained.

    ``repr`` is one short line (the trajectory is summarised by its length);
    in a notebook ``_repr_html_`` shows a small table.

    Parameters
    ----------
    scenario, planner : str
        The scenario's and the planner's names.
    status : Status
        How the run stopped.
    path_length : float
        Length of the true trajectory (m).
    travel_time_s : float
        Simulated seconds from start to end: the length at ``speed``, plus any waits.
    steps : int
        Moves and waits the planner asked for.
    planning_time_s : float
        Wall-clock seconds spent in the planner's ``act``.
    trajectory : list of (float, float)
        The robot's true positions, the start first.
    sensor : SensorConfig
        The sensor the planner used.
    start, goal : (float, float)
        Where the run started and its goal.
    step, speed : float
        The robot's length delta (m) and speed (m/s).
    max_steps : int
        The bound on steps the run had.
    message : str
        The planner's reason for a verdict, or the simulator's note.
    events : list of Event
        Hit, leave, collision and other named points of the run.
    planner_options : dict
        The planner's options, as run.
    stats : dict
        The planner's own counters, if it keeps any.
    noise : Noise or None
        The noise of the run, if any.
    believed_trajectory : list of (float, float) or None
        With odometry noise: where the robot believed it was.
    times : list of float or None
        The simulated time at each trajectory point.

    See Also
    --------
    nspmr.evaluation.metrics.path_metrics : clearance and smoothness of the trajectory.
    """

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
    noise: Noise | None = None
    believed_trajectory: list[Point] | None = None   # with odometry noise: where it thought it was
    times: list[float] | None = None                 # simulated time at each trajectory point

    @property
    def reached(self) -> bool:
        """Whether the run ended at the goal (status ``reached``)."""
        return self.status is Status.REACHED

    def __repr__(self) -> str:
        return (f"Result(planner={self.planner!r}, scenario={self.scenario!r}, "
                f"status={self.status.value}, path_length={self.path_length:.3f} m, "
                f"steps={self.steps}, travel_time={self.travel_time_s:.3f} s, "
                f"{len(self.trajectory)} trajectory points, {len(self.events)} events)")

    def _repr_html_(self) -> str:
        import html

        rows = [("planner", self.planner), ("scenario", self.scenario),
                ("status", self.status.value), ("path length", f"{self.path_length:.3f} m"),
                ("travel time", f"{self.travel_time_s:.3f} s at {self.speed:g} m/s"),
                ("steps", f"{self.steps:,}"), ("planning time", f"{self.planning_time_s:.4f} s"),
                ("sensor", f"{self.sensor.rays} rays, range {self.sensor.range:g} m"),
                ("trajectory", f"{len(self.trajectory):,} points, {len(self.events)} events")]
        if self.noise is not None:
            rows.append(("noise", self.noise.label()))
        if self.message:
            rows.append(("note", self.message))
        body = "".join(f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
                       f"<td style='text-align:left'>{html.escape(str(v))}</td></tr>"
                       for k, v in rows)
        return f"<table><caption>nspmr Result</caption>{body}</table>"

    def summary(self) -> dict:
        """The run's measures and provenance, without the trajectory and the events.

        Returns
        -------
        dict
            :meth:`to_dict` without ``trajectory``, ``believed_trajectory`` and
            ``events``: small enough to collect for thousands of runs (a list of
            them makes a ``pandas.DataFrame``).
        """
        d = self.to_dict(trajectory=False)
        del d["events"]
        return d

    def to_dict(self, trajectory: bool = True) -> dict:
        """The run as JSON-ready data, what ``nspmr run --json`` prints.

        Parameters
        ----------
        trajectory : bool
            Include the trajectory (and the believed one, with odometry noise).

        Returns
        -------
        dict
            Every field; infinite numbers as None, options that JSON cannot hold
            as their ``repr``.
        """
        d: dict[str, Any] = {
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
