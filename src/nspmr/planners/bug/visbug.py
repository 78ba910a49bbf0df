"""VisBug-21 (Lumelsky & Skewis).

Source: V. J. Lumelsky and T. Skewis, "Incorporating range sensing in the
robot navigation function", IEEE Transactions on Systems, Man, and
Cybernetics 20(5) (1990) 1058-1069: algorithm VisBug-21, the range-sensing
version of Bug2.

VisBug-21 produces Bug2's path (:mod:`nspmr.planners.bug.bug2`), but the
robot does not walk all of it: it uses its range sensor to see ahead along
that path and moves straight to an intermediate target T_i, the farthest
point of the path it can see.  Main body:

1. Move towards T_i, recomputing it (procedure Compute T_i-21) after each
   move, until T is reached (stop).
2. If T_i is the robot's own position, it is on the boundary: make one step of
   Bug2's boundary following, then go to 1.  If it is back at the last hit
   point H_j without having met the m-line nearer T than H_j, T is
   unreachable (Bug2's test).

Procedure Compute T_i-21, from the robot's position C:

* step 1: if T is visible (and motion to goal can go all the way), T_i = T;
* step 2: while moving along the m-line, T_i is the m-line ahead (Bug2's
  motion to goal) up to the hit point H_j;
* step 3: on the boundary, if a point of the m-line nearer T than H_j is
  visible, T_i is the one nearest T; moving there leaves the boundary, and
  step 2 resumes from it;
* step 4: otherwise T_i is the farthest point, along the boundary that Bug2
  would follow from here, which the robot sees and can reach in a straight
  line; if none, T_i = C.

Boundary following, its loop test and the bumper are the shared ones
(:mod:`nspmr.planners.bug.boundary`); the class extends
:class:`~nspmr.planners.bug.bug2.Bug2`, since VisBug-21 is Bug2 with range
sensing, and Bug2 does every step the source takes from it.  Decisions
(each is tested in ``tests/planners/test_visbug.py``; the reasons at length are in
``docs/planners/bug-family.md``):

* "The boundary Bug2 would follow" is the shared follower's contour.  Step 4
  runs a copy of the follower ahead, virtually, judging each lattice point by
  the current scan alone (:class:`_View`: blocked, free only where its
  standoff disc lies in the region the scan shows free, else unknown); the
  look-ahead stops at an unknown point, where the contour closes, at a move
  across the m-line nearer T than H_j, or after ``lookahead`` moves.
* A step-4 shortcut runs along a lattice direction (a ray), shorter than its
  reading, through points known free, and only if shorter than the contour;
  the robot goes on with the follower's state at T_i, so the loop test is
  the one it would have met walking.  A step-3 shortcut runs along a ray to
  the m-line, keeping the follower's threshold from every point seen, and
  needs the next step of the m-line from it to be possible (as at Bug2's L_j).
* Steps 1, 3 and 4 are tried in that order on every lattice point of the
  contour, not before the first hit point.  Step 1 needs the free travel
  towards T (:func:`~nspmr.planners.bug.motion.free_travel`) to reach it; an
  obstacle the scan missed sets a bar for later step-1 leaves, so the run
  still ends.  The source's semiplane rules are not built: any m-line target
  nearer T than H_j (by a quarter pitch) keeps Bug2's progress argument.
* The ring is dense enough that a wall facing the robot is one surface as
  far as the sensor reaches (:func:`~nspmr.planners.bug.boundary.dense_ring`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nspmr.core.observation import Observation, Point
from nspmr.planners.options import option

from ..base import Action
from ..lattice import DI, DJ
from .boundary import (
    BoundaryFollower,
    distance,
    free_clearance,
    free_travel,
    ring_kernels,
    segment_intersection,
)
from .bug2 import Bug2
from .loops import narrow_gap

FREE, BLOCKED, UNKNOWN = 1, 0, -1
DI_DJ_TO_K = {(DI[k], DJ[k]): k for k in range(8)}     # lattice direction -> its index
_BLOCK = 8          # the scan's verdicts on lattice points are computed 8 x 8 at a time
_OFFSETS = [(a, b) for a in range(_BLOCK) for b in range(_BLOCK)]
_OFF_A = np.array([a for a, _ in _OFFSETS])
_OFF_B = np.array([b for _, b in _OFFSETS])


class _View:
    """What one scan shows, relative to the robot: seen surface, and the region shown free.

    The seen surface is the follower's: the polyline through consecutive ray
    hits that lie within ``standoff`` of each other, plus every hit.  The
    region shown free is the star polygon through the rays' end points; its
    edges that are not seen surface (shadow edges, the range limit) are
    *open*: beyond them the robot knows nothing.
    """

    def __init__(self, obs: Observation, standoff: float, threshold: float) -> None:
        self.standoff, self.threshold = standoff, threshold
        a = obs.angles
        r = np.minimum(obs.ranges, obs.max_range)
        self.n = len(a)
        self.px, self.py = r * np.cos(a), r * np.sin(a)
        hit = obs.ranges < obs.max_range
        qx, qy = np.roll(self.px, -1), np.roll(self.py, -1)
        joined = hit & np.roll(hit, -1) & (np.hypot(qx - self.px, qy - self.py) <= standoff)
        self.sx0 = np.concatenate([self.px[joined], self.px[hit]])
        self.sy0 = np.concatenate([self.py[joined], self.py[hit]])
        self.sx1 = np.concatenate([qx[joined], self.px[hit]])
        self.sy1 = np.concatenate([qy[joined], self.py[hit]])
        self.ox0, self.oy0 = self.px[~joined], self.py[~joined]
        self.ox1, self.oy1 = qx[~joined], qy[~joined]
        self.hx, self.hy = self.px[hit], self.py[hit]
        self.cx, self.cy = obs.position
        self._cache: dict[tuple[int, int], int] = {}

    def node_verdict(self, f: BoundaryFollower, node: tuple[int, int]) -> int:
        """The verdict on a lattice point of follower ``f``, computed a block at a time."""
        v = self._cache.get(node)
        if v is None:
            bi, bj = node[0] // _BLOCK * _BLOCK, node[1] // _BLOCK * _BLOCK
            block = [(bi + a, bj + b) for a, b in _OFFSETS]
            x = (f.anchor[0] + f.pitch * (bi + _OFF_A)) - self.cx
            y = (f.anchor[1] + f.pitch * (bj + _OFF_B)) - self.cy
            self._cache.update(zip(block, self.verdicts(x, y).tolist()))
            v = self._cache[node]
        return v

    def verdicts(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """FREE, BLOCKED or UNKNOWN for each point (relative to the robot).

        Blocked: nearer than the threshold to the seen surface; free: inside
        the star polygon (on the robot's side of the edge of its sector) and a
        standoff clear of its open edges; unknown otherwise.  One compiled loop
        (:func:`nspmr.kernels.ring.view_verdicts`); its numpy statement is the
        oracle ``verdicts_reference`` of ``tests/planners/bug_oracles.py``.
        """
        step = 2.0 * math.pi / self.n
        sector = np.floor((np.arctan2(y, x) % (2.0 * math.pi)) / step).astype(np.int64) % self.n
        x = np.ascontiguousarray(x, dtype=float)
        y = np.ascontiguousarray(y, dtype=float)
        mx, my = float(x.mean()), float(y.mean())
        spread = float(np.hypot(x - mx, y - my).max())
        out = np.empty(len(x), dtype=np.int64)
        ring_kernels().view_verdicts(x, y, sector, self.px, self.py, self.sx0, self.sy0,
                                     self.sx1, self.sy1, self.ox0, self.oy0, self.ox1,
                                     self.oy1, mx, my, spread, float(self.threshold),
                                     float(self.standoff), out)
        return out

    @staticmethod
    def _nearest(x, y, ax, ay, bx, by, reach: float) -> np.ndarray:
        """Distance from each point to the nearest segment, exact up to ``reach`` (inf beyond)."""
        if ax.size == 0:
            return np.full(len(x), np.inf)
        # only segments within reach of the points' bounding circle can matter
        cx, cy = float(x.mean()), float(y.mean())
        spread = float(np.hypot(x - cx, y - cy).max())
        # the point-segment distances, in one compiled loop (its numpy statement is
        # the oracle nearest_reference of tests/planners/bug_oracles.py)
        out = np.empty(len(x))
        ring_kernels().nearest(x, y, ax, ay, bx, by, cx, cy, spread + reach, out)
        return out

    def segment_clearance(self, x: float, y: float, ux: float, uy: float,
                          length: float) -> float:
        """Distance from the segment (x, y) -> (x, y) + length * u to the nearest hit seen."""
        if self.hx.size == 0:
            return math.inf
        hx, hy = self.hx - x, self.hy - y
        along = np.clip(hx * ux + hy * uy, 0.0, length)
        return float(np.hypot(hx - along * ux, hy - along * uy).min())


@dataclass
class VisBug(Bug2):
    """VisBug-21: Bug2's path, cut short by intermediate targets the range sensor sees."""

    name = "visbug"
    reference = "Lumelsky & Skewis 1990, VisBug-21"

    lookahead: int = option(2000, low=0, high=10**12,
                            doc="most virtual moves of the step-4 look-ahead per decision")

    dense = True                 # it sees along the contour as far as the sensor reaches

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        self.visible_bar = math.inf        # step 1 only from points nearer T than this
        self.goal_leave = False            # the last leave was a step-1 one
        self.counts = {"goal_visible": 0, "mline_shortcuts": 0, "boundary_shortcuts": 0,
                       "virtual_moves": 0}

    def stats(self) -> dict:
        return dict(self.counts)

    def restart(self, obs: Observation) -> None:
        super().restart(obs)
        self.visible_bar = math.inf
        self.goal_leave = False

    def _hit(self, obs: Observation) -> None:
        if self.goal_leave:
            # step 1 was taken, and an obstacle the scan missed stopped the robot
            self.visible_bar = min(self.visible_bar, obs.goal_distance - self.step)
            self.mark("broken", obs, "step 1 promised T")
        self.goal_leave = False
        super()._hit(obs)

    def act(self, obs: Observation) -> Action:
        action = self.to_goal(obs)                       # step 2: along the m-line (or to T)
        if action is not None:
            return action
        if self.mode == "goal":
            self._hit(obs)                               # Bug2's hit point H_j
        if self.pending is None:                         # on a lattice point of the contour
            action = (self._goal_visible(obs) or self._to_mline(obs)
                      or self._along_boundary(obs))
            if action is not None:
                return action
        return super().act(obs)                          # T_i = C: one step of Bug2

    # -- Compute T_i-21 ---------------------------------------------------------------

    def _goal_visible(self, obs: Observation) -> Action | None:
        """Step 1: T is visible and motion to goal can go all the way: T_i = T."""
        d = obs.goal_distance
        if d >= self.visible_bar:
            return None
        thr = free_clearance(self.standoff, self.pitch)
        if free_travel(obs, self.standoff, thr, self.standoff + self.step) < d - 1e-9:
            return None
        q = self.goal_step(obs)
        if q is None:
            return None
        self.counts["goal_visible"] += 1
        self.mark("leave", obs, f"L{self.hits} (T visible)")
        self.mode = "goal"
        self.goal_leave = True
        return Action.move_to(q)

    def _to_mline(self, obs: Observation) -> Action | None:
        """Step 3: the visible point of the m-line nearest T, if nearer T than H_j."""
        cx, cy = obs.position
        sx, sy = self.start
        tx, ty = self.goal
        mx, my = tx - sx, ty - sy
        u = np.cos(obs.angles)
        v = np.sin(obs.angles)
        denom = u * my - v * mx                          # cross(ray, m-line)
        ok = np.abs(denom) > 1e-12
        wx, wy = sx - cx, sy - cy
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(ok, (wx * my - wy * mx) / denom, -1.0)   # along the ray
            s = np.where(ok, (wx * v - wy * u) / denom, -1.0)     # along the m-line
        ok &= (t > 1e-9) & (s >= 0.0) & (s <= 1.0) & (t <= obs.ranges - self.standoff)
        if not ok.any():
            return None
        qx, qy = cx + t * u, cy + t * v
        dq = np.hypot(tx - qx, ty - qy)
        ok &= dq < self.d_hit - 0.25 * self.pitch
        thr = free_clearance(self.standoff, self.pitch)
        view = _View(obs, self.standoff, thr)
        for i in np.flatnonzero(ok)[np.argsort(dq[ok])]:
            if view.segment_clearance(0.0, 0.0, float(u[i]), float(v[i]), float(t[i])) < thr:
                continue                                 # the move passes too near a seen point
            # from T_i the robot must be able to go on along the m-line (as at Bug2's L_j):
            # the next step of it keeps the standoff and ends where the scan shows free
            ex, ey = (tx - qx[i]) / dq[i], (ty - qy[i]) / dq[i]
            ahead = min(self.step, float(dq[i]))
            rel = (float(qx[i]) - cx, float(qy[i]) - cy)
            if view.segment_clearance(rel[0], rel[1], ex, ey, ahead) < self.standoff:
                continue
            end = (np.array([rel[0] + ahead * ex]), np.array([rel[1] + ahead * ey]))
            if ahead < dq[i] and view.verdicts(*end)[0] != FREE:
                continue
            self.counts["mline_shortcuts"] += 1
            self.mark("leave", obs, f"L{self.hits} (to T_i on the m-line)")
            self.mode = "goal"
            return Action.move_to((float(qx[i]), float(qy[i])))
        return None

    def _along_boundary(self, obs: Observation) -> Action | None:
        """Step 4: the farthest point of Bug2's contour ahead that the robot sees and can reach."""
        f = self.follower
        here = f.point(f.node)
        if self.lookahead == 0 or distance(here, obs.position) > 1e-9:
            return None
        thr = free_clearance(self.standoff, self.pitch)
        view = _View(obs, self.standoff, thr)
        known, nodes = self._look_ahead(obs, view)
        if len(nodes) < 3:
            return None
        every = len(obs.angles) // 8
        arcs = [0.0]
        for a, b in zip(nodes, nodes[1:]):
            arcs.append(arcs[-1] + f.pitch * math.hypot(b[0] - a[0], b[1] - a[1]))
        i0, j0 = nodes[0]
        for k in range(len(nodes) - 1, 1, -1):           # farthest first
            di, dj = nodes[k][0] - i0, nodes[k][1] - j0
            if not (di == 0 or dj == 0 or abs(di) == abs(dj)):
                continue
            n = max(abs(di), abs(dj))
            si, sj = (di > 0) - (di < 0), (dj > 0) - (dj < 0)
            length = f.pitch * math.hypot(di, dj)
            if arcs[k] - length <= 1e-9:
                continue                                 # no shorter than the contour
            ray = DI_DJ_TO_K[(si, sj)] * every
            if float(obs.ranges[ray]) <= length + 1e-9:
                continue                                 # not shorter than its ray's reading
            line = [(i0 + m * si, j0 + m * sj) for m in range(1, n + 1)]
            if any(known.get(m) is False for m in line):
                continue
            if not all(known.get(m) or view.node_verdict(f, m) == FREE for m in line):
                continue                                 # the line leaves the points shown free
            # replay the copy up to T_i, so the robot goes on with the follower's state there
            g = f.copy(known)
            fake = self._virtual_observation(obs)
            for _ in range(k):
                g.propose(fake(g.point(g.node)))
            # the openings beside the skipped part of the contour, as the robot would
            # have seen them walking it (see nspmr.planners.bug.loops.narrow_gap)
            skipped = np.array([(f.pitch * (a - i0), f.pitch * (b - j0)) for a, b in nodes[:k + 1]])
            g.note_gap(*narrow_gap(obs, g.standoff, g.passable(), g.standoff + 2.0 * g.pitch,
                                   skipped))
            self.follower = g
            self.counts["boundary_shortcuts"] += 1
            self.mark("shortcut", obs, f"T_i on the boundary, {arcs[k] - length:.2f} m saved")
            return Action.move_to(g.point(g.node))
        return None

    def _look_ahead(self, obs: Observation, view: _View):
        """Run a copy of the follower ahead on this scan; its verdicts and the nodes it visits."""
        scout = self.follower.copy()
        fake = self._virtual_observation(obs)
        nodes = [scout.node]
        for _ in range(self.lookahead):
            ni, nj = scout.node
            need = [(ni + DI[k], nj + DJ[k]) for k in range(8)
                    if (ni + DI[k], nj + DJ[k]) not in scout.known]
            verdict = [view.node_verdict(scout, m) for m in need]
            if UNKNOWN in verdict:
                break                                    # the scan cannot tell: stop here
            for m, v in zip(need, verdict):
                scout.known[m] = v == FREE
            p = scout.point(scout.node)
            q = scout.propose(fake(p))
            if q is None:
                break                                    # the contour closes (or is stuck)
            cross = segment_intersection(p, q, self.start, self.goal)
            if cross is not None and distance(cross, self.goal) < self.d_hit - 1e-9:
                break                                    # Bug2 would test a leave here
            nodes.append(scout.node)
            self.counts["virtual_moves"] += 1
        return scout.known, nodes

    @staticmethod
    def _virtual_observation(obs: Observation):
        """Observations for the copy at a virtual point: every verdict it needs is known,
        so only the ray test of :meth:`BoundaryFollower._free` reads them, and it passes."""
        open_rays = np.full(len(obs.angles), obs.max_range)

        def at(p: Point) -> Observation:
            return Observation(position=p, goal=obs.goal, angles=obs.angles, ranges=open_rays,
                               max_range=obs.max_range, goal_range=obs.max_range,
                               time=obs.time, step=obs.step)
        return at

