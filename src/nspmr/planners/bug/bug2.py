"""Bug2 (Lumelsky & Stepanov).

Source: V. J. Lumelsky and A. A. Stepanov, "Path-planning strategies for a
point mobile automaton moving amidst unknown obstacles of arbitrary shape",
Algorithmica 2 (1987) 403-430; as summarised in sec. 2 and Fig. 2 of the
NSPMR paper.

1. Motion to goal along the m-line, the segment from the start to the goal,
   until an obstacle is hit at the hit point H_i.
2. Follow the boundary until the m-line is met again at a point nearer the
   goal than H_i from which the robot can move towards the goal: that is the
   leave point L_i; go to 1.
3. If the robot returns to H_i first, the goal is unreachable.

Boundary following and its loop test are the shared ones of
:mod:`nspmr.planners.bug.boundary`.  When a following move crosses the m-line
nearer the goal than H_i, the robot stops at the crossing (a part of a free
move is free) and tests there whether it can leave, so every leave point,
and hence every later hit point, lies exactly on the m-line; if it cannot
leave it completes the move and follows on.  Where the m-line leaves the
followed obstacle but another one, within the standoff's reach, blocks the
first step, that point becomes the next hit point (a point robot would leave
and hit the other obstacle at once).

Stops: back at H_i (step 3) is the source's verdict, ``unreachable``, only on
a loop that proves it (:func:`nspmr.planners.bug.loops.loop_problem`).  A loop
that proves nothing (a passage narrower than the follower can pass, a loop
through free space or one that misses the hit point), or a follower with no
free neighbour, lowers the standoff and restarts Bug2 (the m-line from there)
from where the robot stands (see :mod:`nspmr.planners.bug.boundary`); at the least
standoff the planner gives up (``gave_up``), naming why.
"""

from __future__ import annotations

from dataclasses import dataclass

from nspmr.core.observation import Observation, Point

from ..base import Action
from .boundary import BoundaryFollowingPlanner, distance, segment_intersection


@dataclass
class Bug2(BoundaryFollowingPlanner):
    """Bug2: follow each obstacle until the m-line is met again nearer the goal."""

    name = "bug2"
    reference = "Lumelsky & Stepanov 1987, Bug2"

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        self.start = start                            # the m-line runs from here to the goal
        self.pending: Point | None = None             # rest of a move cut at the m-line

    def restart(self, obs: Observation) -> None:
        """Bug2 afresh from here (after the standoff fell): the m-line starts here."""
        self.start = obs.position
        self.mode = "goal"
        self.pending = None

    def act(self, obs: Observation) -> Action:
        action = self.to_goal(obs)                         # step 1: along the m-line
        if action is not None:
            return action
        if self.mode == "goal":
            self._hit(obs)                                 # the hit point H_i
        if self.pending is not None:                       # on the m-line, nearer than H_i
            rest, self.pending = self.pending, None
            return self._leave(obs) or self._blocked_leave(obs, rest) or Action.move_to(rest)
        q = self.follower.propose(obs)                     # step 2: follow the boundary
        if q is None:
            return self.follower_stopped(obs, self.follower, "step 3: back at the hit point "
                                         "without meeting the m-line nearer the goal")
        m = segment_intersection(obs.position, q, self.start, self.goal)
        if m is not None and distance(m, self.goal) < self.d_hit - 1e-9:
            self.tangent = (q[0] - obs.position[0], q[1] - obs.position[1])
            if distance(m, obs.position) < 1e-9:
                return self._leave(obs) or self._blocked_leave(obs, q) or Action.move_to(q)
            self.pending = q
            return Action.move_to(m)
        return Action.move_to(q)

    def _hit(self, obs: Observation) -> None:
        self.hits += 1
        self.mark("hit", obs, f"H{self.hits}")
        self.follower = self.new_follower()
        self.follower.begin(obs, obs.goal_bearing)
        self.d_hit = distance(obs.position, self.goal)
        self.mode = "follow"

    def _leave(self, obs: Observation) -> Action | None:
        """Step 2: leave here if the robot can move towards the goal."""
        q = self.goal_step(obs)
        if q is None:
            return None
        self.mark("leave", obs, f"L{self.hits}")
        self.mode = "goal"
        return Action.move_to(q)

    def _blocked_leave(self, obs: Observation, q: Point) -> Action | None:
        """The m-line leaves the followed obstacle here, but something else blocks the goal.

        A point robot would leave and hit that other obstacle at once; with a
        standoff it cannot even start, so this point becomes the next hit point.
        The m-line leaves the obstacle where the goal lies on the free side of
        the boundary (to the left of the motion when the obstacle is on the right).
        """
        tx, ty = self.tangent
        gx, gy = self.goal[0] - obs.position[0], self.goal[1] - obs.position[1]
        side = tx * gy - ty * gx
        outward = side > 0 if self.turn == "left" else side < 0
        if not outward:
            return None
        self.mark("leave", obs, f"L{self.hits} (blocked)")
        self._hit(obs)
        return self.act(obs)
