"""nspmr-m's graph for the shared D* Lite core (:mod:`nspmr.planners.search.core`).

The search runs backwards from the goal over NSPMR's 8-connected lattice in a
box [bi0, bi1] x [bj0, bj1], with the freespace assumption.  What this module
adds to the core is the graph only (``succ`` and ``h``):

* an edge costs its length (exact integers, micro lattice units), infinity
  where the memory holds it blocked (``mask``), and ``penalty`` more for each
  of its ends that is a suspect point.  Decision: the penalty is charged at
  both ends, not on entering only, because the core needs symmetric costs
  (Succ = Pred); a path through one suspect point pays it twice, which keeps
  the ranking "fewer suspect points first";
* vertices are local ints li * H + lj; a frame of one node all round, never
  entered, keeps every neighbour inside;
* the goal is a virtual vertex ``GOAL`` linked, at the Euclidean distance,
  to the lattice points within one diagonal step of it (NSPMR's last step);
* h is the octile distance between lattice points (Euclidean to the goal's
  own point): consistent, and never above a path's cost.

See :mod:`nspmr.planners.nspmr_m` for the design.
"""

from __future__ import annotations

import math

from nspmr.core.errors import PlannerError

from ..lattice import AXIS, COST, DI, DIAG, DJ, octile_cost
from ..search.core import INF, IncrementalSearch
from .memory import DN, OPEN_DIRS, Memory, ij_of, node_of

_C2 = DIAG - 2 * AXIS


class Search(IncrementalSearch):
    """D* Lite (the shared core) over the memory, on a box; see the module docstring."""

    s_start: int                    # always a local vertex here

    def __init__(self, memory: Memory, box: tuple[int, int, int, int],
                 links: dict[int, float], goal_ij: tuple[float, float], start: int,
                 penalty: int, side: bool = False) -> None:
        bi0, bj0, bi1, bj1 = box
        self.side = side                            # diagonals pay for suspect side points
        self.box = box
        self.fi, self.fj = bi0 - 1, bj0 - 1          # frame origin
        self.H = H = bj1 - bj0 + 3
        self.W = W = bi1 - bi0 + 3
        self.GOAL = W * H
        self.DL = tuple(DI[k] * H + DJ[k] for k in range(8))
        self.penalty = penalty
        self.pen: dict[int, int] = {}
        # bit k of mask[u]: the edge from u along direction k is blocked (or leaves the box)
        mask = bytearray(W * H)
        for li in range(1, W - 1):
            for lj in (1, H - 2):
                self._mask_frame(mask, li, lj)
        for lj in range(1, H - 1):
            for li in (1, W - 2):
                self._mask_frame(mask, li, lj)
        self.mask = mask
        for e in memory.blocked:
            n, k = e >> 2, e & 3
            a, b = self.local(n), self.local(n + DN[k])
            if a is not None and b is not None:
                mask[a] |= 1 << k
                mask[b] |= 1 << (k + 4)
        for m in memory.suspect:
            a = self.local(m)
            if a is not None:
                self.pen[a] = penalty
        self.links: dict[int, float] = {}
        for n, c in links.items():
            loc = self.local(n)
            if loc is not None:
                self.links[loc] = c if c == INF else math.ceil(AXIS * c)
        self.goal_ij = goal_ij
        self.s_start = self.inside(start)
        self._sij = divmod(self.s_start, H)
        self.initialize(self.GOAL)
        self.compute_shortest_path()

    # --- the lattice box -------------------------------------------------------------------

    def _mask_frame(self, mask: bytearray, li: int, lj: int) -> None:
        for k in range(8):
            ni, nj = li + DI[k], lj + DJ[k]
            if ni <= 0 or nj <= 0 or ni >= self.W - 1 or nj >= self.H - 1:
                mask[li * self.H + lj] |= 1 << k

    def _frame_edge(self, a: int, k: int) -> bool:
        li, lj = divmod(a, self.H)
        ni, nj = li + DI[k], lj + DJ[k]
        return ni <= 0 or nj <= 0 or ni >= self.W - 1 or nj >= self.H - 1 or \
            li <= 0 or lj <= 0 or li >= self.W - 1 or lj >= self.H - 1

    def local(self, n: int) -> int | None:
        i, j = ij_of(n)
        li, lj = i - self.fi, j - self.fj
        if 1 <= li <= self.W - 2 and 1 <= lj <= self.H - 2:
            return li * self.H + lj
        return None

    def inside(self, n: int) -> int:
        """The local vertex of lattice point n, which the box holds (the robot's)."""
        loc = self.local(n)
        if loc is None:
            raise PlannerError(f"nspmr-m: lattice point {ij_of(n)} outside its search box")
        return loc

    def global_of(self, loc: int) -> int:
        li, lj = divmod(loc, self.H)
        return node_of(li + self.fi, lj + self.fj)

    # --- the graph for the core --------------------------------------------------------------

    def succ(self, u: int) -> list[tuple[int, float]]:
        """(s', c(u, s')) for the finite edges of u; the goal's are its links."""
        pget, DL = self.pen.get, self.DL
        if u == self.GOAL:
            return [(s, c + pget(s, 0)) for s, c in self.links.items() if c < INF]
        pu = pget(u, 0)
        out: list[tuple[int, float]]
        if self.side and self.pen:
            out = []
            for k in OPEN_DIRS[self.mask[u]]:
                t = u + DL[k]
                c = COST[k] + pu + pget(t, 0)
                if k & 1:                                 # the side points of a diagonal
                    c += pget(u + DL[k - 1], 0) + pget(u + DL[(k + 1) & 7], 0)
                out.append((t, c))
        else:
            out = [(u + DL[k], COST[k] + pu + pget(u + DL[k], 0))
                   for k in OPEN_DIRS[self.mask[u]]]
        cl = self.links.get(u)
        if cl is not None and cl < INF:
            out.append((self.GOAL, cl + pu))
        return out

    def h(self, a: int, b: int) -> float:
        """Octile distance between lattice points; Euclidean (rounded down) to the goal."""
        if a == b:
            return 0
        if a == self.GOAL or b == self.GOAL:
            s = b if a == self.GOAL else a
            li, lj = divmod(s, self.H)
            gi, gj = self.goal_ij
            return math.floor(AXIS * math.hypot(li + self.fi - gi, lj + self.fj - gj))
        ai, aj = divmod(a, self.H)
        bi, bj = divmod(b, self.H)
        return octile_cost(ai - bi, aj - bj)

    def calculate_key(self, s: int) -> tuple:
        """The core's calculate_key with h(s_start, s) written out (the hot spot: the octile
        distance AXIS (di + dj) + (DIAG - 2 AXIS) min(di, dj) from the robot's node)."""
        g, r = self.g.get(s, INF), self.rhs.get(s, INF)
        m = g if g < r else r
        if s == self.GOAL:
            return (m + self.h(self.s_start, s) + self.k_m, m)
        li, lj = divmod(s, self.H)
        si, sj = self._sij
        di = li - si if li > si else si - li
        dj = lj - sj if lj > sj else sj - lj
        return (m + AXIS * (di + dj) + _C2 * (di if di < dj else dj) + self.k_m, m)

    # --- the planner's view --------------------------------------------------------------------

    @property
    def start(self) -> int:
        return self.s_start

    @property
    def expansions(self) -> int:
        return self.counts["cells_expanded"]

    def cost_to_goal(self, s: int) -> float:
        """rhs(s): after compute(), the robot's distance to the goal over the memory."""
        return self.rhs.get(s, INF)

    def preds(self, u: int) -> list[tuple[int, float]]:
        """The vertices with an edge into u, and its cost (symmetric: Succ = Pred)."""
        return self.succ(u)

    def compute(self) -> None:
        self.compute_shortest_path()

    def advance(self, n: int) -> None:
        """The robot is at lattice point n (s_start); k_m grows on the next change."""
        self.s_start = self.inside(n)
        self._sij = divmod(self.s_start, self.H)

    def _edge_cost(self, a: int, k: int) -> float:
        if self.mask[a] >> k & 1:
            return INF
        pget, DL = self.pen.get, self.DL
        c = COST[k] + pget(a, 0) + pget(a + DL[k], 0)
        if k & 1 and self.side:
            # a diagonal squeezes between the two axis neighbours of its ends: each of them
            # that is suspect charges the penalty too (D* Lite's "no corner cutting", priced)
            c += pget(a + DL[k - 1], 0) + pget(a + DL[(k + 1) & 7], 0)
        return c

    def change(self, edges: list[int], links: list[int], suspects: dict[int, bool],
               freed: list[int] | tuple[()] = ()) -> None:
        """Fig. 4's loop over changed edge costs (``update_edge`` of the core)."""
        if not (edges or links or suspects or freed):
            return
        self.move_start()
        mask, pen = self.mask, self.pen
        changed: list[tuple[int, int, float, float]] = []      # (u, v, c_old, c_new)

        def edge_to(a: int, k: int, c_old: float) -> None:
            c_new = self._edge_cost(a, k)
            if c_new != c_old:
                b = a + self.DL[k]
                changed.append((a, b, c_old, c_new))
                changed.append((b, a, c_old, c_new))

        for e in edges:                                  # cost up to infinity
            n, k = e >> 2, e & 3
            a, b = self.local(n), self.local(n + DN[k])
            if a is None or b is None or mask[a] >> k & 1:
                continue
            c_old = self._edge_cost(a, k)
            mask[a] |= 1 << k
            mask[b] |= 1 << (k + 4)
            edge_to(a, k, c_old)
        for e in freed:                                  # cost down from infinity (it moved)
            n, k = e >> 2, e & 3
            a, b = self.local(n), self.local(n + DN[k])
            if a is None or b is None or not mask[a] >> k & 1 or self._frame_edge(a, k):
                continue                                 # the box's frame stays closed
            mask[a] &= ~(1 << k)
            mask[b] &= ~(1 << (k + 4))
            edge_to(a, k, INF)
        for n in links:                                  # the goal link is cut
            a = self.local(n)
            if a is None or self.links.get(a, INF) == INF:
                continue
            c_old = self.links[a] + pen.get(a, 0)
            self.links[a] = INF
            changed.append((a, self.GOAL, c_old, INF))
        for m, now in suspects.items():                  # the costs at m go up, or down
            u = self.local(m)
            new_pen = self.penalty if now else 0
            if u is None or pen.get(u, 0) == new_pen:
                continue
            old = [(u, k, self._edge_cost(u, k)) for k in range(8)]
            if self.side:
                # the diagonals beside u: from its axis neighbour a to the next one, a + 2
                for a in (0, 2, 4, 6):
                    v = u + self.DL[a]
                    if 0 <= v < self.GOAL:
                        old.append((v, (a + 3) & 7, self._edge_cost(v, (a + 3) & 7)))
            c_goal = self.links.get(u)
            old_goal = None if c_goal is None or c_goal == INF else c_goal + pen.get(u, 0)
            pen[u] = new_pen
            for a, k, c_old in old:
                if c_old < INF:
                    edge_to(a, k, c_old)
            if old_goal is not None and c_goal is not None:
                changed.append((u, self.GOAL, old_goal, c_goal + new_pen))
        for u, v, c_old, c_new in changed:
            self.update_edge(u, v, c_old, c_new)

    def successors(self, s: int) -> list[tuple[float, int, int]]:
        """(cost to the goal through it, direction (-1: the goal link), next local node)."""
        gget = self.g.get
        out = []
        c = self.links.get(s)
        if c is not None and c < INF:
            out.append((c + self.pen.get(s, 0), -1, self.GOAL))
        for k in OPEN_DIRS[self.mask[s]]:
            t = s + self.DL[k]
            out.append((self._edge_cost(s, k) + gget(t, INF), k, t))
        return out
