"""What a planner answers each step (:class:`Action`) and the named points it marks (:class:`Event`).

A planner ends its own run in one of two ways, and they mean different things:

* :meth:`Action.declare_unreachable` -- a *verdict*: by the rule the planner's
  source defines (NSPMR's exhausted lattice, Bug1 back at its hit point), the
  goal cannot be reached.  The run's status is ``unreachable``; ``nspmr
  report`` credits it as a correct answer on a world the reference planner
  proved unreachable.
* :meth:`Action.give_up` -- a *heuristic stop* that proves nothing (a fuzzy
  controller's loop watch, a planner that cannot continue by its own rules).
  The run's status is ``gave_up``; it is never credited.

A planner whose own invariant breaks raises :class:`~nspmr.core.errors.PlannerError`
instead: the simulator records status ``error``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from nspmr.core.observation import Point


@dataclass(frozen=True)
class Action:
    """The next point to move to, a wait in place, a verdict or a stop.

    ``unreachable`` is the verdict that the goal cannot be reached (status
    ``unreachable``); ``gave_up`` a stop that proves nothing (status
    ``gave_up``); ``reason`` says why, in the source's words.
    """

    target: Point | None = None
    unreachable: bool = False
    reason: str = ""
    wait: float = 0.0          # seconds to stay put (a cautious robot lets something pass)
    gave_up: bool = False

    @property
    def stops(self) -> bool:
        """Whether this action ends the run (a verdict or a stop)."""
        return self.unreachable or self.gave_up

    @staticmethod
    def move_to(target: Point) -> "Action":
        return Action(target=(float(target[0]), float(target[1])))

    @staticmethod
    def declare_unreachable(reason: str) -> "Action":
        """The verdict, by the rule the planner's source defines, that the goal cannot be reached."""
        return Action(unreachable=True, reason=reason)

    @staticmethod
    def give_up(reason: str) -> "Action":
        """Stop on a heuristic that proves nothing about the goal (status ``gave_up``)."""
        return Action(gave_up=True, reason=reason)

    @staticmethod
    def stay(seconds: float) -> "Action":
        """Wait in place for ``seconds`` of simulated time."""
        if not (isinstance(seconds, (int, float)) and math.isfinite(seconds) and seconds > 0):
            raise ValueError(f"a wait must last a positive time, got {seconds!r}")
        return Action(wait=float(seconds))


@dataclass(frozen=True)
class Event:
    """A named point of a run: ``hit``, ``leave``, ``dead``, ..."""

    kind: str
    position: Point
    step: int
    note: str = ""

    def to_dict(self) -> dict:
        d = {"kind": self.kind, "position": [self.position[0], self.position[1]],
             "step": self.step}
        if self.note:
            d["note"] = self.note
        return d
