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

    Build one with :meth:`move_to`, :meth:`stay`, :meth:`declare_unreachable`
    or :meth:`give_up`.

    Parameters
    ----------
    target : (float, float) or None
        The point to move to in a straight line (m).
    unreachable : bool
        The verdict that the goal cannot be reached (status ``unreachable``).
    reason : str
        Why, in the source's words.
    wait : float
        Seconds to stay put (a cautious robot lets something pass).
    gave_up : bool
        A stop that proves nothing (status ``gave_up``).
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
    def move_to(target: Point) -> Action:
        """Move in a straight line to ``target``.

        Parameters
        ----------
        target : (float, float)
            The point (m); the simulator refuses a move that would touch an
            obstacle (status ``collision``) or is longer than the robot's step.

        Returns
        -------
        Action
        """
        return Action(target=(float(target[0]), float(target[1])))

    @staticmethod
    def declare_unreachable(reason: str) -> Action:
        """The verdict, by the rule the planner's source defines, that the goal cannot be reached.

        Parameters
        ----------
        reason : str
            Why, in the source's words (the result's ``message``).

        Returns
        -------
        Action
            Ends the run with status ``unreachable``.
        """
        return Action(unreachable=True, reason=reason)

    @staticmethod
    def give_up(reason: str) -> Action:
        """Stop on a heuristic that proves nothing about the goal.

        Parameters
        ----------
        reason : str
            Why (the result's ``message``).

        Returns
        -------
        Action
            Ends the run with status ``gave_up``.
        """
        return Action(gave_up=True, reason=reason)

    @staticmethod
    def stay(seconds: float) -> Action:
        """Wait in place.

        Parameters
        ----------
        seconds : float
            Simulated seconds, positive and finite.

        Returns
        -------
        Action

        Raises
        ------
        ValueError
            A wait that is not a positive time.
        """
        if not (isinstance(seconds, (int, float)) and math.isfinite(seconds) and seconds > 0):
            raise ValueError(f"a wait must last a positive time, got {seconds!r}")
        return Action(wait=float(seconds))


@dataclass(frozen=True)
class Event:
    """A named point of a run: ``hit``, ``leave``, ``collision``, ``dead``, ...

    Parameters
    ----------
    kind : str
        What happened.
    position : (float, float)
        Where (m).
    step : int
        At which step.
    note : str
        The planner's words about it.
    """

    kind: str
    position: Point
    step: int
    note: str = ""

    def to_dict(self) -> dict:
        """The event, as ``--json`` and the database store it.

        Returns
        -------
        dict
            ``kind``, ``position``, ``step``, and ``note`` when it is set.
        """
        d = {"kind": self.kind, "position": [self.position[0], self.position[1]],
             "step": self.step}
        if self.note:
            d["note"] = self.note
        return d
