"""TangentBug (Kamon, Rivlin & Rimon).

Source: I. Kamon, E. Rivlin and E. Rimon, "A new range-sensor based globally
convergent navigation algorithm for mobile robots", Proc. IEEE ICRA 1996; and
I. Kamon, E. Rimon and E. Rivlin, "TangentBug: A range-sensor-based navigation
algorithm", The International Journal of Robotics Research 17(9) (1998)
934-953.  Reference [14] of the NSPMR paper (sec. 2).

1. The local tangent graph (LTG): the scan's intervals of continuity, whose
   endpoints O_i are its nodes; the target T is a node when the way to it is
   free (up to T, or up to the range R when T is farther).
2. Motion to goal: move towards the node that minimises h(x, O_i) = d(x, O_i)
   + d(O_i, T), until T is reached or h stops decreasing (a local minimum).
3. Boundary following: follow the blocking obstacle in the direction of the
   node last pursued, recording d_followed (the least d(., T) along it) and
   d_reach (the least d(., T) over the free disk); when d_reach < d_followed,
   leave towards the point of d_reach and go to 2.
4. A completed loop round the followed obstacle first: T is unreachable.

The scan's geometry (discontinuities, nodes, the blocking obstacle, the free
disk) is :mod:`nspmr.planners.bug.ltg`; boundary following, its loop test and
the bumper are the shared ones (:mod:`nspmr.planners.bug.boundary`).  Every
move runs along a ray, shorter than its reading, or retraces a move made.
Decisions for a robot with a standoff s, a ring and a step delta (each is
tested in ``tests/planners/test_tangentbug.py``; the reasons at length are in
``docs/planners/bug-family.md``):

* Ring: 360 rays of the scenario's range, at least 2 s + delta.
* Moves to a node (step 2): along the first ray beyond its aim point V (s +
  pitch/2 off P), shortened by the bumper; hugging P, the move turns away
  from it ray by ray, up to 90 degrees (:meth:`TangentBug._step_towards`).
  T is a node when its ray is free and the bumper lets the robot travel
  min(d(x, T) - s - delta, R - s) towards it (:meth:`TangentBug.goal_is_free`).
* Local minimum (step 2): h above this episode's least h by tol = delta/2 +
  R 2 pi / rays, no improvement by delta/10 for 4 + 2 ceil(tol / (delta/4))
  steps, or no node to move towards.
* Which obstacle, which side (step 3): the blocking obstacle, approached at
  its nearest hit (failing that, the pursued node's, or the nearest); the
  follower turns so that following continues the motion towards V
  (``choose_side``; otherwise, or without a pursued node, ``turn``).
* d_followed (step 3): over the points stood on in this episode and the
  points a standoff in front of the followed obstacle's hits; a leave needs
  d_reach below it by pitch/2; the test comes before the update.
* The leave and the record (termination): a leave records D = d_reach +
  pitch/4 and moves along the ray of d_reach (or straight for T while T is a
  free node) until d(x, T) < D; motion to goal then takes only steps ending
  nearer T than D.  So D falls at every leave and every run ends; an
  obstacle met on the leave ray starts a new episode with d_followed = D,
  whose loop proves nothing (Z was seen).
* Squeezed in: a follower with no free lattice point retraces the last move
  and begins again, at most 50 times per episode.
* Stops: step 4 gives ``unreachable`` only on a loop that proves it
  (:func:`nspmr.planners.bug.loops.loop_problem`, and not after a blocked
  leave ray); otherwise the standoff falls and TangentBug restarts from
  where it stands, or gives up at the least standoff (``gave_up``).  Modes
  that fail to settle are a broken invariant: ``PlannerError``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nspmr.core.errors import PlannerError
from nspmr.core.observation import Observation, Point, SensorConfig
from nspmr.planners.options import option

from ..base import Action
from .boundary import BoundaryFollower, BoundaryFollowingPlanner, distance, free_clearance
from .loops import loop_problem
from .ltg import (
    TWO_PI,
    Candidate,
    Node,
    aimed,
    blocking_ray,
    continuity_labels,
    followed_ray,
    followed_rays,
    free_lengths,
    hit_offsets,
    ltg_nodes,
    node_candidates,
    range_breaks,
    reach,
)

__all__ = ["Candidate", "Node", "TangentBug", "aimed", "continuity_labels", "free_lengths",
           "hit_offsets", "ltg_nodes", "range_breaks"]


@dataclass
class TangentBug(BoundaryFollowingPlanner):
    """The source's planner; see the module docstring for every decision."""

    name = "tangentbug"
    reference = "Kamon, Rivlin & Rimon, TangentBug (ICRA 1996; IJRR 17(9) 1998)"

    choose_side: bool = option(True)   # follow in the direction of the node last pursued (step 3)

    def set_standoff(self, standoff: float) -> None:
        super().set_standoff(standoff)
        self.aim_clearance = self.standoff + 0.5 * self.pitch      # s_a
        self.gap = 2.0 * self.standoff                             # a passable gap
        self.line_tolerance = 0.5 * self.standoff
        self.leave_margin = 0.5 * self.pitch

    def sensor(self) -> SensorConfig:
        return SensorConfig(rays=self.rays or 360,
                            range=max(float(self.sensor_range), 2 * self.standoff + self.step))

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        self.goal = (float(goal[0]), float(goal[1]))
        cfg = self.sensor()
        self.tol = 0.5 * self.step + cfg.range * TWO_PI / cfg.rays
        self.max_stall = 4 + 2 * math.ceil(self.tol / (0.25 * self.step))
        self.record = math.inf            # D: d_reach + pitch/4 at the last leave
        self.leaves = 0
        self.follower: BoundaryFollower | None = None
        self.trail: list[Point] = []
        self.counts = {"motion_to_goal_steps": 0, "boundary_steps": 0, "leave_steps": 0}
        self.reasons: dict[str, int] = {}
        self._start_motion_to_goal()

    def restart(self, obs: Observation) -> None:
        """TangentBug afresh from here (after the standoff fell): motion to goal, no record."""
        self.record = math.inf
        self.follower = None
        self.trail = [obs.position]
        self._start_motion_to_goal()

    def stats(self) -> dict:
        return {**self.counts, "boundary_episodes": self.hits, "leaves": self.leaves,
                "local_minima": dict(self.reasons)}

    # ------------------------------------------------------------ the main loop

    def act(self, obs: Observation) -> Action:
        if not self.trail or self.trail[-1] != obs.position:
            self.trail.append(obs.position)             # the way back, for backing off
            del self.trail[:-200]
        if self.goal_in_reach(obs):
            return Action.move_to(self.goal)
        # each pass either acts or changes mode; a leave lowers the record, so
        # the passes cannot cycle (goal -> follow -> goal -> follow at most)
        for _ in range(6):
            if self.mode == "goal":
                action = self._motion_to_goal(obs)
            else:
                action = self._boundary_following(obs)
            if action is not None:
                return action
        raise PlannerError("internal error: the modes did not settle")

    # ------------------------------------------------------------ step 1: the LTG

    def candidates(self, obs: Observation) -> list[Candidate]:
        """The LTG nodes the robot can see, with their heuristic distances, best first."""
        out = []
        if self.goal_is_free(obs):
            out.append(Candidate(obs.goal_distance, None, None, self.goal))
        out += node_candidates(obs, self.goal, self.gap, self.line_tolerance, self.aim_clearance)
        out.sort(key=lambda c: c.h)
        return out

    def goal_is_free(self, obs: Observation) -> bool:
        """T is a node: its ray reads beyond min(d, R) and the bumper lets the robot go on."""
        d = obs.goal_distance
        big_r = obs.max_range
        if d <= big_r:
            if not obs.goal_range > d + 1e-9:
                return False
        elif obs.goal_range < big_r:
            return False
        need = max(min(d - self.standoff - self.step, big_r - self.standoff), 0.25 * self.step)
        base = d if d <= big_r else big_r
        # points within a standoff and a pitch of the robot do not count: the
        # moves slide round them (see _step_towards)
        free = free_lengths(obs, np.array([obs.goal_bearing]), np.array([base]),
                            self.standoff, free_clearance(self.standoff, self.pitch),
                            ignore_within=self.standoff + self.pitch)[0]
        return free >= need - 1e-9

    def _step_towards(self, obs: Observation, c: Candidate) -> Point | None:
        """A bumpered step towards a candidate, or None if the bumper refuses it.

        When the robot hugs an obstacle corner (it is within the standoff of
        it), the straight line to V, or to T, may pass nearer the corner than
        the bumper allows.  The step then turns away from the corner, ray by
        ray, up to 90 degrees, and takes the first ray the bumper allows: the
        robot slides round the corner's standoff circle, as a point robot
        slides round the corner itself.  Towards a node it turns to the node's
        free side; towards T, away from the nearest obstacle point.
        """
        n = len(obs.ranges)
        spacing = TWO_PI / n
        if c.node is None or c.ray is None:
            q = self.goal_step(obs)                          # shared bumper, towards T
            if q is not None:
                return q
            g = obs.goal_bearing
            near = int(np.argmin(obs.ranges))
            side = -1 if 0.0 < (float(obs.angles[near]) - g) % TWO_PI < math.pi else +1
            f = g / spacing
            first = (math.ceil(f + 1e-9) if side > 0 else math.floor(f - 1e-9)) % n
        else:
            side, first = c.node.side, c.ray
        ks = (first + side * np.arange(n // 4 + 1)) % n
        # the same bumper for all these rays at once, to skip the refused ones quickly
        reading = obs.ranges[ks]
        base = np.where(reading < obs.max_range, reading - self.standoff, self.step)
        room = free_lengths(obs, obs.angles[ks], np.minimum(base, self.step), self.standoff,
                            free_clearance(self.standoff, self.pitch))
        for k in ks[room > 0.0]:
            q = self.goal_step(aimed(obs, float(obs.angles[k]), float(obs.ranges[k])))
            if q is not None:
                return q
        return None

    # ------------------------------------------------------------ step 2: motion to goal

    def _start_motion_to_goal(self, obs: Observation | None = None, leave_ray: int | None = None,
                              leave_target: Point | None = None) -> None:
        self.mode = "goal"
        self.h_min = math.inf
        self.stall = 0
        # after a leave: the way back to the leave point L, and the leave ray
        self.leave_ray = leave_ray
        self.leave_target = leave_target
        self.promise_path = [obs.position] if obs is not None else []
        self.on_leave_ray = leave_ray is not None
        self.last_on_ray = 0                  # index in promise_path of the last point on it
        self.retracing = False
        self.committed = False

    def _motion_to_goal(self, obs: Observation) -> Action | None:
        if obs.goal_distance >= self.record:
            return self._keep_the_promise(obs)
        cands = self.candidates(obs)
        chosen, q = None, None
        for c in cands:                    # the best node the robot can move towards
            q = self._step_towards(obs, c)
            if q is not None:
                chosen = c
                break
        best_node = next((c for c in cands if c.node is not None), None)
        pursued = chosen if chosen is not None and chosen.node is not None else best_node
        if chosen is None or q is None:
            reason = "no free LTG edge"
        elif chosen.h > self.h_min + self.tol:
            reason = "h increased"                         # step 2: a local minimum
        elif self.stall >= self.max_stall:
            reason = "h stalled"
        elif distance(q, self.goal) >= self.record:
            reason = "no progress below the record"        # d(x, T) must stay below D
        else:
            if chosen.h < self.h_min - 0.1 * self.step:
                self.stall = 0
            else:
                self.stall += 1
            self.h_min = min(self.h_min, chosen.h)
            self.counts["motion_to_goal_steps"] += 1
            return Action.move_to(q)
        self._begin_boundary(obs, pursued, reason)
        return None

    def _keep_the_promise(self, obs: Observation) -> Action | None:
        """After a leave, until d(x, T) < D: the transition to the point Z of d_reach.

        The robot moves straight along the leave ray towards Z, which is nearer
        T than D, except that it goes straight for T whenever T is a free node
        (d(x, T) then falls at every step).  If it is off the leave ray and T
        is no longer free, it first retraces its moves back to the ray (and
        from then on keeps to the ray).  If the
        bumper stops it on the leave ray (something the scan at L missed), that
        point is the hit point of a new episode of boundary following, which
        starts with d_followed = D.
        """
        if not self.committed and self.goal_is_free(obs):
            q = self.goal_step(obs)
            if q is not None and distance(q, self.goal) <= obs.goal_distance - 0.05 * self.step:
                self.on_leave_ray = False
                self.promise_path.append(q)
                self.counts["motion_to_goal_steps"] += 1
                return Action.move_to(q)
        if not self.on_leave_ray:
            self.committed = self.retracing = True
        if self.retracing:
            if len(self.promise_path) > self.last_on_ray + 1:
                self.promise_path.pop()
                self.counts["leave_steps"] += 1
                return Action.move_to(self.promise_path[-1])   # retrace a move made
            self.retracing = False                             # back on the leave ray
            self.on_leave_ray = True
        q = self._leave_ray_step(obs)
        if q is not None:
            self.promise_path.append(q)
            self.last_on_ray = len(self.promise_path) - 1
            self.counts["leave_steps"] += 1
            return Action.move_to(q)
        self._begin_boundary(obs, None, "leave ray blocked", aim=self.leave_target)
        return None

    def _leave_ray_step(self, obs: Observation) -> Point | None:
        """A step along the ray that achieved d_reach, towards the point that achieved it."""
        z = self.leave_target
        if z is None or distance(obs.position, z) <= 1e-9:
            return None
        rem = distance(obs.position, z)
        n = len(obs.ranges)
        if self.leave_ray == n:
            a, reading = obs.goal_bearing, obs.goal_range
        else:
            a, reading = float(obs.angles[self.leave_ray]), float(obs.ranges[self.leave_ray])
        if rem <= self.step and reading > rem + 1e-9:
            return z                                       # the rest of a free segment
        return self.goal_step(aimed(obs, a, reading, target=z))

    # ------------------------------------------------------------ step 3: boundary following

    def _begin_boundary(self, obs: Observation, pursued: Candidate | None, reason: str,
                        aim: Point | None = None) -> None:
        self.hits += 1
        self.reasons[reason] = self.reasons.get(reason, 0) + 1
        self.mark("hit", obs, f"H{self.hits} ({reason})")
        node = pursued.node if pursued is not None else None
        # the direction of the motion to goal that ended here: towards V (or Z)
        if aim is None and pursued is not None and node is not None:
            aim = pursued.aim
        self.pursued_aim = aim if self.choose_side else None
        # the obstacle to follow: at a local minimum of motion to goal, the
        # blocking obstacle (the one the segment [x, T] meets), approached at
        # its nearest point; failing that (or on a blocked leave ray), the
        # pursued node's obstacle, or the nearest one
        blocking = self.blocking_ray(obs) if reason != "leave ray blocked" else None
        if blocking is not None:
            self.approach_ray = blocking
        else:
            self.approach_ray = node.ray if node is not None else int(np.argmin(obs.ranges))
        self.follower = None
        self.backoffs = 0
        self.mode = "approach"
        self.after_blocked_leave = reason == "leave ray blocked"
        self.d_followed = min(obs.goal_distance, self.record)
        self.fresh = True

    def blocking_ray(self, obs: Observation) -> int | None:
        """The ray of the nearest point of the blocking obstacle (see :func:`.ltg.blocking_ray`)."""
        return blocking_ray(obs, self.gap, self.line_tolerance)

    def followed_ray(self, obs: Observation, ray: int | None) -> int:
        """The ray of the nearest point of the obstacle ``ray`` hits (:func:`.ltg.followed_ray`)."""
        return followed_ray(obs, ray, self.gap, self.line_tolerance)

    def following_side(self, position: Point, toward: float) -> str:
        """Step 3: the turn that continues the motion to goal along the obstacle at ``toward``.

        The robot was heading for V.  If V lies counter-clockwise of the
        obstacle's bearing (less than half a turn), going on that way keeps the
        obstacle on the right: turn left.  Otherwise turn right.  Without a
        pursued node, the fixed ``turn``.
        """
        if self.pursued_aim is None:
            return self.turn
        vx, vy = self.pursued_aim
        phi = math.atan2(vy - position[1], vx - position[0])
        delta = (phi - toward) % TWO_PI
        return "left" if 0.0 < delta < math.pi else "right"

    def _boundary_following(self, obs: Observation) -> Action | None:
        if self._leave_test(obs):
            return None
        self.counts["boundary_steps"] += 1
        if self.mode == "approach":
            a = float(obs.angles[self.approach_ray])
            q = self.goal_step(aimed(obs, a, float(obs.ranges[self.approach_ray])))
            if q is not None:
                return Action.move_to(q)
            self.mode = "begin"                 # the hit point of this episode
        if self.mode == "begin":
            # the shared follower takes over, beside the obstacle it approached
            toward = float(obs.angles[self.followed_ray(obs, self.approach_ray)])
            self.follow_turn = self.following_side(obs.position, toward)
            self.follower = BoundaryFollower(self.standoff, self.pitch, self.follow_turn)
            self.follower.begin(obs, toward)
            self.mode = "follow"
        if self.follower is None:
            raise PlannerError("internal error: boundary following without a follower")
        q = self.follower.propose(obs)
        if q is None:
            return self._follower_stopped(obs, self.follower)
        return Action.move_to(q)

    def _follower_stopped(self, obs: Observation, follower: BoundaryFollower) -> Action:
        """The follower proposes no move: step 4 on a closed loop, else it is squeezed in."""
        if follower.closed_at is not None:
            verdict = "step 4: completed a loop round the followed obstacle without " \
                      "d_reach < d_followed"
            if self.after_blocked_leave and loop_problem(follower) is None:
                # the one case where the source's rule is no proof (the module
                # docstring, "the leave"): Z was seen, but the leave ray was blocked
                stop = self.lower_standoff(obs, "step 4 without proof: the loop began "
                                           "where the leave ray towards Z was blocked")
            else:
                stop = self.loop_verdict(obs, follower, verdict)
            return stop if stop is not None else self.act(obs)
        if len(follower.path) == 1 and len(self.trail) > 1 and self.backoffs < 50:
            # the robot squeezed into a gap the follower's lattice cannot
            # pass (no neighbour is free): retrace the last move, start again
            self.backoffs += 1
            self.trail.pop()
            self.mode = "begin"
            return Action.move_to(self.trail[-1])
        stop = self.follow_stuck(obs)
        return stop if stop is not None else self.act(obs)

    def free_disk(self, obs: Observation, limit: float, followed_ray: int | None = None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The straight reach of every ray and of the goal ray (the last entry).

        Returns, per ray, the distance from T to the segment the robot can
        travel along it (inf where a cheap lower bound is already ``limit``
        or more) and the x and y of its point nearest T (:func:`.ltg.reach`);
        whether the ray's hit lies on the followed obstacle (the interval of
        the nearest hit, or of ``followed_ray``'s hit when that ray sees one:
        :func:`.ltg.followed_rays`); and the distance from T to the point a
        standoff in front of the ray's hit (inf for rays that see nothing).
        """
        dist, zx, zy, front = reach(obs, self.goal, self.standoff,
                                    free_clearance(self.standoff, self.pitch), limit)
        followed = followed_rays(obs, self.gap, self.line_tolerance, followed_ray)
        return dist, zx, zy, followed, front

    def _leave_test(self, obs: Observation) -> bool:
        """Step 3: leave when d_reach < d_followed; True if the robot leaves now."""
        # until the follower starts, the followed obstacle is the one approached
        anchor = self.approach_ray if self.mode == "approach" else None
        dist, zx, zy, followed, front = self.free_disk(obs, self.d_followed, anchor)
        # the followed obstacle as the robot can stand by it: a standoff in front
        on_followed = float(front[followed].min()) if followed.any() else math.inf
        if self.fresh:                       # what the episode's start already shows
            self.d_followed = min(self.d_followed, on_followed)
            self.fresh = False
        k = int(np.argmin(dist))
        d_reach = float(dist[k])
        if d_reach < self.d_followed - self.leave_margin:
            self.leaves += 1
            self.mark("leave", obs, f"L{self.hits}")
            # D, the promise: the robot will get nearer T than this before it
            # follows a boundary again (Z, at d_reach, is straight ahead)
            self.record = d_reach + 0.5 * self.leave_margin
            self._start_motion_to_goal(obs, k, (float(zx[k]), float(zy[k])))   # step 2
            return True
        self.d_followed = min(self.d_followed, obs.goal_distance, on_followed)
        return False
