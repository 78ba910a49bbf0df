"""The one small interface every planner follows.

A planner is built with the robot's step length and the sensing range, says
which sensor ring it needs (:meth:`Planner.sensor`), is told the start and
the goal (:meth:`Planner.reset`), and then answers each observation with an
:class:`Action` (:meth:`Planner.act`).  It never sees the world: the paper's
central assumption is "no prior knowledge of environment" (sec. 3.1).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import MISSING, dataclass, field, fields
from typing import ClassVar

from nspmr.core.actions import Action, Event
from nspmr.core.observation import Observation, Point, SensorConfig


@dataclass
class Planner(ABC):
    """Base class: the planner's parameters are its dataclass fields.

    ``step`` is the robot's length delta (m) and ``sensor_range`` the range d
    (m); both come from the scenario unless overridden.  Subclasses add their
    own options as further fields with defaults.
    """

    name: ClassVar[str] = ""
    #: the source, printed by ``nspmr list``
    reference: ClassVar[str] = ""

    step: float = 0.2
    sensor_range: float = 1.0
    rays: int | None = None   # ring size; None: the planner's default
    events: list[Event] = field(default_factory=list, init=False, repr=False)

    def __post_init__(self) -> None:
        # options keep the type of their defaults (a bool stays a bool, a number a number)
        for f in fields(self):
            if not f.init or f.default is MISSING or f.default is None:
                continue
            v = getattr(self, f.name)
            if isinstance(f.default, bool):
                ok = isinstance(v, bool)
            elif isinstance(f.default, (int, float)):
                ok = isinstance(v, (int, float)) and not isinstance(v, bool)
            else:
                ok = isinstance(v, type(f.default))
            if not ok:
                raise ValueError(f"option {f.name} must be a {type(f.default).__name__}, "
                                 f"got {v!r}")
        for key in ("step", "sensor_range"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{key} must be a positive number, got {v!r}")
        if self.rays is not None and (not isinstance(self.rays, int) or self.rays < 1):
            raise ValueError(f"rays must be a positive integer, got {self.rays!r}")

    def sensor(self) -> SensorConfig:
        """The ring this planner needs; the result records it."""
        return SensorConfig(rays=self.rays or 8, range=float(self.sensor_range))

    def options(self) -> dict:
        """The planner's own settings (for the result's provenance)."""
        skip = {"events"}
        return {k: getattr(self, k) for k in self.__dataclass_fields__ if k not in skip
                and not k.startswith("_")}

    def reset(self, start: Point, goal: Point) -> None:
        """Forget everything and prepare for a new run."""
        self.events = []

    @abstractmethod
    def act(self, obs: Observation) -> Action:
        """Decide the next action from this step's observation only."""

    def mark(self, kind: str, obs: Observation, note: str = "") -> None:
        self.events.append(Event(kind, obs.position, obs.step, note))
