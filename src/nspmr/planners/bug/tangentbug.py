"""TangentBug (Kamon, Rivlin & Rimon).

Source: I. Kamon, E. Rivlin and E. Rimon, "A new range-sensor based globally
convergent navigation algorithm for mobile robots", Proc. IEEE ICRA 1996; and
I. Kamon, E. Rimon and E. Rivlin, "TangentBug: A range-sensor-based navigation
algorithm", The International Journal of Robotics Research 17(9) (1998)
934-953.  Reference [14] of the NSPMR paper (sec. 2).

The robot reads a ring of range rays of range R (the paper's d) and
alternates two behaviours:

1. The local tangent graph (LTG).  The scan is cut into intervals of
   continuity at its range discontinuities.  The endpoints of the intervals
   are the LTG nodes O_i; the target T is a node as well when the way towards
   it is free (up to T, or up to R when T is farther).
2. Motion to goal.  Move towards the node that minimises the heuristic
   distance h(x, O_i) = d(x, O_i) + d(O_i, T) (T itself has h = d(x, T)),
   until T is reached or h stops decreasing: a local minimum.
3. Boundary following.  Follow the boundary of the blocking obstacle in the
   direction of the node last pursued, recording d_followed, the minimum
   distance to T along the followed obstacle, and d_reach, the minimum
   distance to T over the points the robot can reach in a straight line (the
   free disk).  When d_reach < d_followed, leave towards the point that
   achieves d_reach and go to 2.
4. If the robot completes a loop round the followed obstacle first, T is
   unreachable.

Boundary following, its loop test (step 4), the standoff s and the bumper
are the shared ones of :mod:`nspmr.planners.bug.boundary`.  Every move runs
along one of the robot's rays (or the goal ray), shorter than its reading,
or retraces a move already made, so it is collision-free by construction;
the bumper of :func:`~nspmr.planners.bug.boundary.goal_step` keeps it a
standoff from every obstacle point the scan sees.

The robot has a standoff, a finite ring of rays and a finite step, so the
source needs a reading.  Each decision is tested in
``tests/planners/test_tangentbug.py``:

* Ring.  360 rays (1 degree); the range is the scenario's ``sensor_range``,
  never less than 2 s + delta (what the shared follower needs).
* Discontinuities (step 1).  Two neighbouring rays are discontinuous when
  exactly one of them sees an obstacle, or when both do, their hit points
  are more than 2 s apart (a gap the robot could pass), and the farther ray
  passes beyond the straight continuation of the nearer point's surface
  (the line through it and its other neighbour) by more than s/2.  A
  farther hit on or before that line is the same surface seen at a grazing
  angle (at long range its hits spread metres apart) or a concave corner.
* Nodes with a standoff (step 1).  A node is the *nearer* endpoint P of a
  discontinuity, with the side where the free space is; the far endpoint of
  a hit-to-hit jump is only where the nearer obstacle occludes the farther
  one, and the way past it is the way past P, so it is not a node.  The
  robot cannot pass P itself: it aims at V = P + s_a n, where n is
  perpendicular to the ray to P, on the free side, and s_a = s + pitch/2;
  h is measured through V.  The move runs along the first ray beyond the
  direction of V on the free side, shortened by the bumper.  When the robot
  hugs P (it is within s of it) and the bumper refuses that ray, the move
  turns away from P, ray by ray, up to 90 degrees: it slides round P's
  standoff circle as a point robot slides round P.  A node no ray of which
  the bumper allows is skipped.
* The goal node (step 1).  T is a node when the goal ray reads beyond
  min(d(x, T), R) and the bumper lets the robot travel at least
  min(d(x, T) - s - delta, R - s) towards it, not counting the obstacle
  points within s + pitch of the robot (the move slides round them, turning
  away from the nearest obstacle point).  Its move is the shared
  ``goal_step``.
* Local minimum (step 2).  The ring samples the obstacles, so a node jitters
  by up to R times the ray spacing from one step to the next.  The robot
  switches to boundary following when h exceeds the least h of this episode
  of motion to goal by more than tol = delta/2 + R * 2 pi / rays, when h has
  not improved by delta/10 for K = 4 + 2 ceil(tol / (delta/4)) steps, or
  when no node can be moved towards.
* Which obstacle, which direction (step 3).  The obstacle followed is the
  blocking obstacle, the one the segment [x, T] meets: the interval of
  continuity of the ring ray beside the goal ray whose hit lies within a
  passable gap (2 s) of the goal ray's hit.  The pursued node may lie on
  another obstacle (across a corridor, say), so at a local minimum the
  robot first moves along the ray of the blocking obstacle's nearest hit
  until the bumper stops it: that is the hit point of the episode.  When
  the goal ray sees nothing short of min(d(x, T), R) (no obstacle blocks
  [x, T] in view), it moves along the ray of the pursued node's point P
  instead, or of the nearest hit when no node was pursued; and when the
  bumper stops the robot on a leave ray, it follows the nearest obstacle,
  the one that stopped it.  At the hit point it starts the shared follower
  beside the approached obstacle (towards the nearest hit of the interval
  of the approach ray; of all hits, if that ray now sees nothing), turned
  so that following continues its last motion: when V lies
  counter-clockwise of that point (less than half a turn), the obstacle is
  on its right and it turns left, otherwise right (``choose_side``; with
  ``choose_side=False``, or when no node was pursued, the fixed ``turn``).
* The free disk, d_reach and d_followed with a standoff (step 3).  The free
  disk is read as the points the robot can reach along a ray: along each
  ray, and the goal ray, as far as the bumper allows (the reading less s,
  R - s when nothing is seen, d(x, T) on the goal ray when T is visible),
  with the bumper's distances widened by r times the ray spacing for a point
  at range r (an obstacle corner between two rays may stick out that far).
  d_reach is the least distance from T to these segments.  The followed
  obstacle is the interval of continuity that holds the nearest hit point
  (before the follower starts: the one that holds the approach ray's hit).
  d_followed is the least of d(x, T) over the points the robot stood on in
  this episode and over the points a standoff in front of the hits on the
  followed obstacle (along their rays), including those seen at the
  episode's start.  So a leave needs a reachable point nearer T, by more
  than pitch/2, than the followed obstacle's boundary as far as it has been
  seen.  Measured on the robot's own positions alone, d_followed would send
  it back at once into the parts of a cup it has just given up; measured on
  the whole free segments in front of the followed obstacle, it would take
  in free space that only passes near T (a ray past T to a wall behind it)
  and the robot would never leave.  At each step the test comes before the
  update.
* The leave (step 3) and the record (termination).  When the robot leaves
  it records D = d_reach + pitch/4 and moves straight, along the ray that
  achieves d_reach, towards its closest point Z to T; it goes straight for T
  instead whenever T is a free node (d(x, T) then falls at every step; if T
  stops being free before d(x, T) < D, it retraces those moves to the ray).
  Once d(x, T) < D it resumes motion to goal, which from then on only takes
  steps that end nearer T than D: a step that would not is a local minimum
  (the source's motion to goal decreases d(x, T) monotonically).  So the
  next episode starts nearer T than D, its leave needs d_reach < D - pitch/2,
  and D falls by more than pitch/4 at each leave.  Every mode either ends or
  lowers D, so a run ends with ``reached`` or ``unreachable``, never at the
  step limit.  If the bumper stops the robot on the leave ray (an obstacle
  point the scan at the leave point missed), that point is the hit point of
  a new episode, whose d_followed starts at D.  (A loop of that episode
  proves nothing: Z was seen.  It is treated as a loop without proof, below.)
* Squeezed in.  Motion to goal may enter a gap about 2 s wide in which no
  lattice point of the follower is free (the follower begins on an isolated
  point).  The robot then retraces its last move and starts the follower
  again, at most 50 times per episode; after that the standoff falls (below).
* Stops.  Step 4's completed loop is the source's verdict, ``unreachable``,
  only on a loop that proves it (:func:`nspmr.planners.bug.loops.loop_problem`;
  not after a blocked leave ray).  A loop that proves nothing, or a follower
  still squeezed in, lowers the standoff and restarts TangentBug (motion to
  goal, no record) from where the robot stands (see
  :mod:`nspmr.planners.bug.boundary`); at the least standoff the planner gives
  up (``gave_up``), naming why.  The two
  behaviours of the main loop must settle within a few passes (each pass
  acts or changes mode); if they do not, the planner's own invariant is
  broken and it raises :class:`~nspmr.core.errors.PlannerError` (status
  ``error``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nspmr.core.errors import PlannerError
from nspmr.core.observation import Observation, Point, SensorConfig
from nspmr.planners.options import option

from ..base import Action
from .boundary import (
    BoundaryFollower,
    BoundaryFollowingPlanner,
    distance,
    free_clearance,
    ring_kernels,
    ring_trig,
)
from .loops import loop_problem

_BIG = 1.0e6   # an aim point this far along a ray stands for "along this ray, no end"
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Node:
    """An LTG node: the endpoint P of an interval of continuity of the scan."""

    ray: int        # the ray whose hit point is P
    point: Point    # P (world coordinates)
    side: int       # +1: the free space is counter-clockwise of P (seen from x); -1: clockwise


@dataclass(frozen=True)
class Candidate:
    """A node of the LTG with its heuristic distance h = d(x, V) + d(V, T)."""

    h: float
    node: Node | None       # None: the target T itself
    ray: int | None         # the ray the move runs along (None: the goal ray)
    aim: Point              # V, the point beside P the robot aims at (T for the target)


# ---------------------------------------------------------------- scan geometry (step 1)

def hit_offsets(obs: Observation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Which rays hit, and their hit points relative to the robot."""
    r = obs.ranges
    hit = r < obs.max_range
    cosa, sina = ring_trig(obs.angles)                # numpy's cos and sin, once per ring
    return hit, r * cosa, r * sina


def range_breaks(obs: Observation, gap: float, tolerance: float) -> np.ndarray:
    """breaks[i]: rays i and i+1 (cyclically) lie in different intervals of continuity.

    They do when exactly one of them hits, or when both hit, their hit points
    are more than ``gap`` apart, and the farther ray passes beyond the
    straight continuation of the nearer point's surface (the line through the
    nearer hit and its other neighbour), by more than ``tolerance``.  A
    farther hit at or before that continuation is the same surface seen at a
    grazing angle, or a concave corner of it.
    """
    cosa, sina = ring_trig(obs.angles)
    out = np.empty(len(obs.ranges), dtype=bool)
    ring_kernels().range_breaks(obs.ranges, cosa, sina, float(obs.max_range), float(gap),
                                float(tolerance), out)
    return out


def range_breaks_reference(obs: Observation, gap: float, tolerance: float) -> np.ndarray:
    """:func:`range_breaks` in numpy, the readable statement of its compiled loop.

    breaks[i]: rays i and i+1 (cyclically) lie in different intervals of continuity.

    They do when exactly one of them hits, or when both hit, their hit points
    are more than ``gap`` apart, and the farther ray passes beyond the
    straight continuation of the nearer point's surface (the line through the
    nearer hit and its other neighbour), by more than ``tolerance``.  A
    farther hit at or before that continuation is the same surface seen at a
    grazing angle, or a concave corner of it.
    """
    n = len(obs.ranges)
    r = obs.ranges
    hit, px, py = hit_offsets(obs)
    i = np.arange(n)
    j = (i + 1) % n
    one = hit[i] != hit[j]
    both = hit[i] & hit[j]
    far_apart = np.hypot(px[j] - px[i], py[j] - py[i]) > gap
    # the nearer point of the pair, its other neighbour, and the farther ray
    near_is_i = r[i] <= r[j]
    near = np.where(near_is_i, i, j)
    far = np.where(near_is_i, j, i)
    other = np.where(near_is_i, (i - 1) % n, (j + 1) % n)
    ex, ey = px[near] - px[other], py[near] - py[other]      # the surface, onwards
    elen = np.hypot(ex, ey)
    fx, fy = np.cos(obs.angles[far]), np.sin(obs.angles[far])
    den = fx * ey - fy * ex
    with np.errstate(invalid="ignore", divide="ignore"):
        t = (px[near] * ey - py[near] * ex) / den           # where the far ray meets the line
        lam = (px[near] * fy - py[near] * fx) / den
        off_line = np.abs(ex * (py[far] - py[near]) - ey * (px[far] - px[near])) / elen
    meets = (np.abs(den) > 1e-12 * np.maximum(elen, 1e-300)) & (t > 0) & (lam > 0)
    onward = (ex * (px[far] - px[near]) + ey * (py[far] - py[near])) > 0
    continued = np.where(meets, r[far] <= t + tolerance, onward & (off_line <= tolerance))
    continued &= hit[other] & (elen > 0)
    return one | (both & far_apart & ~continued)


def ltg_nodes(obs: Observation, gap: float, tolerance: float) -> list[Node]:
    """Step 1: the nearer endpoint of every range discontinuity, with its free side."""
    n = len(obs.ranges)
    r = obs.ranges
    hit = r < obs.max_range
    breaks = range_breaks(obs, gap, tolerance)
    x, y = obs.position
    nodes = []
    for i in np.flatnonzero(breaks):
        i = int(i)
        j = (i + 1) % n
        if hit[i] and (not hit[j] or r[i] <= r[j]):
            k, side = i, +1            # free space beyond ray i, counter-clockwise
        else:
            k, side = j, -1            # free space beyond ray j, clockwise
        a = float(obs.angles[k])
        nodes.append(Node(k, (x + float(r[k]) * math.cos(a), y + float(r[k]) * math.sin(a)),
                          side))
    return nodes


def continuity_labels(obs: Observation, breaks: np.ndarray) -> np.ndarray:
    """The interval of continuity of each ray that hits (-1 for rays that see nothing)."""
    n = len(obs.ranges)
    hit = obs.ranges < obs.max_range
    labels = np.full(n, -1)
    if not hit.any():
        return labels
    cut = np.flatnonzero(breaks)
    if len(cut) == 0:
        labels[hit] = 0                # one interval all the way round
        return labels
    order = (np.arange(n) + cut[0] + 1) % n           # start just after a break
    labels[order] = np.cumsum(breaks[(order - 1) % n])
    labels[~hit] = -1
    return labels


def free_lengths(obs: Observation, angles: np.ndarray, base: np.ndarray,
                 standoff: float, inner: float, ignore_within: float = 0.0,
                 widen: float = 0.0) -> np.ndarray:
    """How far the robot may travel along each direction: the bumper of ``goal_step``.

    ``base`` is the most the direction's own ray allows.  A point the straight
    path would pass within ``inner`` of stops the travel where it would come
    within ``standoff`` of the point, or at once (length 0) if it is nearer
    than that already; points the path passes farther away do not stop it.
    This is the rule of :func:`nspmr.planners.bug.boundary.goal_step`, for many
    directions and no step limit (``tests/planners/test_tangentbug.py`` checks that
    the two agree).  Points nearer the robot than ``ignore_within`` are
    ignored.  ``widen`` > 0 adds ``widen`` times its range to both distances
    for each point: between two rays of spacing ``widen`` an unseen corner
    may stick out that much.
    """
    angles = np.asarray(angles, dtype=float)
    base = np.asarray(base, dtype=float)
    cosa, sina = ring_trig(obs.angles)
    out = np.empty(len(base))
    ring_kernels().free_lengths(obs.ranges, cosa, sina, float(obs.max_range), np.cos(angles),
                                np.sin(angles), base, float(standoff), float(inner),
                                float(ignore_within), float(widen), out)
    return out


def free_lengths_reference(obs: Observation, angles: np.ndarray, base: np.ndarray,
                 standoff: float, inner: float, ignore_within: float = 0.0,
                 widen: float = 0.0) -> np.ndarray:
    """:func:`free_lengths` in numpy, the readable statement of its compiled loop.

    How far the robot may travel along each direction: the bumper of ``goal_step``.

    ``base`` is the most the direction's own ray allows.  A point the straight
    path would pass within ``inner`` of stops the travel where it would come
    within ``standoff`` of the point, or at once (length 0) if it is nearer
    than that already; points the path passes farther away do not stop it.
    This is the rule of :func:`nspmr.planners.bug.boundary.goal_step`, for many
    directions and no step limit (``tests/planners/test_tangentbug.py`` checks that
    the two agree).  Points nearer the robot than ``ignore_within`` are
    ignored.  ``widen`` > 0 adds ``widen`` times its range to both distances
    for each point: between two rays of spacing ``widen`` an unseen corner
    may stick out that much.
    """
    hit, px, py = hit_offsets(obs)
    length = np.maximum(np.asarray(base, dtype=float), 0.0)
    hit &= obs.ranges >= ignore_within
    if not hit.any() or len(length) == 0:
        return length
    hx, hy = px[hit], py[hit]
    hr = obs.ranges[hit]
    pad = (widen * hr)[None, :]
    ux, uy = np.cos(angles)[:, None], np.sin(angles)[:, None]
    along = hx[None, :] * ux + hy[None, :] * uy
    across2 = np.maximum(hr[None, :] ** 2 - along * along, 0.0)
    near = (along > 0) & (across2 < (inner + pad) ** 2)
    inside = (hr < standoff)[None, :]
    blocked = (inside & near).any(axis=1)
    ahead = ~inside & near
    reach2 = (standoff + pad) ** 2
    enter = np.where(ahead, along - np.sqrt(np.maximum(reach2 - across2, 0.0)), np.inf)
    length = np.minimum(length, enter.min(axis=1))
    length[blocked] = 0.0
    return np.maximum(length, 0.0)


def aimed(obs: Observation, angle: float, reading: float, target: Point | None = None
          ) -> Observation:
    """The same scan, with the 'goal' moved onto the ray at ``angle`` (read ``reading``).

    ``goal_step`` on it is a bumpered step along that ray: the shared bumper,
    reused for the moves towards LTG nodes.  Without a target the aim point
    is so far along the ray that the step never ends on it.
    """
    x, y = obs.position
    if target is None:
        target = (x + _BIG * math.cos(angle), y + _BIG * math.sin(angle))
    return Observation(position=obs.position, goal=target, angles=obs.angles,
                       ranges=obs.ranges, max_range=obs.max_range, goal_range=float(reading),
                       time=obs.time, step=obs.step)


# ---------------------------------------------------------------- the planner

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

    def restart(self, obs: Observation) -> None:
        """TangentBug afresh from here (after the standoff fell): motion to goal, no record."""
        self.record = math.inf
        self.follower = None
        self.trail = [obs.position]
        self._start_motion_to_goal()

    def sensor(self) -> SensorConfig:
        return SensorConfig(rays=self.rays or 360,
                            range=max(float(self.sensor_range), 2 * self.standoff + self.step))

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        self.goal = (float(goal[0]), float(goal[1]))
        cfg = self.sensor()
        self.tol = 0.5 * self.step + cfg.range * _TWO_PI / cfg.rays
        self.max_stall = 4 + 2 * math.ceil(self.tol / (0.25 * self.step))
        self.record = math.inf            # D: d_reach + pitch/4 at the last leave
        self.hits = 0
        self.leaves = 0
        self.follower: BoundaryFollower | None = None
        self.trail: list[Point] = []
        self.counts = {"motion_to_goal_steps": 0, "boundary_steps": 0, "leave_steps": 0}
        self.reasons: dict[str, int] = {}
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
        x = obs.position
        t = self.goal
        out = []
        if self.goal_is_free(obs):
            out.append(Candidate(obs.goal_distance, None, None, t))
        n = len(obs.ranges)
        spacing = _TWO_PI / n
        for node in ltg_nodes(obs, self.gap, self.line_tolerance):
            a = float(obs.angles[node.ray])
            px, py = node.point
            # V: s_a beside P, perpendicular to the ray to P, on the free side
            vx = px - node.side * self.aim_clearance * math.sin(a)
            vy = py + node.side * self.aim_clearance * math.cos(a)
            h = math.hypot(vx - x[0], vy - x[1]) + math.hypot(t[0] - vx, t[1] - vy)
            phi = math.atan2(vy - x[1], vx - x[0]) % _TWO_PI
            # the first ray at or beyond the direction of V, on the free side
            f = phi / spacing
            k = (math.ceil(f - 1e-9) if node.side > 0 else math.floor(f + 1e-9)) % n
            out.append(Candidate(h, node, k, (vx, vy)))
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
        spacing = _TWO_PI / n
        if c.node is None:
            q = self.goal_step(obs)                          # shared bumper, towards T
            if q is not None:
                return q
            g = obs.goal_bearing
            near = int(np.argmin(obs.ranges))
            side = -1 if 0.0 < (float(obs.angles[near]) - g) % _TWO_PI < math.pi else +1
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
        if chosen is None:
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
        if aim is None and node is not None:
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
        """The ray of the nearest point of the blocking obstacle, or None if none is seen.

        The blocking obstacle is the one the segment [x, T] meets within the
        range: the interval of continuity of the ring ray beside the goal ray
        whose hit is nearest the goal ray's own hit (no farther than a
        passable gap from it).
        """
        d = obs.goal_distance
        if not obs.goal_range < min(d, obs.max_range):
            return None                      # nothing on [x, T] as far as the robot sees
        n = len(obs.ranges)
        g = obs.goal_bearing
        gx = obs.goal_range * math.cos(g)
        gy = obs.goal_range * math.sin(g)
        f = g / (_TWO_PI / n)
        best, best_gap = None, self.gap
        hit, px, py = hit_offsets(obs)
        for k in {int(math.floor(f)) % n, int(math.ceil(f)) % n}:
            if hit[k]:
                e = math.hypot(px[k] - gx, py[k] - gy)
                if e <= best_gap:
                    best, best_gap = k, e
        return None if best is None else self.followed_ray(obs, best)

    def followed_ray(self, obs: Observation, ray: int | None) -> int:
        """The ray of the nearest point of the obstacle that ``ray`` hits.

        With ``ray`` None, or a ray that sees nothing: the nearest hit of all.
        """
        nearest = int(np.argmin(obs.ranges))
        if ray is None or not obs.ranges[ray] < obs.max_range:
            return nearest
        labels = continuity_labels(obs, range_breaks(obs, self.gap, self.line_tolerance))
        members = np.flatnonzero(labels == labels[ray])
        return int(members[np.argmin(obs.ranges[members])])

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
        delta = (phi - toward) % _TWO_PI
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
        q = self.follower.propose(obs)
        if q is None:
            if self.follower.closed_at is not None:
                verdict = "step 4: completed a loop round the followed obstacle without " \
                          "d_reach < d_followed"
                if self.after_blocked_leave and loop_problem(self.follower) is None:
                    # the one case where the source's rule is no proof (the module
                    # docstring, "the leave"): Z was seen, but the leave ray was blocked
                    stop = self.lower_standoff(obs, "step 4 without proof: the loop began "
                                               "where the leave ray towards Z was blocked")
                else:
                    stop = self.loop_verdict(obs, self.follower, verdict)
                return stop if stop is not None else self.act(obs)
            if len(self.follower.path) == 1 and len(self.trail) > 1 and self.backoffs < 50:
                # the robot squeezed into a gap the follower's lattice cannot
                # pass (no neighbour is free): retrace the last move, start again
                self.backoffs += 1
                self.trail.pop()
                self.mode = "begin"
                return Action.move_to(self.trail[-1])
            stop = self.follow_stuck(obs)
            return stop if stop is not None else self.act(obs)
        return Action.move_to(q)

    def free_disk(self, obs: Observation, limit: float, followed_ray: int | None = None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The straight reach of every ray and of the goal ray (the last entry).

        Returns, per ray, the distance from T to the segment the robot can
        travel along it (inf where a cheap lower bound is already ``limit``
        or more) and the x and y of its point nearest T; whether the ray's hit
        lies on the followed obstacle (the interval of the nearest hit, or of
        ``followed_ray``'s hit when that ray sees one); and the distance from
        T to the point a standoff in front of the ray's hit (inf for rays that
        see nothing).
        """
        n = len(obs.ranges)
        d = obs.goal_distance
        big_r = obs.max_range
        dist, zx, zy, front = self.reach(obs, limit)
        labels = continuity_labels(obs, range_breaks(obs, self.gap, self.line_tolerance))
        nearest = int(np.argmin(obs.ranges))
        if followed_ray is not None and obs.ranges[followed_ray] < big_r:
            nearest = followed_ray
        followed = np.zeros(n + 1, dtype=bool)
        if labels[nearest] >= 0:
            followed[:n] = labels == labels[nearest]
            ring = int(round(obs.goal_bearing / (_TWO_PI / n))) % n
            followed[n] = followed[ring] and obs.goal_range < min(big_r, d)
        return dist, zx, zy, followed, front

    def reach(self, obs: Observation, limit: float
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The distances and points of :meth:`free_disk` (not ``followed``), compiled.

        One loop over the ring and the goal ray (:func:`nspmr.kernels.ring.free_disk`);
        :meth:`reach_reference` is the same in numpy.
        """
        x, y = obs.position
        tx, ty = self.goal[0] - x, self.goal[1] - y
        cosa, sina = ring_trig(obs.angles)
        gb = np.array([obs.goal_bearing])
        m = len(obs.ranges) + 1
        dist, zx, zy, front = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
        ring_kernels().free_disk(obs.ranges, cosa, sina, float(obs.max_range),
                                 float(obs.goal_range), float(obs.goal_distance), float(x),
                                 float(y), float(tx), float(ty), float(np.cos(gb)[0]),
                                 float(np.sin(gb)[0]), float(self.standoff),
                                 float(free_clearance(self.standoff, self.pitch)), float(limit),
                                 dist, zx, zy, front)
        return dist, zx, zy, front

    def reach_reference(self, obs: Observation, limit: float
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`reach` in numpy: the readable statement of its compiled loop."""
        n = len(obs.ranges)
        x, y = obs.position
        tx, ty = self.goal[0] - x, self.goal[1] - y
        d = obs.goal_distance
        big_r = obs.max_range
        s = self.standoff
        angles = np.append(obs.angles, obs.goal_bearing)
        reading = np.append(obs.ranges, obs.goal_range)
        base = np.where(reading < big_r, reading - s, big_r - s)
        if obs.goal_range > d + 1e-9:
            base[n] = d                                      # T is visible
        base = np.maximum(base, 0.0)
        cosa, sina = ring_trig(obs.angles)
        gb = np.array([obs.goal_bearing])
        ux, uy = np.append(cosa, np.cos(gb)), np.append(sina, np.sin(gb))
        proj = tx * ux + ty * uy
        t = np.clip(proj, 0.0, base)
        bound = np.hypot(tx - t * ux, ty - t * uy)           # with the unbumpered length
        dist = np.full(n + 1, np.inf)
        zx = np.full(n + 1, x)
        zy = np.full(n + 1, y)
        need = bound < limit
        if need.any():
            # widened by the ray spacing, so that a corner missed between two
            # rays does not stop the leave on its ray
            length = free_lengths_reference(obs, angles[need], base[need], s,
                                  free_clearance(s, self.pitch), widen=_TWO_PI / n)
            t = np.clip(proj[need], 0.0, length)
            dist[need] = np.hypot(tx - t * ux[need], ty - t * uy[need])
            zx[need] = x + t * ux[need]
            zy[need] = y + t * uy[need]
        seen = reading < big_r
        ahead = np.maximum(reading - s, 0.0)
        front = np.where(seen, np.hypot(tx - ahead * ux, ty - ahead * uy), np.inf)
        return dist, zx, zy, front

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
