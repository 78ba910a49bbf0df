"""D* Lite over nspmr-m's memory (interim: replaced by the shared core ``planners/_search.py``).

See :mod:`nspmr.planners.nspmr_m` for the design.
"""

from __future__ import annotations

import heapq
import math

from .memory import AXIS, COST, DI, DIAG, DJ, DN, INF, OPEN_DIRS, Memory, ij_of, node_of, octile_cost

class Search:
    """D* Lite (Koenig & Likhachev 2002, the optimised version of their Fig. 4) on a box.

    It searches backwards from the goal over the 8-connected lattice of the
    box [bi0, bi1] x [bj0, bj1] with the freespace assumption: a move costs
    its length, infinity along an edge the memory holds blocked, and
    ``penalty`` more into a suspect point.  Costs are exact integers (micro
    lattice units), so that keys tie exactly where they should: with floats,
    round-off in the key comparisons loses repairs.  Nodes are local indices
    (li * H + lj); a frame of one node all round, never entered, keeps every
    neighbour index inside.  g, rhs and the penalties are dicts (a missing
    node is at infinity, or unpenalised), so that a large box costs nothing
    until the search reaches it.  The goal is a virtual node ``GOAL`` linked,
    at the Euclidean distance, to the lattice points within one diagonal step
    of it (NSPMR's last step).
    """

    def __init__(self, memory: Memory, box: tuple[int, int, int, int],
                 links: dict[int, float], goal_ij: tuple[float, float], start: int,
                 penalty: int) -> None:
        bi0, bj0, bi1, bj1 = box
        self.box = box
        self.fi, self.fj = bi0 - 1, bj0 - 1          # frame origin
        self.H = H = bj1 - bj0 + 3
        self.W = W = bi1 - bi0 + 3
        self.GOAL = W * H
        self.DL = tuple(DI[k] * H + DJ[k] for k in range(8))
        self.g: dict[int, float] = {}
        self.rhs: dict[int, float] = {}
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
        self.heap: list = []
        self.open: dict[int, tuple] = {}               # node -> its current queue entry
        self.km = 0
        self.expansions = 0
        self.start = self.local(start)
        self.si, self.sj = divmod(self.start, H)
        self.rhs[self.GOAL] = 0
        self.update(self.GOAL)
        self.compute()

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

    def global_of(self, loc: int) -> int:
        li, lj = divmod(loc, self.H)
        return node_of(li + self.fi, lj + self.fj)

    def cost_to_goal(self, s: int) -> float:
        """rhs(s): after compute(), the robot's distance to the goal over the memory."""
        return self.rhs.get(s, INF)

    # --- D* Lite --------------------------------------------------------------------------

    def h(self, s: int) -> int:
        """Octile distance from the robot: consistent on the lattice, Euclidean to the goal."""
        if s == self.GOAL:
            gi, gj = self.goal_ij
            return math.floor(AXIS * math.hypot(self.si + self.fi - gi, self.sj + self.fj - gj))
        li, lj = divmod(s, self.H)
        return octile_cost(li - self.si, lj - self.sj)

    def key(self, s: int) -> tuple[float, float, int]:
        """CalculateKey, as the queue entry (k1, k2, s)."""
        m = min(self.g.get(s, INF), self.rhs.get(s, INF))
        return (m + self.h(s) + self.km, m, s)

    def update(self, s: int) -> None:
        """UpdateVertex: s is in the queue exactly when it is inconsistent."""
        if self.g.get(s, INF) != self.rhs.get(s, INF):
            e = self.key(s)
            self.open[s] = e
            heapq.heappush(self.heap, e)
        else:
            self.open.pop(s, None)

    def best_rhs(self, s: int) -> float:
        """min over successors s' of c(s, s') + g(s')."""
        gget, pget, DL = self.g.get, self.pen.get, self.DL
        best = self.links[s] if s in self.links else INF
        for k in OPEN_DIRS[self.mask[s]]:
            t = s + DL[k]
            v = COST[k] + pget(t, 0) + gget(t, INF)
            if v < best:
                best = v
        return best

    def preds(self, u: int) -> list[tuple[int, float]]:
        """The nodes with a move into u, and its cost."""
        if u == self.GOAL:
            return [(s, c) for s, c in self.links.items() if c < INF]
        pu = self.pen.get(u, 0)
        return [(u + self.DL[k], COST[k] + pu) for k in OPEN_DIRS[self.mask[u]]]

    def compute(self) -> None:
        """ComputeShortestPath: until the robot's node is consistent and first in the queue.

        This loop is where the time goes, so keys, UpdateVertex and Pred are
        written out inline: h is the octile distance
        AXIS (di + dj) + (DIAG - 2 AXIS) min(di, dj), OPEN_DIRS[mask] lists
        the directions whose edge is not blocked, and a queue entry is the
        tuple (k1, k2, node), current exactly when ``open`` holds that very
        tuple (lazy deletion).
        """
        heap, open_, g, rhs, H = self.heap, self.open, self.g, self.rhs, self.H
        gget, rget, pget, oget = g.get, rhs.get, self.pen.get, open_.get
        mask, DL, links = self.mask, self.DL, self.links
        si, sj, km, GOAL = self.si, self.sj, self.km, self.GOAL
        hgoal = self.h(GOAL)
        s = self.start
        near = {0, *DL}                                  # s itself and its neighbours
        c2 = DIAG - 2 * AXIS
        push, pop, replace = heapq.heappush, heapq.heappop, heapq.heapreplace

        def key(u: int, m: int) -> tuple[int, int, int]:
            if u == GOAL:
                return (m + hgoal + km, m, u)
            li, lj = divmod(u, H)
            di = li - si if li > si else si - li
            dj = lj - sj if lj > sj else sj - lj
            return (m + AXIS * (di + dj) + c2 * (di if di < dj else dj) + km, m, u)

        gs, rs = gget(s, INF), rget(s, INF)
        ks = key(s, gs if gs < rs else rs)[:2]
        while heap:
            top = heap[0]
            u = top[2]
            if oget(u) is not top:
                pop(heap)                                # a stale entry
                continue
            if not (top < ks or rs > gs):                # (k1, k2, u) < (k1, k2) is strict
                break
            self.expansions += 1
            gu, ru = gget(u, INF), rget(u, INF)
            knew = key(u, gu if gu < ru else ru)
            if top < knew:                               # k_m has grown since: re-queue
                replace(heap, knew)
                open_[u] = knew
                continue
            if gu > ru:                                  # overconsistent: settle it
                pop(heap)
                del open_[u]
                g[u] = ru
                if u == GOAL:
                    preds = [(t, c) for t, c in links.items() if c < INF]
                else:
                    pu = pget(u, 0) + ru
                    preds = [(u + DL[k], COST[k] + pu) for k in OPEN_DIRS[mask[u]]]
                for p, v in preds:
                    if v < rget(p, INF):
                        rhs[p] = v
                        gp = gget(p, INF)
                        e = key(p, gp if gp < v else v)
                        open_[p] = e
                        push(heap, e)
            else:                                        # underconsistent: raise it
                g[u] = INF
                if u == GOAL:
                    preds = [(t, c) for t, c in links.items() if c < INF]
                else:
                    pu = pget(u, 0) + gu
                    preds = [(u + DL[k], COST[k] + pu) for k in OPEN_DIRS[mask[u]]]
                preds.append((u, None))
                for p, old in preds:
                    rp = rget(p, INF)
                    if rp == old:                        # p's best way led through u
                        rp = rhs[p] = self.best_rhs(p)
                    gp = gget(p, INF)
                    if gp != rp:
                        e = key(p, gp if gp < rp else rp)
                        open_[p] = e
                        push(heap, e)
                    else:
                        open_.pop(p, None)
            if u - s in near or u == GOAL:               # g(s) or rhs(s) may have moved
                gs, rs = gget(s, INF), rget(s, INF)
                ks = key(s, gs if gs < rs else rs)[:2]

    def advance(self, n: int) -> None:
        """The robot is at lattice point n: k_m grows by the heuristic distance moved."""
        self.start = self.local(n)
        old_i, old_j = self.si, self.sj
        self.si, self.sj = divmod(self.start, self.H)
        self.km += octile_cost(self.si - old_i, self.sj - old_j)

    def change(self, edges: list[int], links: list[int], suspects: dict[int, bool],
               freed: list[int] = ()) -> None:
        """The update step of D* Lite's main loop, for every edge cost that changed."""
        g, rhs, mask, pen = self.g, self.rhs, self.mask, self.pen
        for e in freed:                                  # cost down from infinity (it moved)
            n, k = e >> 2, e & 3
            a, b = self.local(n), self.local(n + DN[k])
            if a is None or b is None or not mask[a] >> k & 1:
                continue
            if self._frame_edge(a, k):
                continue                                 # the box's frame stays closed
            mask[a] &= ~(1 << k)
            mask[b] &= ~(1 << (k + 4))
            for u, v in ((a, b), (b, a)):
                c = COST[k if u == a else k + 4] + pen.get(v, 0) + g.get(v, INF)
                if c < rhs.get(u, INF):
                    rhs[u] = c
                    self.update(u)
        for e in edges:                                  # cost up to infinity
            n, k = e >> 2, e & 3
            a, b = self.local(n), self.local(n + DN[k])
            if a is None or b is None or mask[a] >> k & 1:
                continue
            mask[a] |= 1 << k
            mask[b] |= 1 << (k + 4)
            for u, v in ((a, b), (b, a)):
                if rhs.get(u, INF) == COST[k] + pen.get(v, 0) + g.get(v, INF):
                    rhs[u] = self.best_rhs(u)
                self.update(u)
        for n in links:                                  # the goal link is cut
            a = self.local(n)
            if a is None or self.links.get(a, INF) == INF:
                continue
            c_old = self.links[a]
            self.links[a] = INF
            if rhs.get(a, INF) == c_old:
                rhs[a] = self.best_rhs(a)
            self.update(a)
        for m, now in suspects.items():                  # cost into m up, or down
            new_pen = self.penalty if now else 0
            u = self.local(m)
            if u is None or pen.get(u, 0) == new_pen:
                continue
            old_pen = pen.get(u, 0)
            pen[u] = new_pen
            gu = g.get(u, INF)
            for p, c in self.preds(u):                   # c is the new cost into u
                c_old = c - new_pen + old_pen             # exact: integers
                if new_pen > old_pen:
                    if rhs.get(p, INF) == c_old + gu:
                        rhs[p] = self.best_rhs(p)
                elif c + gu < rhs.get(p, INF):
                    rhs[p] = c + gu
                self.update(p)

    def successors(self, s: int) -> list[tuple[float, int, int]]:
        """(cost to the goal through it, direction (-1: the goal link), next local node)."""
        gget, pget, DL = self.g.get, self.pen.get, self.DL
        out = []
        if s in self.links and self.links[s] < INF:
            out.append((self.links[s], -1, self.GOAL))
        for k in OPEN_DIRS[self.mask[s]]:
            t = s + DL[k]
            out.append((COST[k] + pget(t, 0) + gget(t, INF), k, t))
        return out
