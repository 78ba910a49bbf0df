"""Field D* (Ferguson & Stentz): D* Lite's incremental keys with interpolated, any-angle costs.

Source: D. Ferguson and A. Stentz, "The Field D* algorithm for improved path planning
and replanning in uniform and non-uniform cost environments", Journal of Field Robotics
23(2) (2006) 79-101 (Fig. 5 ``ComputeCost``, Fig. 6 the algorithm, sec. 4 path
extraction); first as "Field D*: an interpolation-based path planner and replanner",
ISRR 2005.

Why Field D* and not Incremental Phi* (Nash, Koenig & Likhachev, IJCAI 2009): Field D*
keeps D* Lite's graph and keys and changes only how rhs is computed, so it runs on the
shared core (:mod:`nspmr.planners.search.core`) and on ``dstar-lite``'s memory, sensing
and safety rules (this class is a subclass): the one difference between the two baselines
is the any-angle cost, which is what a comparison should isolate. Phi* would be a second
kind of search.

Decisions (argued in full, with the measurements behind them, in ``docs/search.md``):

* The graph.  The nodes are ``dstar-lite``'s cells; Field D*'s "cells" are the *squares*
  between four neighbouring nodes, traversable (cost 1 per cell length) when their four
  corner cells are vertices not known blocked and none of their four sides and two
  diagonals was cut by a short ray.  Travel along a square's side costs what
  ``dstar-lite`` charges for that move, not the paper's min(c, b) (which would close a
  corridor one cell wide): every D* Lite move is a Field D* move, so every rhs is at
  most D* Lite's.
* ``ComputeCost(s, s_a, s_b)`` is Fig. 5 with c = 1 (the branch through the neighbouring
  square b never wins with unit costs); rhs(s) is the minimum over the 8 pairs of
  consecutive neighbours.  Costs are ``dstar-lite``'s integer micro-cells (an interpolated
  cost rounded to the nearest unit), so keys compare exactly; the last edge to the goal
  point costs its Euclidean length.
* The heuristic: h = ALPHA x the Euclidean distance, ALPHA = 0.45.  The plain Euclidean
  distance is not consistent with interpolated costs (an rhs set through a point inside
  an edge can get a key below both ends' keys), and waves of tiny rhs decreases then ran
  through the whole search; with ALPHA <= 1/2 the keys are monotone, so each vertex is
  expanded at most twice per search, as in D* Lite.  ALPHA x Euclid is a metric, so
  k_m's update stays a lower bound.
* The core.  Field D*'s rhs is no sum over single edges, so ``min_successor``,
  ``relax_predecessors`` (the optimisation of the paper's sec. 3.3) and
  ``repair_predecessors`` / ``update_edge`` are overridden; a cut edge also updates the
  other corners of the squares beside it.
* Motion (sec. 4).  At a node the robot takes the best option of rhs(s_start); from a
  point on an edge, the cheapest exit from the two squares beside it (golden-section
  search: the function is convex).  The g values a move reads are made exact first
  (:meth:`FieldDStar.settle`).
* Safety: (a) a move along one of the 8 lattice directions is checked by its own ray, as
  in ``dstar-lite``; (b) a move at another angle needs the two rays on each side of it
  to read longer than the move by the arc the ray gap spans at that length, else the
  robot takes ``dstar-lite``'s lattice move (or, on an edge, moves along it to its nearer
  end).  Rule (b) is a margin, not a proof: the tests check every trajectory for
  collisions independently.
* Unreachable: rhs(s_start) infinite is ``dstar-lite``'s proven ``unreachable`` (every
  D* Lite move is a Field D* move).  A broken invariant raises ``PlannerError``; the one
  heuristic stop is a robot on an edge whose nearer end's ray reads blocked.  The top of
  each step (locate, last move onto the goal, scan, search) is ``DStarLite.sense``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from nspmr.core.errors import PlannerError
from nspmr.core.observation import Observation

from ..base import Action
from ..lattice import AXIS, DIAG
from .core import INF, IncrementalSearch
from .dstar_lite import DStarLite
from .graph import DN, GOAL, OFF, W, ij, vertex

# the 8 pairs (axis direction, diagonal direction) of consecutive neighbours
PAIRS = tuple((a, (a + d) % 8) for a in (0, 2, 4, 6) for d in (1, -1))
#: for a neighbour in direction k of s, the pairs of s that contain it
PAIRS_WITH = tuple(tuple(p for p in PAIRS if k in p) for k in range(8))
ALPHA = 0.45                     # the heuristic's scale: see "The heuristic"
_H_SCALE = AXIS * ALPHA
_PHI = (math.sqrt(5.0) - 1.0) / 2.0
_EPS = 1e-9


@dataclass
class FieldDStar(DStarLite):
    """Field D* on dstar-lite's memory of the robot's readings; see the module docstring."""

    name = "field-dstar"
    field_graph = True
    h_scale = _H_SCALE
    reference = ("Ferguson & Stentz, The Field D* algorithm, J. Field Robotics 23(2) 2006 "
                 "(Fig. 5 ComputeCost, Fig. 6); D* Lite keys (Koenig & Likhachev 2002)")

    def reset(self, start, goal) -> None:
        super().reset(start, goal)
        self.counts.update({"interpolated_moves": 0, "edge_moves": 0, "lattice_fallbacks": 0})

    @staticmethod
    def goal_edge_cost(dx: float, dy: float) -> float:
        """The last edge runs straight along the goal ray: its Euclidean length."""
        return AXIS * math.hypot(dx, dy)

    # ------------------------------------------------------------ heuristic and keys

    def cell_h(self, a: int, b: int) -> int:
        """ALPHA x the Euclidean distance between two nodes (floored)."""
        ai, aj = divmod(a, W)
        bi, bj = divmod(b, W)
        return math.floor(_H_SCALE * math.hypot(ai - bi, aj - bj))

    # the core's key: dstar-lite's inlines the octile distance
    calculate_key = IncrementalSearch.calculate_key

    # ------------------------------------------------------------ Fig. 5: ComputeCost

    def square_free(self, s, s1, s2) -> bool:
        """Whether the square with corners s, s1 (axis) and s2 (diagonal) is traversable."""
        a = min(s, s1, s2, s2 - s1 + s)                 # the lower-left corner (ids: i, then j)
        i0, j0, i1, j1 = self.box
        lo_i, lo_j = divmod(a, W)
        lo_i, lo_j = lo_i - OFF, lo_j - OFF
        if not (i0 <= lo_i and lo_i + 1 <= i1 and j0 <= lo_j and lo_j + 1 <= j1):
            return False
        b, c, d = a + DN[0], a + DN[2], a + DN[1]       # east, north, north-east of it
        blocked = self.blocked
        if a in blocked or b in blocked or c in blocked or d in blocked:
            return False
        cut = self.cut
        if not cut:
            return True
        # sides a-b (bit 0 of a), a-c (bit 2 of a), b-d (bit 2 of b), c-d (bit 0 of c);
        # diagonals a-d (bit 1 of a), b-c (bit 3 of b)
        return not (cut.get(a, 0) & 0b0111 or cut.get(b, 0) & 0b1100 or cut.get(c, 0) & 1)

    def compute_cost(self, s, ka: int, kd: int, mask: int | None = None) -> tuple[float, float]:
        """ComputeCost(s, s_a, s_b): (the cost of leaving s through the square of the axis
        neighbour s_1 = s + DN[ka] and the diagonal one s_2 = s + DN[kd], where on the edge
        s_1 s_2 the path goes: y in [0, 1] from s_1 to s_2)."""
        s1, s2 = s + DN[ka], s + DN[kd]
        g = self.g
        g1, g2 = g.get(s1, INF), g.get(s2, INF)
        if mask is None:
            mask = self.open_mask(s)                    # dstar-lite's finite moves from s
        best, where = (AXIS + g1 if mask >> ka & 1 else INF), 0.0   # along the side to s_1
        if g2 == INF:
            return best, where
        diagonal = DIAG + g2 if mask >> kd & 1 else INF  # dstar-lite's diagonal move to s_2
        if diagonal < best:
            best, where = diagonal, 1.0
        if g1 > g2 and self.square_free(s, s1, s2):
            f = (g1 - g2) / AXIS                        # in cell lengths (inf when g1 is)
            if f < 1.0:
                y = min(f / math.sqrt(1.0 - f * f), 1.0)
                vs = round(AXIS * math.sqrt(1.0 + y * y) + (g1 - g2) * (1.0 - y) + g2)
                if vs < best:
                    best, where = vs, y
        return best, where

    # ------------------------------------------------------------ the core's steps

    def min_successor(self, s):
        """rhs(s) from scratch: min over the 8 pairs of ComputeCost, and the goal edge."""
        best = INF
        mask = self.open_mask(s)
        for ka, kd in PAIRS:
            v, _ = self.compute_cost(s, ka, kd, mask)
            if v < best:
                best = v
        w = self.goal_cells.get(s)
        if w is not None and s not in self.goal_cut and s not in self.blocked and w < best:
            best = w
        return best

    def relax_predecessors(self, u) -> None:
        """g(u) fell to rhs(u): rhs(s) = min(rhs(s), ComputeCost of s's pairs holding u)."""
        rhs = self.rhs
        if u == GOAL:
            for s, w in self.succ(GOAL):
                if w < rhs.get(s, INF):
                    rhs[s] = w
                    self.update_vertex(s)
            return
        for k in range(8):
            s = u + DN[(k + 4) % 8]                     # u lies in direction k from s
            best = rhs.get(s, INF)
            new = best
            mask = self.open_mask(s)
            for ka, kd in PAIRS_WITH[k]:
                v, _ = self.compute_cost(s, ka, kd, mask)
                if v < new:
                    new = v
            if new < best:
                rhs[s] = new
                self.update_vertex(s)

    def repair_predecessors(self, u, g_old) -> None:
        """g(u) rose: every neighbour that may have leant on u gets rhs from scratch."""
        rhs = self.rhs
        near = list(self.goal_cells) if u == GOAL else [u + d for d in DN]
        for s in near:
            if s != GOAL and rhs.get(s, INF) != INF:
                rhs[s] = self.min_successor(s)
                self.update_vertex(s)

    def update_edge(self, u, v, c_old, c_new) -> None:
        """The cost of edge (u, v) changed: rhs(u) from scratch."""
        if c_new != c_old:
            self.update_state(u)

    def update_state(self, u) -> None:
        """Field D*'s UpdateState(u): rhs(u) from scratch (rhs(s_goal) stays 0)."""
        if u == GOAL:
            return
        rhs = self.min_successor(u)
        if rhs != self.rhs.get(u, INF):
            self.rhs[u] = rhs
            self.update_vertex(u)

    def learn(self, cells=(), edges=(), goal_edge=None) -> None:
        """Costs changed; a cut edge also closes the squares beside it: update their corners."""
        if self.twin is not None:
            return DStarLite.learn(self, cells, edges, goal_edge)   # the kernel does both
        self.change_costs(cells, edges, goal_edge)
        for u, v in edges:
            ui, uj = ij(u)
            vi, vj = ij(v)
            for ci in range(min(ui, vi) - 1, max(ui, vi) + 2):
                for cj in range(min(uj, vj) - 1, max(uj, vj) + 2):
                    s = vertex(ci, cj)
                    if s not in (u, v):
                        self.update_state(s)
        self.compute_shortest_path()

    # ------------------------------------------------------------ path extraction and motion

    def edge_value(self, a, b, t: float) -> float:
        """g interpolated on the edge from node a (t = 0) to node b (t = 1)."""
        ga, gb = self.g.get(a, INF), self.g.get(b, INF)
        if t <= 0.0:
            return ga
        if t >= 1.0:
            return gb
        if ga == INF or gb == INF:
            return INF
        return (1.0 - t) * ga + t * gb

    def best_exit(self, p: tuple[float, float], a, b):
        """From point p (cell units) on the edge a b: the cheapest point z on another edge of
        the two squares beside a b, by |p z| + g(z); (value, z, the edge's two nodes)."""
        (ai, aj), (bi, bj) = ij(a), ij(b)
        di, dj = bi - ai, bj - aj                       # the edge's direction (axis)
        best, best_z = INF, None
        used: tuple[int, ...] = ()
        for side in (1, -1):
            ni, nj = -dj * side, di * side              # normal towards this square
            c, d = vertex(ai + ni, aj + nj), vertex(bi + ni, bj + nj)
            if not self.square_free(a, c, d):
                continue
            for e0, e1 in ((a, c), (c, d), (d, b), (a, b)):
                v, z = self.min_on_edge(p, e0, e1)
                if v < best:
                    best, best_z, used = v, z, (e0, e1)
        return best, best_z, used

    def min_on_edge(self, p, e0, e1):
        """min over t in [0, 1] of |p z(t)| * AXIS + g(z(t)), z on the edge e0 e1 (convex)."""
        (x0, y0), (x1, y1) = ij(e0), ij(e1)

        def f(t):
            zx, zy = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
            return AXIS * math.hypot(zx - p[0], zy - p[1]) + self.edge_value(e0, e1, t)

        candidates = [(f(0.0), 0.0), (f(1.0), 1.0)]
        lo, hi = 0.0, 1.0
        if self.edge_value(e0, e1, 0.5) != INF:
            for _ in range(40):                         # golden-section search
                m1, m2 = hi - _PHI * (hi - lo), lo + _PHI * (hi - lo)
                if f(m1) <= f(m2):
                    hi = m2
                else:
                    lo = m1
            candidates.append((f((lo + hi) / 2), (lo + hi) / 2))
        v, t = min(candidates)
        return v, (x0 + t * (x1 - x0), y0 + t * (y1 - y0))

    def clear(self, obs: Observation, angle: float, length: float) -> bool:
        """A move of ``length`` metres at ``angle``: rule (a) along a ray, else rule (b)."""
        n = len(obs.angles)
        gap = 2.0 * math.pi / n
        x = (angle % (2.0 * math.pi)) / gap
        k = round(x)
        if abs(x - k) < 1e-9:
            return float(obs.ranges[k % n]) > length + _EPS
        k0 = math.floor(x)
        need = length + length * gap
        return all(float(obs.ranges[(k0 + d) % n]) > need for d in (-1, 0, 1, 2))

    def where(self, p_xy) -> tuple[float, float]:
        return ((p_xy[0] - self.origin[0]) / self.size, (p_xy[1] - self.origin[1]) / self.size)

    def world(self, q) -> tuple[float, float]:
        return (self.origin[0] + self.size * q[0], self.origin[1] + self.size * q[1])

    def act(self, obs: Observation) -> Action:
        last = self.sense(obs)                          # dstar-lite's: locate, scan, search
        if last is not None:
            return last
        here = self.s_start
        p = self.where(obs.position)
        hi, hj = ij(here)
        at_node = math.hypot(p[0] - hi, p[1] - hj) < 1e-7
        twin = self.twin
        if twin is None:
            self.settle([])                             # (the kernel of sense did it)
        every = len(obs.angles) // 8
        for _ in range(9):
            if self.start_cost() == INF:
                # every dstar-lite move is a Field D* move, so this is dstar-lite's proof
                return Action.declare_unreachable("rhs(s_start) is infinite: no path to the "
                                                  "goal through cells not known to be blocked")
            target = (twin.next_point(here, p, at_node) if twin is not None
                      else self.next_point(here, p, at_node))
            if target is not None:
                dx, dy = target[0] - p[0], target[1] - p[1]
                length = math.hypot(dx, dy) * self.size
                if length > _EPS and self.clear(obs, math.atan2(dy, dx), length):
                    self.counts["interpolated_moves" if at_node else "edge_moves"] += 1
                    return Action.move_to(self.world(target))
            self.counts["lattice_fallbacks"] += 1
            if not at_node:
                # on an edge: along it to its nearer end (an axis direction: its own ray)
                dx, dy = hi - p[0], hj - p[1]
                length = math.hypot(dx, dy) * self.size
                k = round(math.atan2(dy, dx) / (math.pi / 4)) % 8
                if float(obs.ranges[k * every]) > length + _EPS:
                    return Action.move_to(self.centre(here))
                # (possible only if something moved onto the edge the robot came along)
                return Action.give_up("on an edge whose nearer end's ray reads blocked")
            # dstar-lite's move: along a lattice direction, checked by its own ray
            k = self.best_move()
            if k < 0:
                raise PlannerError("rhs(s_start) is finite but no successor is")
            t = here + DN[k]
            if float(obs.ranges[k * every]) > (math.sqrt(2.0) if k % 2 else 1.0) * self.size + _EPS:
                self.counts["moves"] += 1
                return Action.move_to(self.centre(t))
            self.learn(edges=[(here, t)])
        raise PlannerError("more than 8 replans in one step")

    def next_point(self, here, p, at_node):
        """The next point of the path (cell units), read from g values made exact first."""
        for _ in range(4):
            target, used = self.node_target(here) if at_node else self.edge_target(p)
            if all(self.g.get(n, INF) == self.rhs.get(n, INF) for n in used):
                break
            self.settle(used)
        return target

    def settle(self, nodes) -> None:
        """Make the g of every node the move is read from exact.

        Decision: D* Lite's search guarantees only g(s_start); an interpolated move reads
        the g of two neighbours (from a node, or the ends of the exit edge from an edge
        point), which the last search may have left inconsistent (we saw the robot step
        back and forth on stale values).  So the search is resumed with each inconsistent
        one of them as s_start in turn (then the point is chosen again, at most 4 times) (k_m brought up to date first, as Fig. 4 does before
        a resumed search), then with the robot's own node again.
        """
        here = self.s_start
        for n in nodes:
            if self.g.get(n, INF) != self.rhs.get(n, INF) and n != here:
                self.s_start = n
                self.move_start()
                self.compute_shortest_path()
        if self.s_start != here or self.g.get(here, INF) != self.rhs.get(here, INF):
            self.s_start = here
            self.move_start()
            self.compute_shortest_path()

    def node_target(self, s):
        """The best option of rhs(s): a point in cell units, or None for the goal edge."""
        best, target = INF, None
        used: tuple[int, ...] = ()
        for ka, kd in PAIRS:
            v, y = self.compute_cost(s, ka, kd)
            if v < best:
                (ai, aj), (bi, bj) = ij(s + DN[ka]), ij(s + DN[kd])
                best, target = v, (ai + y * (bi - ai), aj + y * (bj - aj))
                used = (s + DN[ka], s + DN[kd])
        return target, used

    def edge_target(self, p):
        """From a point on an edge between two nodes: the cheapest exit (sec. 4)."""
        a, b = self.edge_of(p)
        _, z, used = self.best_exit(p, a, b)
        return z, used

    @staticmethod
    def edge_of(p):
        """The two nodes of the edge that point p (cell units) lies on."""
        fi, fj = math.floor(p[0] + 1e-9), math.floor(p[1] + 1e-9)
        if abs(p[0] - round(p[0])) < 1e-7:              # on a vertical edge x = i
            i = round(p[0])
            return vertex(i, fj), vertex(i, fj + 1)
        j = round(p[1])                                 # on a horizontal edge y = j
        return vertex(fi, j), vertex(fi + 1, j)
