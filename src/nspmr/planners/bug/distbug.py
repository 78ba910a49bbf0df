"""DistBug (Kamon & Rivlin).

Source: I. Kamon and E. Rivlin, "Sensory-based motion planning with global
proofs", IEEE Transactions on Robotics and Automation 13(6) (1997) 814-822.

1. Motion to goal: go straight towards the target T until
   a. T is reached: stop; or
   b. an obstacle is reached, at the hit point H_i: go to 2.
2. Boundary following: follow the obstacle boundary, recording d_min(T), the
   smallest distance to T reached so far on this boundary, until
   a. T is visible: d(x, T) - F <= 0, where F is the free range in the
      direction of T (the reading of the range sensor along the goal ray);
      leave and go to 1;
   b. the range-based leaving condition holds:
      d(x, T) - F <= d_min(T) - Step, where Step is a predefined constant;
      leave and go to 1;
   c. the robot completes a loop and returns to H_i: T is unreachable, stop.

Condition 2b says that, by moving straight at T from x, the robot is sure to
get at least Step nearer T than it ever got on this boundary, so each hit
point is at least Step nearer T than the last one and the run ends.

Boundary following, its loop test (step 2c) and the bumper of motion to goal
are the shared ones (:mod:`nspmr.planners.bug.boundary`,
:mod:`nspmr.planners.bug.motion`).  Decisions where the source is vague, or a
robot that keeps a standoff s needs a reading (each is tested in
``tests/planners/test_distbug.py``; the reasons at length are in
``docs/planners/bug-family.md``):

* Step is the shorter of the robot's step delta and s, the least progress
  motion to goal accepts (``leave_step`` overrides it): with delta alone, a
  grid map's robot of two cells could never leave through a one-cell door.
* d_min(T) is recorded over the points of this boundary actually visited,
  the hit point included, before the leave test at each point.
* F is the free *travel* towards T that the bumper allows by this scan
  (:func:`~nspmr.planners.bug.motion.free_travel`): d(x, T) when the goal ray
  sees T (condition 2a), else its reading less s, cut where points seen
  beside the goal ray come within s of it.
* The ring is dense enough to read F as far as the sensor reaches
  (:func:`~nspmr.planners.bug.boundary.dense_ring`; ``rays`` overrides it).
* A leave also needs the first step of motion to goal to be possible.
* The following side is the shared fixed ``turn`` (the source lets the
  robot choose it; its optional reversal is not built).
* Broken promises: a hit point more than Step/2 farther than its leave
  promised (an obstacle point the scan missed) sets a bar: from then on the
  robot leaves only from points nearer T than that hit point less Step, so
  the run still ends with ``reached`` or ``unreachable``.
* Stops: step 2c gives ``unreachable`` only on a loop that proves it
  (:func:`nspmr.planners.bug.loops.loop_problem`); otherwise, or with a
  follower boxed in, the standoff falls and DistBug restarts from where it
  stands, or gives up at the least standoff (``gave_up``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from nspmr.core.observation import Observation, Point
from nspmr.planners.options import option

from ..base import Action
from .boundary import BoundaryFollowingPlanner, free_clearance, free_travel


@dataclass
class DistBug(BoundaryFollowingPlanner):
    """DistBug: leave the boundary once the free range towards T promises progress."""

    name = "distbug"
    reference = "Kamon & Rivlin 1997, DistBug"
    dense = True                 # F is read as far as the sensor reaches

    leave_step: float | None = option(None, kind="float", low=0.0, low_open=True,
                                      doc="Step of condition 2b (m); None: min(step, standoff)")

    @property
    def Step(self) -> float:  # noqa: N802 - the source's name for the constant
        """Step of condition 2b: ``leave_step``, or the shorter of delta and the standoff."""
        if self.leave_step is not None:
            return float(self.leave_step)
        return float(min(self.step, self.standoff))

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        self.d_min = math.inf
        self.promise: float | None = None     # where the last leave said the next hit would be
        self.bar = math.inf                    # leave only from points nearer than this
        self.counts = {"leaves_goal_visible": 0, "leaves_range": 0, "broken_promises": 0}

    def stats(self) -> dict:
        return dict(self.counts)

    def act(self, obs: Observation) -> Action:
        action = self.to_goal(obs)                            # step 1 (1a: the last move)
        if action is not None:
            return action
        if self.mode == "goal":
            self._hit(obs)                                    # step 1b: hit point H_i
        else:
            self.d_min = min(self.d_min, obs.goal_distance)   # step 2: record d_min(T)
            leave = self._leave(obs)
            if leave is not None:
                return leave
        q = self.follower.propose(obs)                        # step 2: follow the boundary
        if q is not None:
            return Action.move_to(q)
        return self.follower_stopped(obs, self.follower, "step 2c: back at the hit point; no "
                                     "leaving condition held on the whole loop")

    def restart(self, obs: Observation) -> None:
        """DistBug afresh from here (after the standoff fell): motion to goal."""
        self.mode = "goal"
        self.d_min = math.inf
        self.promise = None
        self.bar = math.inf

    def _hit(self, obs: Observation) -> None:
        d = obs.goal_distance
        if self.promise is not None and d > self.promise + 0.5 * self.Step:
            # the scan missed what stopped motion to goal: see "broken promises"
            self.counts["broken_promises"] += 1
            self.mark("broken", obs, f"promised {self.promise:.3f} m")
            self.bar = min(self.bar, d - self.Step)
        self.promise = None
        self.hits += 1
        self.mark("hit", obs, f"H{self.hits}")
        self.follower = self.new_follower()
        self.follower.begin(obs, obs.goal_bearing)
        self.d_min = d                                        # d_min(T) on this boundary
        self.mode = "follow"

    def _leave(self, obs: Observation) -> Action | None:
        """Steps 2a and 2b: leave the boundary if a leaving condition holds here."""
        d = obs.goal_distance
        if d >= self.bar:
            return None
        F = free_travel(obs, self.standoff, free_clearance(self.standoff, self.pitch),
                        self.standoff + self.step)
        if d - F <= 0.0:                                      # step 2a: T is visible
            kind, promise = "goal visible", 0.0
        elif d - F <= self.d_min - self.Step:                 # step 2b: range-based leaving
            kind, promise = "d - F <= d_min - Step", d - F
        else:
            return None
        q = self.goal_step(obs)
        if q is None:                                         # cannot even start towards T
            return None
        self.counts["leaves_goal_visible" if kind == "goal visible" else "leaves_range"] += 1
        self.mark("leave", obs, f"L{self.hits} ({kind})")
        self.promise = promise
        self.mode = "goal"
        return Action.move_to(q)
