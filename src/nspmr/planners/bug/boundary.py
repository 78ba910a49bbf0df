"""Shared machinery of the Bug family: motion to goal and boundary following.

This is not a planner.  Bug1, Bug2 and their descendants all alternate
between moving straight at the goal and "following the obstacle boundary"
from a hit point to a leave point.  Both are done here from range readings
alone.

Boundary following is a contour trace (Moore-neighbour tracing, as in image
processing) on a small square lattice anchored at the hit point:

* the pitch is ``pitch`` (the Bug planners use half the standoff), and the
  moves are the 8 lattice directions, each along one of the robot's own rays,
  so a move is collision-free by construction when its ray reads free;
* a neighbouring lattice point counts as *blocked* when the obstacle surface
  the scan sees (the polyline through neighbouring ray hits) comes nearer to
  it than the standoff ``s`` (less a third of a pitch); the verdict on each
  point is remembered for the rest of the episode, so that the contour is
  traced over one fixed set of blocked points;
* the robot keeps the blocked region on one side: with the obstacle on its
  right it searches the 8 neighbours counter-clockwise, starting from the
  last blocked one, and moves to the first free one (mirror image for the
  left).

The decision at a lattice point depends only on that point, on the
direction the search starts from and on the remembered verdicts, which
never change once given, so the follower's state is discrete and its run is
eventually periodic.  The first
time a state repeats, the robot has gone once round a closed contour: that
is the loop test of Bug1 ("back at the hit point") and Bug2 ("returned to
H"), and it can neither miss nor fire early.

Obstacles closer together than about 2 s are followed as one: no lattice
point between them is s clear of both.

Sound verdicts, and the standoff that adapts to the gap.  Tracing obstacles
grown by s, a closed loop proves the goal unreachable for a disc of radius
s, not for the robot, which can take every passage narrower than 2 s; on a
grid map inflated by the robot's radius (nav2's ``robot_radius``) most
doorways are that narrow, and the trace closes them.  So the follower keeps
the evidence a verdict needs (:func:`nspmr.planners.bug.loops.loop_problem`):
that it came beside sensed surface and stayed beside it, that the loop
passes the point where it first did, and that no opening narrower than
2 s + pitch lay beside its way (:func:`nspmr.planners.bug.loops.narrow_gap`).
Only such a loop gives the source's ``unreachable``.  Otherwise, and when
the follower has no free neighbour at all, the planner lowers its standoff
(to half, or to a third of the narrowest opening found, whichever is less)
and starts its algorithm afresh from where it stands, as from a new start;
below the configured standoff over 16 it gives up (``gave_up``, naming
why).  Why this and not the other readings the sources allow:

* The sources (Lumelsky & Stepanov; Kamon & Rivlin) assume a point robot
  that touches the boundary; the standoff is ours, so its size is ours to
  choose, and the proofs hold at any s for the disc of that radius.  A
  smaller s is the one change that opens a passage without another rule.
* A fixed small s for the whole run would change every run; lowering it only
  where a verdict would be unfounded leaves every other run as it was.
* Starting afresh keeps each source's termination argument intact: within
  one standoff the run ends as before, and the standoff falls at most four
  times, so every run still ends.
* A follower that narrows its lattice inside one loop would need its loop
  test (a repeated state) over changing verdicts, which no longer proves a
  closed contour.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from nspmr import kernels
from nspmr.core.errors import PlannerError
from nspmr.core.observation import Observation, Point, SensorConfig
from nspmr.planners.options import option

from ..base import Planner
from ..lattice import DI, DJ
from .loops import AdaptiveStandoff, narrow_gap

_NX = np.array(DI, dtype=float)
_NY = np.array(DJ, dtype=float)


def distance(a: Point, b: Point) -> float:
    return math.hypot(b[0] - a[0], b[1] - a[1])


def segment_intersection(p: Point, q: Point, a: Point, b: Point) -> Point | None:
    """The point where closed segments pq and ab meet (None if they don't, or are parallel)."""
    rx, ry = q[0] - p[0], q[1] - p[1]
    sx, sy = b[0] - a[0], b[1] - a[1]
    denom = rx * sy - ry * sx
    if abs(denom) < 1e-15 * (abs(rx * sy) + abs(ry * sx) + 1e-300):
        return None
    wx, wy = a[0] - p[0], a[1] - p[1]
    t = (wx * sy - wy * sx) / denom
    u = (wx * ry - wy * rx) / denom
    if -1e-12 <= t <= 1.0 + 1e-12 and -1e-12 <= u <= 1.0 + 1e-12:
        return (p[0] + t * rx, p[1] + t * ry)
    return None


def goal_step(obs: Observation, step: float, standoff: float,
              inner: float | None = None, min_progress: float | None = None) -> Point | None:
    """Motion to goal: a straight step towards the goal, or None at a hit point.

    The step is at most ``step`` long and lands exactly on the goal when it is
    nearer.  A virtual bumper keeps the robot clear of the obstacle points the
    scan sees: a point that the straight path would pass within ``inner``
    (default: the standoff) stops the robot where it would come within
    ``standoff`` of it, or at once if it is nearer than that already; a point
    the path passes farther than ``inner`` away does not stop it.  The step is refused
    (None: this is a hit point) when it would gain less than ``min_progress``
    (default: a quarter of a step).  Within ``standoff + step`` of the goal only the goal ray counts, so
    that a goal near a wall can still be reached.
    """
    d = obs.goal_distance
    if d == 0.0:
        return None
    inner = standoff if inner is None else inner
    x, y = obs.position
    gx, gy = obs.goal
    ux, uy = (gx - x) / d, (gy - y) / d
    free = obs.goal_range if obs.goal_range < obs.max_range else math.inf
    if free > d + 1e-9:
        length = min(step, d)
    else:
        length = min(step, free - standoff)
    if d > standoff + step:
        # the bumper, as one compiled loop over the ring (see goal_step_reference)
        cosa, sina = ring_trig(obs.angles)
        refused, length = ring_kernels().bumper(obs.ranges, cosa, sina, float(obs.max_range),
                                                ux, uy, float(standoff), float(inner),
                                                float(length))
        if refused:
            return None                                # would pass too near a point
    if length < (0.25 * step if min_progress is None else min_progress):
        return None
    if length >= d:
        return (gx, gy)
    return (x + length * ux, y + length * uy)


def free_travel(obs: Observation, standoff: float, inner: float, near: float) -> float:
    """How far motion to goal can go from here by this scan: F, read for a robot with a standoff.

    This is the bumper of :func:`~nspmr.planners.bug.boundary.goal_step` applied
    to the whole goal ray instead of one step: the goal ray's reading less
    ``standoff`` (the whole distance to the goal when the ray sees it), cut
    where a point seen beside the ray comes within ``standoff`` of it (plus,
    at the end points of each seen surface, half the gap between neighbouring
    rays at that range, which a corner between two rays can stand out by),
    and 0 when a point already within the standoff lies ahead within
    ``inner`` of the ray.  Points that motion to goal ignores (within
    ``near`` of the goal, where only the goal ray counts) are ignored here too.
    """
    d = obs.goal_distance
    if d == 0.0:
        return 0.0
    if obs.goal_range > d + 1e-9:
        length = d                                     # the goal ray sees the goal
    else:
        length = obs.goal_range - standoff             # an obstacle, or the range, on the ray
    hit = obs.ranges < obs.max_range
    if hit.any() and d > near:
        ux = (obs.goal[0] - obs.position[0]) / d
        uy = (obs.goal[1] - obs.position[1]) / d
        # one compiled loop over the ring (see free_travel_reference)
        cosa, sina = ring_trig(obs.angles)
        length = ring_kernels().free_travel(obs.ranges, cosa, sina, float(obs.max_range),
                                            ux, uy, float(d), float(standoff), float(inner),
                                            float(near), float(length))
        if length == -1.0:
            return 0.0
    return max(0.0, length)


def goal_step_reference(obs: Observation, step: float, standoff: float,
                        inner: float | None = None,
                        min_progress: float | None = None) -> Point | None:
    """:func:`goal_step` in numpy: the readable statement of the compiled bumper.

    The step is at most ``step`` long and lands exactly on the goal when it is
    nearer.  A virtual bumper keeps the robot clear of the obstacle points the
    scan sees: a point that the straight path would pass within ``inner``
    (default: the standoff) stops the robot where it would come within
    ``standoff`` of it, or at once if it is nearer than that already; a point
    the path passes farther than ``inner`` away does not stop it.  The step is refused
    (None: this is a hit point) when it would gain less than ``min_progress``
    (default: a quarter of a step).  Within ``standoff + step`` of the goal only the goal ray counts, so
    that a goal near a wall can still be reached.
    """
    d = obs.goal_distance
    if d == 0.0:
        return None
    inner = standoff if inner is None else inner
    x, y = obs.position
    gx, gy = obs.goal
    ux, uy = (gx - x) / d, (gy - y) / d
    free = obs.goal_range if obs.goal_range < obs.max_range else math.inf
    if free > d + 1e-9:
        length = min(step, d)
    else:
        length = min(step, free - standoff)
    if d > standoff + step:
        hit = obs.ranges < obs.max_range
        if hit.any():
            r = obs.ranges[hit]
            a = obs.angles[hit]
            along = r * (np.cos(a) * ux + np.sin(a) * uy)   # projection on the goal direction
            across2 = np.maximum(r * r - along * along, 0.0)
            near = across2 < inner * inner             # the path would pass within inner
            inside = r < standoff
            if np.any(inside & (along > 0) & near):
                return None                            # would pass too near a point
            ahead = ~inside & (along > 0) & near
            if ahead.any():
                enter = along[ahead] - np.sqrt(standoff * standoff - across2[ahead])
                length = min(length, float(enter.min()))
    if length < (0.25 * step if min_progress is None else min_progress):
        return None
    if length >= d:
        return (gx, gy)
    return (x + length * ux, y + length * uy)


def free_travel_reference(obs: Observation, standoff: float, inner: float, near: float) -> float:
    """:func:`free_travel` in numpy: the readable statement of the compiled loop.

    This is the bumper of :func:`~nspmr.planners.bug.boundary.goal_step` applied
    to the whole goal ray instead of one step: the goal ray's reading less
    ``standoff`` (the whole distance to the goal when the ray sees it), cut
    where a point seen beside the ray comes within ``standoff`` of it (plus,
    at the end points of each seen surface, half the gap between neighbouring
    rays at that range, which a corner between two rays can stand out by),
    and 0 when a point already within the standoff lies ahead within
    ``inner`` of the ray.  Points that motion to goal ignores (within
    ``near`` of the goal, where only the goal ray counts) are ignored here too.
    """
    d = obs.goal_distance
    if d == 0.0:
        return 0.0
    if obs.goal_range > d + 1e-9:
        length = d                                     # the goal ray sees the goal
    else:
        length = obs.goal_range - standoff             # an obstacle, or the range, on the ray
    hit = obs.ranges < obs.max_range
    if hit.any() and d > near:
        ux = (obs.goal[0] - obs.position[0]) / d
        uy = (obs.goal[1] - obs.position[1]) / d
        # the end points of each seen surface (a hit whose neighbouring ray sees nothing, or
        # something more than a standoff away from it): beyond them, between two rays, a
        # corner the scan missed can stand out by up to half the gap between the rays
        px, py = obs.ranges * np.cos(obs.angles), obs.ranges * np.sin(obs.angles)
        nxt = hit & np.roll(hit, -1) & (np.hypot(np.roll(px, -1) - px, np.roll(py, -1) - py)
                                        <= standoff)
        end = hit & ~(nxt & np.roll(nxt, 1))
        r = obs.ranges[hit]
        a = obs.angles[hit]
        along = r * (np.cos(a) * ux + np.sin(a) * uy)
        across2 = np.maximum(r * r - along * along, 0.0)
        inside = r < standoff
        if np.any(inside & (along > 0) & (across2 < inner * inner)):
            return 0.0
        wide = standoff + np.where(end[hit], 0.5 * r * (2.0 * math.pi / len(obs.angles)), 0.0)
        ahead = ~inside & (along > 0) & (across2 < wide * wide)
        if ahead.any():
            enter = along[ahead] - np.sqrt(wide[ahead] ** 2 - across2[ahead])
            # once within `near` of the goal, motion to goal heeds the goal ray only
            enter = enter[enter < d - near]
            if enter.size:
                length = min(length, float(enter.min()))
    return max(0.0, length)


def clearances(obs: Observation, standoff: float, pitch: float) -> np.ndarray:
    """Distance from each of the 8 lattice neighbours at ``pitch`` to the surface the scan sees.

    The surface is the polyline through consecutive ray hits (joined where
    they lie within ``standoff`` of each other), plus every hit as a point.
    The readable statement of what :meth:`BoundaryFollower._clearances`
    computes in one compiled loop (``tests/kernels/test_ring_kernels.py`` checks that
    the two agree bit for bit).
    """
    hit = obs.ranges < obs.max_range
    if not hit.any():
        return np.full(8, np.inf)
    c, s = np.cos(obs.angles), np.sin(obs.angles)
    px, py = obs.ranges * c, obs.ranges * s
    qx, qy = np.roll(px, -1), np.roll(py, -1)
    joined = hit & np.roll(hit, -1) & (np.hypot(qx - px, qy - py) <= standoff)
    # segments: joined pairs, plus every hit as a degenerate segment
    ax = np.concatenate([px[joined], px[hit]])
    ay = np.concatenate([py[joined], py[hit]])
    bx = np.concatenate([qx[joined], px[hit]])
    by = np.concatenate([qy[joined], py[hit]])
    nx = (_NX * pitch)[:, None]
    ny = (_NY * pitch)[:, None]
    ex, ey = bx - ax, by - ay
    ee = ex * ex + ey * ey
    t = np.where(ee > 0, ((nx - ax) * ex + (ny - ay) * ey) / np.where(ee > 0, ee, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    dx, dy = nx - (ax + t * ex), ny - (ay + t * ey)
    return np.sqrt((dx * dx + dy * dy).min(axis=1))


_TRIG: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}


def ring_kernels():
    """The compiled ring loops (:mod:`nspmr.kernels.ring`), loaded on first use."""
    return kernels.load("ring")


def ring_trig(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """numpy's cos and sin of a ring's angles, computed once per (read-only) ring array."""
    if angles.flags.writeable:
        return np.cos(angles), np.sin(angles)
    got = _TRIG.get(id(angles))
    if got is None or got[0] is not angles:
        if len(_TRIG) > 64:
            _TRIG.clear()
        got = (angles, np.cos(angles), np.sin(angles))
        _TRIG[id(angles)] = got
    return got[1], got[2]


def dense_ring(reach: float, standoff: float) -> int:
    """Enough rays (a multiple of 8, at least 72) to be at most s apart at ``reach``."""
    return max(72, 8 * math.ceil(2.0 * math.pi * reach / standoff / 8))


def free_clearance(standoff: float, pitch: float) -> float:
    """The clearance that makes a lattice point free: s less a third of a pitch."""
    return standoff - pitch / 3.0


def goal_in_reach(obs: Observation, radius: float) -> bool:
    """The goal is within ``radius`` and the ray to it is free: the last move goes there."""
    return obs.goal_distance <= radius and obs.goal_range > obs.goal_distance + 1e-9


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
        import copy as _copy

        g = _copy.copy(self)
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
        This is :func:`clearances` compiled as one loop over the ring.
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
    ``reset`` restores the configured one, and ``options`` reports it.
    """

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

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        if self.standoff != self._configured_standoff:
            self.set_standoff(self._configured_standoff)

    def options(self) -> dict:
        return {**super().options(), "standoff": self._configured_standoff}

    def sensor(self) -> SensorConfig:
        # a dense ring (5 degrees) that sees at least two standoffs and a step
        return SensorConfig(rays=self.rays or 72,
                            range=max(self.sensor_range, 2 * self.standoff + self.step))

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
