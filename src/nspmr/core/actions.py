"""What a planner answers each step (:class:`Action`) and the named points it marks (:class:`Event`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from nspmr.core.observation import Point


@dataclass(frozen=True)
class Action:
    """The next point to move to, a wait in place, or the verdict that the goal is unreachable."""

    target: Point | None = None
    unreachable: bool = False
    reason: str = ""
    wait: float = 0.0          # seconds to stay put (a cautious robot lets something pass)

    @staticmethod
    def move_to(target: Point) -> "Action":
        return Action(target=(float(target[0]), float(target[1])))

    @staticmethod
    def give_up(reason: str) -> "Action":
        return Action(unreachable=True, reason=reason)

    @staticmethod
    def declare_unreachable(reason: str) -> "Action":
        """A proven verdict: the goal cannot be reached."""
        return Action(unreachable=True, reason=reason)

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
