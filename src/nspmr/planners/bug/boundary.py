"""Boundary following, shared by the Bug family: a contour trace from range readings alone.

This is not a planner.  Bug1, Bug2 and their descendants (Lumelsky &
Stepanov 1987; Kamon & Rivlin 1997; Kamon, Rivlin & Rimon 1998; Lumelsky &
Skewis 1990) alternate between moving straight at the goal
(:mod:`nspmr.planners.bug.motion`) and "following the obstacle boundary" from
a hit point to a leave point.  :class:`BoundaryFollower` is the second,
:class:`BoundaryFollowingPlanner` what the planners that use it share.

Boundary following is a contour trace (Moore-neighbour tracing, as in image
processing) on a small square lattice anchored at the hit point:

* the pitch is ``pitch`` (the Bug planners use half the standoff), and the
  moves are the 8 lattice directions, each along one of the robot's own rays,
  so a move is collision-free by construction when its ray reads free;
* a neighbouring lattice point is *blocked* when the obstacle surface the
  scan sees (the polyline through neighbouring ray hits) comes nearer to it
  than the standoff s less a third of a pitch; each point's verdict is kept
  for the rest of the episode, so the contour is traced over one fixed set
  of blocked points;
* with the obstacle on its right the robot searches the 8 neighbours
  counter-clockwise, starting from the last blocked one, and moves to the
  first free one (mirror image for the left).

The decision at a lattice point depends only on that point, on the search's
first direction and on verdicts that never change, so the follower's state
is discrete and its run eventually periodic.  The first time a state
repeats, the robot has gone once round a closed contour: that is the loop
test of Bug1 ("back at the hit point") and Bug2 ("returned to H"), and it can
neither miss nor fire early.  Obstacles closer together than about 2 s are
followed as one: no lattice point between them is s clear of both.

Sound verdicts, and a standoff that adapts to the gap.  A closed loop round
obstacles grown by s proves the goal unreachable for a disc of radius s, not
for the robot, which can take every passage narrower than 2 s; on a grid map
inflated by the robot's radius most doorways are that narrow.  So the
follower keeps the evidence a verdict needs (:mod:`nspmr.planners.bug.loops`):
that it came beside sensed surface and stayed beside it, that the loop passes
where it first did, and that no opening narrower than 2 s + pitch lay beside
its way.  Only such a loop gives the source's ``unreachable``.  Otherwise, and
when the follower has no free neighbour at all, the planner lowers its
standoff (to half, or to a third of the narrowest opening found, whichever is
less) and starts its algorithm afresh from where it stands; below the
configured standoff over 16 it gives up (``gave_up``, naming why).  Why this
and not the other readings the sources allow:

* The sources assume a point robot that touches the boundary; the standoff
  is ours, so its size is ours to choose, and the proofs hold at any s for
  the disc of that radius.  A smaller s opens a passage without another rule.
* A fixed small s for the whole run would change every run; lowering it only
  where a verdict would be unfounded leaves every other run as it was.
* Starting afresh keeps each source's termination argument intact: within
  one standoff the run ends as before, and the standoff falls at most four
  times, so every run still ends.
* A follower that narrowed its lattice inside one loop would need its loop
  test (a repeated state) over changing verdicts, which no longer proves a
  closed contour.
"""

from __future__ import annotations

import copy
import math
from abc import abstractmethod
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from nspmr.core.errors import PlannerError
from nspmr.core.observation import Observation, Point, SensorConfig
from nspmr.planners.options import option

from ..base import Action, Planner
from ..lattice import DI, DJ
from .loops import AdaptiveStandoff, narrow_gap
from .motion import (
    distance,
    free_travel,
    goal_in_reach,
    goal_step,
    ring_kernels,
    ring_trig,
    segment_intersection,
)

__all__ = ["BoundaryFollower", "BoundaryFollowingPlanner", "dense_ring", "distance",
           "free_clearance", "free_travel", "goal_in_reach", "goal_step", "ring_kernels",
           "ring_trig", "segment_intersection"]


def dense_ring(reach: float, standoff: float) -> int:
    """Enough rays (a multiple of 8, at least 72) to be at most s apart at ``reach``."""
    return max(72, 8 * math.ceil(2.0 * math.pi * reach / standoff / 8))


def free_clearance(standoff: float, pitch: float) -> float:
    """The clearance that makes a lattice point free: s less a third of a pitch."""
    return standoff - pitch / 3.0


@dataclass
class BoundaryFollower:
    """Contour tracing at ``standoff`` on a lattice of ``pitch`` anchored at the hit point.

    ``turn="left"`` means the robot turns left at a hit point and keeps the
    obstacle on its right (it goes clockwise round the obstacle);
    ``"right"`` is the mirror image.  The sensor ring must have a multiple
    of 8 rays, so that the 8 lattice directions are rays.
    """

    standoff: float
    pitch: float
    turn: str = "left"
    path: list[Point] = field(default_factory=list, init=False)
    closed_at: int | None = field(default=None, init=False)
    #: index in ``path`` of the first point with a blocked neighbour (None: not yet)
    contact: int | None = field(default=None, init=False)
    #: moves made, after ``contact``, from a point whose neighbours were all free
    drift: int = field(default=0, init=False)
    #: the narrowest opening seen beside the way that the follower cannot pass
    narrowest: float = field(default=math.inf, init=False)
    narrow_at: Point | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        if self.turn not in ("left", "right"):
            raise PlannerError(f"turn must be 'left' or 'right', got {self.turn!r}")
        # counter-clockwise search keeps the obstacle on the right
        self._rot = 1 if self.turn == "left" else -1
        self._len = tuple(self.pitch * (math.sqrt(2.0) if k % 2 else 1.0) for k in range(8))
        # a point is free when it is s clear, less a third of a pitch, so that the
        # column of points through a hit point (made exactly s clear by the bumper of
        # goal_step) is not decided by rounding
        self._threshold = free_clearance(self.standoff, self.pitch)

    def begin(self, obs: Observation, toward: float) -> None:
        """Start at the robot's position; ``toward`` is the bearing of the obstacle hit.

        The first search starts from the blocked neighbour nearest that bearing,
        so that the obstacle ends up on the chosen side.
        """
        n = len(obs.angles)
        if n % 8:
            raise PlannerError(f"boundary following needs a multiple of 8 rays, got {n}")
        self._every = n // 8
        self.anchor = obs.position
        self.node = (0, 0)
        self.path = [obs.position]
        self.known: dict[tuple[int, int], bool] = {(0, 0): True}
        self._seen: dict[tuple[int, int, int], int] = {}
        self.closed_at = None
        self.contact, self.drift, self.narrowest, self.narrow_at = None, 0, math.inf, None
        aim = int(round(toward / (math.pi / 4))) % 8
        free = self._free(obs)
        blocked = [k for k in range(8) if not free[k]]
        self._audit(obs, free)
        self.search_from = min(blocked, key=lambda k: min((k - aim) % 8, (aim - k) % 8)) \
            if blocked else aim

    def point(self, node: tuple[int, int]) -> Point:
        return (self.anchor[0] + self.pitch * node[0], self.anchor[1] + self.pitch * node[1])

    def copy(self, known: dict | None = None) -> BoundaryFollower:
        """An independent copy of the follower's state, its verdicts optionally replaced.

        A planner that looks ahead along the contour (VisBug) runs a copy
        forward without moving the robot.
        """
        g = copy.copy(self)
        g.known = dict(self.known if known is None else known)
        g._seen = dict(self._seen)
        g.path = list(self.path)
        return g

    def passable(self) -> float:
        """The narrowest opening the follower is sure to pass: 2 s and a pitch."""
        return 2.0 * self.standoff + self.pitch

    def _audit(self, obs: Observation, free: list[bool]) -> None:
        """Record what :func:`~nspmr.planners.bug.loops.loop_problem` needs at this point."""
        if self.contact is None and not all(free):
            self.contact = len(self.path) - 1
        w, at = narrow_gap(obs, self.standoff, self.passable(), self.standoff + 2.0 * self.pitch)
        self.note_gap(w, at)

    def note_gap(self, width: float, at: Point | None) -> None:
        """Remember an opening beside the way that the follower cannot pass."""
        if width < self.narrowest:
            self.narrowest, self.narrow_at = width, at

    def _clearances(self, obs: Observation) -> np.ndarray:
        """Distance from each of the 8 neighbours to the obstacle surface the scan sees.

        The surface is the polyline through consecutive ray hits (joined only
        where they lie close together), which is exact on straight walls.
        One compiled loop over the ring; its numpy statement is the oracle
        ``clearances_reference`` of ``tests/planners/bug_oracles.py``.
        """
        cosa, sina = ring_trig(obs.angles)
        out = np.empty(8)
        ring_kernels().clearances(obs.ranges, cosa, sina, float(obs.max_range),
                                  float(self.standoff), float(self.pitch), out)
        return out

    def _free(self, obs: Observation) -> list[bool]:
        """Whether each neighbour is free; a point's verdict, once given, is kept."""
        i, j = self.node
        known = self.known
        rays = obs.ranges[::self._every].tolist()     # the 8 lattice rays
        lens = self._len
        out = []
        clear = None
        for k in range(8):
            n = (i + DI[k], j + DJ[k])
            verdict = known.get(n)
            if verdict is None:
                if clear is None:
                    clear = self._clearances(obs).tolist()
                # a point at the threshold to within rounding is free, so that a row
                # of points exactly s clear does not zigzag on the last bit
                verdict = clear[k] >= self._threshold - 1e-9
                known[n] = verdict
            # the ray itself must read free as well (it always does when the point is
            # s clear, since a diagonal move is shorter than s)
            out.append(verdict and rays[k] > lens[k] + 1e-9)
        return out

    def propose(self, obs: Observation) -> Point | None:
        """The next lattice point along the contour; None once the loop has closed."""
        state = (self.node[0], self.node[1], self.search_from)
        if state in self._seen:
            self.closed_at = self._seen[state]
            return None
        self._seen[state] = len(self.path) - 1
        free = self._free(obs)
        self._audit(obs, free)
        chosen = None
        for i in range(8):                      # Moore-neighbour search from the last blocked
            k = (self.search_from + self._rot * i) % 8
            if free[k]:
                chosen = k
                break
        if chosen is None:
            return None                         # an isolated free point: nowhere to go
        if all(free):
            # not beside the blocked region any more: head back towards where it was
            if self.contact is not None:
                self.drift += 1
            chosen = self.search_from
            self.node = (self.node[0] + DI[chosen], self.node[1] + DJ[chosen])
            q = self.point(self.node)
            self.path.append(q)
            return q
        # the next search starts at the blocked neighbour seen just before, as seen
        # from the new point: 90 degrees back after an axis move, 135 after a diagonal
        back = 2 if chosen % 2 == 0 else 3
        self.search_from = (chosen - self._rot * back) % 8
        self.node = (self.node[0] + DI[chosen], self.node[1] + DJ[chosen])
        q = self.point(self.node)
        self.path.append(q)
        return q


@dataclass
class BoundaryFollowingPlanner(AdaptiveStandoff, Planner):
    """What every planner that follows boundaries shares: standoff, turn side, dense ring.

    The standoff may fall during a run (:class:`~nspmr.planners.bug.loops.AdaptiveStandoff`);
    ``reset`` restores the configured one, and ``options`` reports it.  A
    planner that reads its scan as far as the sensor reaches sets
    ``dense = True``: its ring is then :func:`dense_ring` at the full range.
    """

    #: True: enough rays to be a standoff apart at the full range (else 72)
    dense: ClassVar[bool] = False

    standoff: float = option(0.3, low=0.0, low_open=True,
                             doc="distance kept from the boundary while following (m)")
    turn: str = option("left", choices=("left", "right"),
                       doc="at a hit point: turn left, keeping the obstacle on the right")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.rays is not None and self.rays % 8:
            self.refuse("rays", f"needs a multiple of 8 rays, got {self.rays}")
        self._configured_standoff = self.standoff
        self.set_standoff(self.standoff)

    def set_standoff(self, standoff: float) -> None:
        """Work at ``standoff`` from now on (with the pitch and what else depends on it)."""
        self.standoff = standoff
        # a lattice of half the standoff rounds a corner in several moves
        self.pitch = min(self.step, 0.5 * self.standoff)

    @abstractmethod
    def restart(self, obs: Observation) -> None:
        """Start the planner's algorithm afresh from here, as from a new start.

        Called after the standoff fell
        (:meth:`~nspmr.planners.bug.loops.AdaptiveStandoff.lower_standoff`).

        Parameters
        ----------
        obs : Observation
            This step's scan.
        """

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        if self.standoff != self._configured_standoff:
            self.set_standoff(self._configured_standoff)
        self.goal = goal
        self.mode = "goal"                  # every Bug planner begins with motion to goal
        self.hits = 0

    def options(self) -> dict:
        return {**super().options(), "standoff": self._configured_standoff}

    def sensor(self) -> SensorConfig:
        # a dense ring (5 degrees, or denser) that sees at least two standoffs and a step
        reach = max(self.sensor_range, 2 * self.standoff + self.step)
        default = dense_ring(reach, self.standoff) if self.dense else 72
        return SensorConfig(rays=self.rays or default, range=reach)

    def new_follower(self) -> BoundaryFollower:
        return BoundaryFollower(self.standoff, self.pitch, self.turn)

    def goal_in_reach(self, obs: Observation) -> bool:
        """Within a standoff and a step of the goal, with the goal ray free, go there."""
        return goal_in_reach(obs, self.standoff + self.step)

    def goal_step(self, obs: Observation) -> Point | None:
        """Motion to goal with this planner's step and bumper (see :func:`goal_step`)."""
        # progress of at least a quarter of the step or of the standoff, whichever is
        # shorter: on a grid map the robot's length may be two cells, its doors one
        return goal_step(obs, self.step, self.standoff, free_clearance(self.standoff, self.pitch),
                         0.25 * min(self.step, self.standoff))

    def to_goal(self, obs: Observation) -> Action | None:
        """The last move onto the goal, or in motion to goal a step towards it (None: neither).

        Parameters
        ----------
        obs : Observation
            This step's scan.

        Returns
        -------
        Action or None
            The move; None when the goal is out of reach and the robot is not
            in motion to goal, or motion to goal has just met a hit point.
        """
        if self.goal_in_reach(obs):
            return Action.move_to(self.goal)
        if self.mode == "goal":
            q = self.goal_step(obs)
            if q is not None:
                return Action.move_to(q)
        return None

    def follower_stopped(self, obs: Observation, follower: BoundaryFollower,
                         verdict: str) -> Action:
        """The follower proposes no move: it is boxed in, or its loop has closed.

        Boxed in, the standoff falls
        (:meth:`~nspmr.planners.bug.loops.AdaptiveStandoff.follow_stuck`); a
        closed loop is the source's ``verdict`` if it proves it
        (:meth:`~nspmr.planners.bug.loops.AdaptiveStandoff.loop_verdict`).  Either
        way, a planner that restarts at a smaller standoff acts again at once.

        Parameters
        ----------
        obs : Observation
            This step's scan.
        follower : BoundaryFollower
            The follower that stopped.
        verdict : str
            The source's rule for a closed loop, quoted in the result's message.

        Returns
        -------
        Action
            The verdict, a give-up, or the first action after the restart.
        """
        if follower.closed_at is None:
            stop = self.follow_stuck(obs)
        else:
            stop = self.loop_verdict(obs, follower, verdict)
        return stop if stop is not None else self.act(obs)
