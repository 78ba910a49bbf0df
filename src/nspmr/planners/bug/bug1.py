"""Bug1 (Lumelsky & Stepanov).

Source: V. J. Lumelsky and A. A. Stepanov, "Path-planning strategies for a
point mobile automaton moving amidst unknown obstacles of arbitrary shape",
Algorithmica 2 (1987) 403-430; as summarised in sec. 2 and Fig. 1 of the
NSPMR paper.

1. Motion to goal along the straight line until an obstacle is hit, at the
   hit point H_i.
2. Circumnavigate the obstacle, remembering the point L_i of the loop
   closest to the goal, until back at H_i.
3. Go to L_i along the shorter way round the boundary.
4. At L_i, if the way towards the goal is blocked, the goal is unreachable;
   otherwise leave and go to 1.

With a standoff, "blocked at L_i" can also mean that another obstacle stands
within the bumper's reach beyond the loop just made.  So a blocked L_i
ends the run only when it is no nearer the goal than the hit point of its
loop (the classic test: the loop made no progress); otherwise L_i becomes
the hit point of a new loop.

Boundary following and its loop test are the shared ones of
:mod:`nspmr.planners.bug.boundary`.  Step 3 replays points already visited on the
loop, forwards or in reverse, whichever way is shorter, so it retraces moves
already made.  Each new hit point is nearer the goal than the last by at least a
quarter step (after a leave) or a quarter pitch (a blocked L_i), so the run
always ends.

Stops: step 4's blocked L_i is the source's verdict, ``unreachable``, only on
a loop that proves it (:func:`nspmr.planners.bug.loops.loop_problem`).  A loop
that proves nothing (a passage narrower than the follower can pass, a loop
through free space or one that misses the hit point), or a follower with no
free neighbour, lowers the standoff and restarts Bug1 from where the robot
stands (see :mod:`nspmr.planners.bug.boundary`); at the least standoff the planner
gives up (``gave_up``), naming why.
"""

from __future__ import annotations

from dataclasses import dataclass

from nspmr.core.observation import Observation, Point

from ..base import Action
from .boundary import BoundaryFollowingPlanner, distance


@dataclass
class Bug1(BoundaryFollowingPlanner):
    """Bug1: a whole loop round each obstacle, then leave at its point nearest the goal."""

    name = "bug1"
    reference = "Lumelsky & Stepanov 1987, Bug1"

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        self.replay: list[Point] = []

    def act(self, obs: Observation) -> Action:
        action = self.to_goal(obs)                            # step 1: motion to goal
        if action is not None:
            return action
        if self.mode == "goal":                               # an obstacle: the hit point H_i
            self.hits += 1
            self.mark("hit", obs, f"H{self.hits}")
            self._begin_loop(obs)
        if self.mode == "loop":                               # step 2: circumnavigate
            q = self.follower.propose(obs)
            if q is not None:
                return Action.move_to(q)
            if self.follower.closed_at is None:
                stop = self.follow_stuck(obs)
                return stop if stop is not None else self.act(obs)
            self._plan_return(self.follower.closed_at)
            self.mode = "return"
        if self.replay:                                       # step 3: go to L_i
            return Action.move_to(self.replay.pop())
        q = self.goal_step(obs)
        if q is not None:                                     # step 4: leave at L_i
            self.mark("leave", obs, f"L{self.hits}")
            self.mode = "goal"
            return Action.move_to(q)
        if distance(obs.position, self.goal) > self.loop_start_distance - 0.25 * self.pitch:
            stop = self.loop_verdict(obs, self.follower, "step 4: the way to the goal from L_i, "
                                     "the loop's closest point, is blocked")
            return stop if stop is not None else self.act(obs)
        # blocked, but nearer the goal than this loop began: whatever stands in the way
        # lies beyond the loop just made, so L_i is the hit point of a new one
        self.hits += 1
        self.mark("hit", obs, f"H{self.hits}")
        self._begin_loop(obs)
        return self.act(obs)

    def restart(self, obs: Observation) -> None:
        """Bug1 afresh from here (after the standoff fell): motion to goal."""
        self.mode = "goal"
        self.replay = []

    def _begin_loop(self, obs: Observation) -> None:
        self.follower = self.new_follower()
        self.follower.begin(obs, obs.goal_bearing)
        self.loop_start_distance = distance(obs.position, self.goal)
        self.mode = "loop"

    def _plan_return(self, start: int) -> None:
        """The shorter way from here (back where the loop began, ``path[start]``) to L_i."""
        path = self.follower.path
        best = min(range(len(path)), key=lambda i: distance(path[i], self.goal))
        arcs = [0.0]
        for a, b in zip(path, path[1:]):
            arcs.append(arcs[-1] + distance(a, b))
        backward = path[best:-1]                 # in reverse: pop() takes the last first
        if best >= start:
            forward = path[start + 1:best + 1]
            if arcs[best] - arcs[start] < arcs[-1] - arcs[best]:
                self.replay = forward[::-1]
                return
        self.replay = backward
