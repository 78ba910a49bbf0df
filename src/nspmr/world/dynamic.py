"""Moving obstacles: a world whose two queries depend on the simulated time.

A :class:`MovingObstacle` is a simple polygon, given where it is at t = 0,
with one of three motions:

* ``velocity`` [vx, vy]: constant drift; with ``bounce`` it reflects off
  the world's bounds (its bounding box stays inside them);
* ``velocity`` with ``period`` T: back and forth, along the velocity for T/2
  and back for T/2 (a triangle wave);
* ``waypoints`` [[x, y], ...] with ``speed``: the polygon translates along
  the closed polyline through the waypoints, looping; at t = 0 it is where
  it is given, which corresponds to the first waypoint.

:class:`DynamicWorld` answers the world's two queries at a time t: rays see
every moving obstacle where it is at t, and a move from a (at t) to b (at
t_end) collides when the robot's segment meets a moving obstacle during the
move.  The swept test splits the move into short pieces (no obstacle moves
more than ``resolution`` in one) and, in each piece, tests the robot's path
relative to the obstacle, which is a straight segment when both move
straight: so a piece is checked exactly, and only the corners of a bounce or
of a waypoint turn are approximated.  The work of one check is bounded: at
most ``nspmr.core.limits.MAX_SWEPT_TESTS`` (piece, obstacle) tests, so pieces
grow longer than ``resolution`` only for obstacles far faster than the robot
(which scenario files refuse) or for very long waits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TypeVar

import numpy as np

from nspmr.core.limits import MAX_SWEPT_TESTS
from nspmr.core.observation import Point
from nspmr.world.polygon import World, _load_kernels, polygon_edges

T = TypeVar("T")


@dataclass(frozen=True)
class MovingObstacle:
    """A simple polygon, where it is at t = 0, with one motion (see the module's list).

    Parameters
    ----------
    polygon : tuple of (float, float)
        The vertices at t = 0 (m).
    velocity : (float, float) or None
        m/s, for a drift (with ``bounce``) or a back-and-forth motion (with ``period``).
    bounce : bool
        Reflect off ``bounds``.
    period : float or None
        Seconds of one back-and-forth cycle.
    waypoints : tuple of (float, float) or None
        The closed polyline a looping motion follows; the first is where it is at t = 0.
    speed : float or None
        m/s along the waypoints.
    bounds : ((float, float), (float, float)) or None
        The box a bounce turns in.
    """

    polygon: tuple[Point, ...]
    velocity: Point | None = None
    bounce: bool = False
    period: float | None = None
    waypoints: tuple[Point, ...] | None = None
    speed: float | None = None
    bounds: tuple[Point, Point] | None = field(default=None, compare=False)
    #: the box a bounce is computed from: the polygon's, and the original's once grown
    _box: tuple[float, float, float, float] = field(init=False, repr=False, compare=False)
    #: a waypoint motion's closed loop, its legs' lengths and their sum; None for a velocity
    _loop: tuple[list[Point], list[float], float] | None = field(init=False, repr=False,
                                                                 compare=False)

    def __post_init__(self) -> None:
        xs = [p[0] for p in self.polygon]
        ys = [p[1] for p in self.polygon]
        object.__setattr__(self, "_box", (min(xs), min(ys), max(xs), max(ys)))
        loop = None
        if self.waypoints is not None:
            pts = list(self.waypoints)
            ring = pts + [pts[0]]
            lengths = [math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(ring, ring[1:])]
            loop = (ring, lengths, sum(lengths))
        object.__setattr__(self, "_loop", loop)

    def grown(self, radius: float) -> MovingObstacle:
        """The same motion with the polygon grown by ``radius`` (the robot's configuration
        space); a bounce still turns where the original polygon meets the bounds."""
        from dataclasses import replace

        from nspmr.world.configspace import grow_polygon

        out = replace(self, polygon=grow_polygon(self.polygon, radius))
        object.__setattr__(out, "_box", self._box)    # the motion is the original's
        return out

    @property
    def max_speed(self) -> float:
        """The fastest it moves (m/s): its speed along the waypoints, or its velocity's norm."""
        if self.waypoints is not None:
            return float(_given(self.speed, "speed"))
        return math.hypot(*_given(self.velocity, "velocity"))

    def offset(self, t: float) -> Point:
        """Displacement of the polygon at time t from where it is at t = 0."""
        if self.waypoints is not None and self._loop is not None:
            loop, lengths, total = self._loop
            if total == 0 or self.speed == 0:
                return (0.0, 0.0)
            s = (_given(self.speed, "speed") * t) % total
            for a, b, seg in zip(loop, loop[1:], lengths):
                if s <= seg or seg == 0:
                    f = s / seg if seg else 0.0
                    p = (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]))
                    break
                s -= seg
            else:  # pragma: no cover - rounding at the very end of the loop
                p = loop[-1]
            return (p[0] - self.waypoints[0][0], p[1] - self.waypoints[0][1])
        vx, vy = _given(self.velocity, "velocity")
        if self.period is not None:
            half = self.period / 2.0
            phase = t % self.period
            tt = phase if phase <= half else self.period - phase
            return (vx * tt, vy * tt)
        if self.bounce and self.bounds is not None:
            (bx0, by0), (bx1, by1) = self.bounds
            x0, y0, x1, y1 = self._box
            return (_reflect(vx * t, bx0 - x0, bx1 - x1), _reflect(vy * t, by0 - y0, by1 - y1))
        return (vx * t, vy * t)

    def at(self, t: float) -> list[Point]:
        dx, dy = self.offset(t)
        return [(x + dx, y + dy) for x, y in self.polygon]


def _given(v: T | None, name: str) -> T:
    """A motion's value that its kind requires (a speed for waypoints, else a velocity)."""
    if v is None:
        raise TypeError(f"this moving obstacle's motion needs a {name}")
    return v


def _reflect(d: float, lo: float, hi: float) -> float:
    """A displacement folded back and forth inside [lo, hi] (lo <= 0 <= hi)."""
    span = hi - lo
    if span <= 0:
        return 0.0
    u = (d - lo) % (2 * span)
    return lo + (u if u <= span else 2 * span - u)


class DynamicWorld:
    """A static world plus moving obstacles, queried at a simulated time."""

    def __init__(self, static: World, movers: list[MovingObstacle], resolution: float = 0.02):
        self.static = static
        self.movers = list(movers)
        self.resolution = resolution
        # one edge list per mover, translated at query time
        self._edges = [np.ascontiguousarray(polygon_edges([m.polygon])) for m in self.movers]
        _load_kernels()

    def _edges_at(self, t: float) -> np.ndarray:
        parts = []
        for m, e in zip(self.movers, self._edges):
            dx, dy = m.offset(t)
            parts.append(e + np.array([dx, dy, dx, dy]))
        return np.concatenate(parts) if parts else np.zeros((0, 4))

    def ray_distances(self, origin: Point, dx: np.ndarray, dy: np.ndarray,
                      max_range: float, t: float = 0.0) -> np.ndarray:
        r = self.static.ray_distances(origin, dx, dy, max_range, t)
        if self.movers:
            e = self._edges_at(t)
            moving = np.empty(len(dx))
            _load_kernels().brute_cast(float(origin[0]), float(origin[1]), dx, dy, float(max_range),
                                e, moving)
            r = np.minimum(r, moving)
        return r

    def contact(self, a: Point, b: Point, t: float = 0.0,
                t_end: float | None = None) -> tuple[int, float] | None:
        """(index of the moving obstacle met, time) for a swept move, or None."""
        t_end = t if t_end is None else t_end
        if not self.movers:
            return None
        span = max(t_end - t, 0.0)
        fastest = max(m.max_speed for m in self.movers)
        travel = fastest * span / self.resolution
        # bounded work whatever the speeds and the wait: at most MAX_SWEPT_TESTS segment
        # tests (pieces x movers); a longer piece is still exact while the obstacles move
        # straight, only a turn inside it is cut short
        cap = max(1, MAX_SWEPT_TESTS // len(self.movers))
        pieces = max(1, int(math.ceil(travel))) if travel < cap else cap
        for k in range(pieces):
            s0, s1 = k / pieces, (k + 1) / pieces
            ta, tb = t + s0 * span, t + s1 * span
            pa = (a[0] + s0 * (b[0] - a[0]), a[1] + s0 * (b[1] - a[1]))
            pb = (a[0] + s1 * (b[0] - a[0]), a[1] + s1 * (b[1] - a[1]))
            for i, (m, e) in enumerate(zip(self.movers, self._edges)):
                oa, ob = m.offset(ta), m.offset(tb)
                # the robot's path relative to the obstacle frozen at t = 0
                ra = (pa[0] - oa[0], pa[1] - oa[1])
                rb = (pb[0] - ob[0], pb[1] - ob[1])
                if _load_kernels().brute_segment_hits(ra[0], ra[1], rb[0], rb[1], e) \
                        or _inside(m.polygon, ra):
                    return i, ta
        return None

    def collides(self, a: Point, b: Point, t: float = 0.0, t_end: float | None = None) -> bool:
        if self.static.collides(a, b, t):
            return True
        return self.contact(a, b, t, t_end) is not None


def _inside(poly, p: Point) -> bool:
    """Point in polygon (even-odd), for a robot caught inside a mover."""
    x, y = p
    inside = False
    n = len(poly)
    for i in range(n):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
        if (y1 > y) != (y2 > y):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            if xc > x:
                inside = not inside
    return inside
