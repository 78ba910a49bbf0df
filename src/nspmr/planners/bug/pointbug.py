"""PointBug (Buniyamin, Wan Ngah, Sariff & Mohamad).

Source: N. Buniyamin, W. A. J. Wan Ngah, N. Sariff and Z. Mohamad, "A simple
local path planning algorithm for autonomous mobile robots", International
Journal of Systems Applications, Engineering & Development 5(2), 2011;
reference [18] of the NSPMR paper, which summarises it in sec. 2 and Fig. 12d.

The robot carries a range sensor that sweeps the full circle.  A *sudden
point* is where the reading changes suddenly between two neighbouring rays:
from an obstacle to "nothing seen" (an infinite reading) or back, or a jump
in range from a near surface to a farther one.  The robot never follows a
boundary: it moves straight from one sudden point (an *output point*) to the
next.

1. Target visible: when nothing stands between the robot and the target, go
   straight to the target.
2. Otherwise sweep the ring and list the sudden points.
3. First output point: the first sudden point met when the sweep turns from
   the target bearing in the scan direction (``scan``, counter-clockwise by
   default).
4. Every later output point: the sudden point nearest the target.
5. Target unreachable: the chosen sudden point is one already visited (the
   robot would go round the same points again), or no sudden point is left.

The text of the source itself was not at hand: these steps follow it as the
NSPMR paper (sec. 2) and secondary descriptions summarise it, so its exact
termination rule is read as step 5.  Decisions (each is tested in
``tests/planners/test_pointbug.py``; the reasons at length are in
``docs/planners/bug-family.md``):

* Range: the scenario's d (at least 2 s + step, s the standoff), so the ends
  of a surface at the edge of the sensed disc are sudden points too, and a
  target ray that reads nothing is followed for d - s; ``unlimited=True``
  declares the source's unlimited range (a ring of ``UNLIMITED_RANGE``).
* Sudden points (:func:`sudden_points`): a dense ring (360 rays, at least
  180); two neighbouring hits are one surface unless farther apart than
  max(2 s, r sin(dθ) / sin(λ - dθ)), λ = 10 deg (the adaptive breakpoint test
  of range-scan segmentation), or when they continue one straight line.  The
  sudden point is the end of the nearer surface, free on the farther side.
* Moves (:func:`approach`) run along a ray, s short of its reading and s
  clear of the seen surface: beside the edge, s beyond its foot, or closing
  in to 1.5 s short of it when something stands beside it.  A move that
  stops short is one leg: the robot goes on towards the same sudden point
  while each leg brings it a quarter step nearer.
* Two sudden points are the same within s + dθ (r1 + r2); the one moved to
  becomes *visited* when the robot turns elsewhere, and choosing a visited
  one again is step 5.
* The verdict: step 5 compares sudden points, not the robot's states, so it
  proves nothing; it answers ``unreachable`` only where the scan shows a
  closed surface round the robot with the target beyond it
  (:func:`enclosed`).  Otherwise the standoff halves and the robot chooses
  afresh, down to the configured standoff over 16 (then ``gave_up``); so
  every run ends.
* Steps 3 and 4 reproduce the NSPMR paper's criticism ("chooses the further
  sudden point if it appears earlier in the scan direction") only for the
  first move; ``choice="first"`` applies it to every move.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nspmr.core.observation import Observation, Point, SensorConfig
from nspmr.planners.options import option

from ..base import Action, Planner
from .loops import FLOOR_DIVISOR

UNLIMITED_RANGE = 1e4                 # the "unlimited" ring (m)
BREAK_INCIDENCE = math.radians(10.0)  # lambda: the flattest view of a surface still joined
MIN_RAYS = 180


@dataclass(frozen=True)
class SuddenPoint:
    """An edge where the range reading changes suddenly between rays ``ray`` and ``ray + side``."""

    ray: int          # the ray that sees the edge (the nearer reading)
    range: float      # its reading (m)
    side: int         # +1: the free side is counter-clockwise (higher ray index); -1 clockwise
    point: Point      # the edge, in world coordinates
    kind: str         # "jump" (to a farther surface) or "open" (to nothing seen)


def _predicted(px, py, ux, uy, a: int, b: int) -> np.ndarray:
    """Range at which each ray ``i + b`` meets the line through hits ``i + a`` and ``i``."""
    qx, qy = np.roll(px, -a), np.roll(py, -a)
    dx, dy = px - qx, py - qy                       # direction of the surface at hit i
    vx, vy = np.roll(ux, -b), np.roll(uy, -b)
    den = vx * dy - vy * dx
    num = px * dy - py * dx
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(np.abs(den) > 1e-12, num / np.where(den == 0, 1.0, den), np.inf)
    return np.where(out > 0, out, np.inf)


def _joined(obs: Observation, min_gap: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hit mask; for each pair (i, i+1), whether both are hits and whether one surface.

    Two neighbouring hits are one surface when they lie no farther apart than
    max(min_gap, r sin(dθ) / sin(λ - dθ)) (r: the nearer reading), or when
    either one continues the straight line through its other neighbour and
    itself to within 2 % of its range (a straight wall seen edge-on).
    """
    n = len(obs.ranges)
    dtheta = 2.0 * math.pi / n
    r = obs.ranges
    hit = r < obs.max_range
    ux, uy = np.cos(obs.angles), np.sin(obs.angles)
    px, py = r * ux, r * uy
    gap = np.hypot(np.roll(px, -1) - px, np.roll(py, -1) - py)
    near = np.minimum(r, np.roll(r, -1))
    limit = np.maximum(min_gap, near * math.sin(dtheta) / math.sin(BREAK_INCIDENCE - dtheta))
    both = hit & np.roll(hit, -1)
    r_next = np.roll(r, -1)
    # the line through hits i-1 and i, continued to ray i+1 ...
    ahead = _predicted(px, py, ux, uy, -1, 1)
    straight = np.roll(hit, 1) & (np.abs(ahead - r_next) <= 0.02 * r_next)
    # ... or the line through hits i+2 and i+1, continued back to ray i
    back = np.roll(_predicted(px, py, ux, uy, 1, -1), -1)
    straight |= np.roll(hit, -2) & (np.abs(back - r) <= 0.02 * r)
    return hit, both, both & ((gap <= limit) | straight)


def sudden_points(obs: Observation, min_gap: float) -> list[SuddenPoint]:
    """Step 2: the sudden points of one sweep, in ray order.

    Between rays i and i+1: a hit next to nothing seen makes the hit an "open"
    sudden point; two hits that do not belong to one surface (see the module
    docstring, ``min_gap`` = 2 s) make the nearer one a "jump" sudden point.
    """
    n = len(obs.ranges)
    if 2.0 * math.pi / n >= BREAK_INCIDENCE:
        raise ValueError(f"sudden points need more than 36 rays, got {n}")
    hit, both, joined = _joined(obs, min_gap)
    x, y = obs.position
    out = []

    def make(k: int, side: int, kind: str) -> SuddenPoint:
        r = float(obs.ranges[k])
        a = float(obs.angles[k])
        return SuddenPoint(k, r, side, (x + r * math.cos(a), y + r * math.sin(a)), kind)

    for i in range(n):
        j = (i + 1) % n
        if both[i]:
            if not joined[i]:
                if obs.ranges[i] <= obs.ranges[j]:
                    out.append(make(i, +1, "jump"))
                else:
                    out.append(make(j, -1, "jump"))
        elif hit[i]:
            out.append(make(i, +1, "open"))
        elif hit[j]:
            out.append(make(j, -1, "open"))
    return out


def seen_surface(obs: Observation, min_gap: float) -> tuple[np.ndarray, ...]:
    """The surface the scan sees, in world coordinates, as segments (ax, ay, bx, by).

    Neighbouring hits of one surface are joined; every hit is also a segment
    of its own, so that isolated hits count.
    """
    hit, _, joined = _joined(obs, min_gap)
    x, y = obs.position
    px = x + obs.ranges * np.cos(obs.angles)
    py = y + obs.ranges * np.sin(obs.angles)
    qx, qy = np.roll(px, -1), np.roll(py, -1)
    ax = np.concatenate([px[joined], px[hit]])
    ay = np.concatenate([py[joined], py[hit]])
    bx = np.concatenate([qx[joined], px[hit]])
    by = np.concatenate([qy[joined], py[hit]])
    return ax, ay, bx, by


def enclosed(obs: Observation) -> bool:
    """Whether the scan shows a closed surface round the robot, with the target beyond it.

    Every ray sees an obstacle, every two neighbouring hits are one surface
    with no gap a robot could pass (the breakpoint test of :func:`_joined`
    with no standoff allowance), and the target ray meets that surface before
    the target.  Then no way leads from the robot to the target.
    """
    if not (obs.ranges < obs.max_range).all() or obs.goal_range > obs.goal_distance:
        return False
    return bool(_joined(obs, 0.0)[2].all())


def clearance(q: Point, surface: tuple[np.ndarray, ...]) -> float:
    """Distance from q to the seen surface (infinite when nothing is seen)."""
    ax, ay, bx, by = surface
    if len(ax) == 0:
        return math.inf
    ex, ey = bx - ax, by - ay
    ee = ex * ex + ey * ey
    t = np.where(ee > 0, ((q[0] - ax) * ex + (q[1] - ay) * ey) / np.where(ee > 0, ee, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    dx, dy = q[0] - (ax + t * ex), q[1] - (ay + t * ey)
    return float(np.sqrt((dx * dx + dy * dy).min()))


def approach(obs: Observation, sp: SuddenPoint, standoff: float, min_move: float,
             surface: tuple[np.ndarray, ...]) -> tuple[Point, bool] | None:
    """Where to move towards sudden point ``sp``: a point on one of the robot's rays.

    See the module docstring ("Moving to a sudden point").  Returns the point
    and whether it is beside the edge (False: the move stops short of it), or
    None when no ray will do.
    """
    n = len(obs.ranges)
    dtheta = 2.0 * math.pi / n
    x, y = obs.position

    def along(m: int, length: float) -> Point | None:
        """The point ``length`` along ray ``sp.ray + side * m``, if it is a move to make."""
        j = (sp.ray + sp.side * m) % n
        length = min(length, float(obs.ranges[j]) - standoff)
        if length < min_move:
            return None
        a = float(obs.angles[j])
        q = (x + length * math.cos(a), y + length * math.sin(a))
        if clearance(q, surface) < standoff - 1e-9:
            return None
        return q

    # beside the edge: the rays that pass it between s and 2 s away (at least one is tried)
    first = None
    for m in range(2, n // 4 + 1):
        lateral = sp.range * math.sin((m - 1) * dtheta)
        if lateral < standoff:
            continue                       # ray m - 1 would pass the edge too near
        if first is None:
            first = m
        elif lateral > 2 * standoff:
            break                          # farther off than 2 s: no longer a way to this edge
        beside = sp.range * math.cos(m * dtheta) + standoff
        q = along(m, beside)
        if q is not None:
            return q, math.hypot(q[0] - x, q[1] - y) >= beside - 1e-9
    # nearer the edge: something stands in the way beside it, so close in along a ray
    # between the edge's own ray and that band, to stop 1.5 s short of the edge
    for m in range((first or n // 4 + 1) - 1, -1, -1):
        q = along(m, sp.range * math.cos(m * dtheta) - 1.5 * standoff)
        if q is not None:
            return q, False
    return None


@dataclass
class PointBug(Planner):
    """PointBug; see the module docstring for the steps and every decision."""

    name = "pointbug"
    reference = "Buniyamin, Wan Ngah, Sariff & Mohamad 2011, PointBug"

    standoff: float = option(0.3, low=0.0, low_open=True,
                             doc="distance kept from a sudden point's edge (m)")
    unlimited: bool = option(False)   # True: a 1e4 m ring, the source's unlimited range
    scan: str = option("ccw", choices=("ccw", "cw"),
                       doc="sweep direction from the target bearing: 'ccw' or 'cw'")
    choice: str = option("nearest", choices=("nearest", "first"),
                         doc="later output points: 'nearest' (step 4) or 'first' (NSPMR's reading)")

    def __post_init__(self) -> None:
        super().__post_init__()
        self._configured_standoff = self.standoff
        if self.rays is not None and self.rays < MIN_RAYS:
            self.refuse("rays", f"pointbug needs a dense ring of at least {MIN_RAYS} rays, "
                        f"got {self.rays}")

    def sensor(self) -> SensorConfig:
        if self.unlimited:
            rng = UNLIMITED_RANGE
        else:
            rng = max(self.sensor_range, 2 * self.standoff + self.step)
        return SensorConfig(rays=self.rays or 360, range=float(rng))

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        self.standoff = self._configured_standoff
        self.goal = goal
        self.visited: list[tuple[Point, float]] = []    # earlier output points: (edge, range)
        self.current: tuple[Point, float] | None = None  # the one moved to last
        self.arrived = False      # True: the last move ended beside it; False: short of it
        self.goal_moves = 0
        self.legs = 0

    def stats(self) -> dict:
        return {"sudden_points": len(self.visited) + (self.current is not None),
                "goal_moves": self.goal_moves, "sudden_legs": self.legs}

    def act(self, obs: Observation) -> Action:
        # step 1: the target is visible, go straight to it
        if obs.goal_range > obs.goal_distance + 1e-9:
            return Action.move_to(self.goal)
        if obs.goal_range >= obs.max_range:
            # step 1, limited range: nothing seen towards the target (the sensor's infinity)
            length = obs.max_range - self.standoff
            a = obs.goal_bearing
            self.goal_moves += 1
            self._leave_current()
            return Action.move_to((obs.position[0] + length * math.cos(a),
                                   obs.position[1] + length * math.sin(a)))

        # step 2: sweep the ring for sudden points that the robot can approach
        s = self.standoff
        n = len(obs.ranges)
        dtheta = 2.0 * math.pi / n
        min_move = 0.25 * self.step
        surface = seen_surface(obs, 2 * s)
        candidates = []
        for sp in sudden_points(obs, 2 * s):
            again = False
            if self.current is not None and self._same(sp, self.current, dtheta):
                again = True
                if self.arrived or sp.range > self.current[1] - min_move:
                    continue           # the one the robot stands beside, or no nearer to it
            move = approach(obs, sp, s, min_move, surface)
            if move is not None:
                candidates.append((sp, move, again))
        if not candidates:
            why = "step 5: the target is not visible and no sudden point is left to move to"
            if enclosed(obs):
                return Action.declare_unreachable(why + " (a closed surface surrounds the robot)")
            return self._lower_standoff(obs, why + ", but the scan shows a way out")

        sigma = 1 if self.scan == "ccw" else -1
        k_goal = int(round(obs.goal_bearing / dtheta)) % n

        def sweep(c):                                  # position in the sweep from the target
            return ((c[0].ray - k_goal) * sigma) % n

        def to_goal(c):
            return math.hypot(c[0].point[0] - self.goal[0], c[0].point[1] - self.goal[1])

        nearest = min(candidates, key=lambda c: (to_goal(c), sweep(c)))
        unfinished = [c for c in candidates if c[2]]
        if unfinished:
            chosen = min(unfinished, key=lambda c: c[0].range)   # the move is not over yet
        elif self.current is None and not self.visited:
            chosen = min(candidates, key=sweep)        # step 3: the first output point
        elif self.choice == "first":                   # step 4, as the NSPMR paper reads it
            closer = [c for c in candidates if to_goal(c) < obs.goal_distance]
            chosen = min(closer, key=sweep) if closer else nearest
        else:
            chosen = nearest                           # step 4: nearest the target

        sp, (q, beside), again = chosen
        if not again:
            self._leave_current()
        # step 5: a sudden point chosen a second time closes a loop
        for edge, rng in self.visited:
            if self._same(sp, (edge, rng), dtheta):
                return self._lower_standoff(
                    obs, f"step 5: sudden point ({sp.point[0]:.2f}, {sp.point[1]:.2f}) revisited "
                    f"after {len(self.visited)} output points: the robot would loop")
        if not again:
            self.mark("sudden", obs, f"S{len(self.visited) + 1} ({sp.kind}) at "
                      f"({sp.point[0]:.2f}, {sp.point[1]:.2f})")
        self.current = (sp.point, sp.range)            # seen nearer on a further leg
        self.arrived = beside
        self.legs += 1
        return Action.move_to(q)

    def _lower_standoff(self, obs: Observation, why: str) -> Action:
        """Step 5 without proof: PointBug afresh from here at half the standoff, or give up.

        The rule compares sudden points, not the robot's states, so it proves
        nothing about the target (see "The verdict" in the module docstring).
        A smaller standoff opens edges the robot could not approach; at the
        least one (the configured standoff over 16) the robot gives up.
        """
        floor = self._configured_standoff / FLOOR_DIVISOR
        if self.standoff <= floor * (1.0 + 1e-9):
            return Action.give_up(f"{why}; the rule proves nothing, and the standoff is at "
                                  f"its least, {floor:.3g} m")
        new = max(floor, 0.5 * self.standoff)
        self.mark("standoff", obs, f"{why}: standoff {self.standoff:.3g} -> {new:.3g} m")
        self.standoff = new
        self.visited, self.current, self.arrived = [], None, False
        return self.act(obs)

    def options(self) -> dict:
        return {**super().options(), "standoff": self._configured_standoff}

    def _leave_current(self) -> None:
        """The robot turns to another target: the sudden point moved to last is visited."""
        if self.current is not None:
            self.visited.append(self.current)
        self.current = None

    def _same(self, sp: SuddenPoint, other: tuple[Point, float], dtheta: float) -> bool:
        """Whether ``sp`` is the sudden point ``other`` (edge, range), up to resolution."""
        edge, rng = other
        tol = self.standoff + dtheta * (sp.range + rng)
        return math.hypot(sp.point[0] - edge[0], sp.point[1] - edge[1]) <= tol
