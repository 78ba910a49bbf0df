"""One incremental search core: D* Lite's procedures, with the paper's names.

Source: S. Koenig and M. Likhachev, "D* Lite", Proc. AAAI 2002, 476-483, Fig. 4 (the
optimised version).  The names are the paper's:

* ``g(s)``: the goal distance estimate; ``rhs(s)``: the one-step lookahead,
  rhs(s) = min over s' in Succ(s) of c(s, s') + g(s'), rhs(s_goal) = 0;
* ``U``: the priority queue of the locally inconsistent vertices (g != rhs);
* ``k_m``: the key modifier, grown by h(s_last, s_start) whenever the robot has
  moved and edge costs changed;
* :meth:`IncrementalSearch.calculate_key`, :meth:`~IncrementalSearch.initialize`,
  :meth:`~IncrementalSearch.update_vertex`,
  :meth:`~IncrementalSearch.compute_shortest_path`; the body of Fig. 4's loop over
  changed edges is :meth:`~IncrementalSearch.update_edge`, the k_m update is
  :meth:`~IncrementalSearch.move_start`.

The search runs backwards, from s_goal to s_start, over a graph that a subclass describes
with two methods:

* ``succ(u)``: the list of (s', c(u, s')) for the successors s' of u whose edge cost is
  finite, in a fixed order.  The graph is undirected with symmetric costs, so Succ = Pred
  and the same list serves both.  (An edge of infinite cost changes nothing in Fig. 4:
  c + g is infinite, so it can neither lower an rhs nor be the one an rhs leant on.)
* ``h(a, b)``: a heuristic that is forward-backward consistent (h(a, a) = 0 and
  h(a, c) <= h(a, b) + h(b, c)), and never above the cost of a path.

Costs and keys should be exact (integers): the core compares keys with ``<`` and ``==``.

Data layout.  ``g`` and ``rhs`` are dicts (a missing vertex has g = rhs = inf), so that
the graph may be unbounded and only the vertices the search touched take memory.  ``U``
is a binary heap with lazy deletion: ``open`` maps each vertex of U to its current key; a
heap entry whose key is not the current one is stale and skipped when it reaches the top,
and the heap is rebuilt once stale entries outnumber live ones four to one.  Ties between
equal keys go to the older entry (a counter).  The planners that use the core give their
vertices as ints (a cell id), which hash and compare faster than tuples.

Subclasses whose rhs is not a sum c + g over single edges (Field D*'s interpolated corner
costs) override :meth:`~IncrementalSearch.min_successor` (the full one-step lookahead) and
the two expansion steps :meth:`~IncrementalSearch.relax_predecessors` and
:meth:`~IncrementalSearch.repair_predecessors`.
"""

from __future__ import annotations

import heapq
import itertools
import math
from typing import Any

INF = math.inf


class IncrementalSearch:
    """D* Lite's Fig. 4 (optimised version) over the graph given by ``succ`` and ``h``.

    A mixin: the class using it sets ``s_start`` before :meth:`initialize` and defines
    ``succ(u)`` and ``h(a, b)``.  ``counts`` gathers "replans", "cells_expanded" and
    "key_updates".
    """

    # the vertices are the subclass's (any hashable; the grid planners use int ids)
    s_start: Any = None
    s_goal: Any = None

    # ------------------------------------------------------------ the graph (subclass)

    def succ(self, u) -> list:                               # pragma: no cover - abstract
        raise NotImplementedError

    def h(self, a, b):                                       # pragma: no cover - abstract
        raise NotImplementedError

    # ------------------------------------------------------------ Fig. 4, procedures

    def calculate_key(self, s) -> tuple:
        """[min(g(s), rhs(s)) + h(s_start, s) + k_m; min(g(s), rhs(s))]."""
        m = min(self.g.get(s, INF), self.rhs.get(s, INF))
        return (m + self.h(self.s_start, s) + self.k_m, m)

    def initialize(self, s_goal) -> None:
        """U = empty; k_m = 0; g = rhs = inf everywhere; rhs(s_goal) = 0; s_goal into U."""
        self.s_goal = s_goal
        self.s_last = self.s_start
        self.open: dict = {}                 # U: vertex -> its current key
        self.heap: list = []                 # (k1, k2, tie, vertex), lazily deleted
        self._tie = itertools.count()
        self.k_m = 0
        self.g: dict = {}
        self.rhs: dict = {s_goal: 0}
        self.counts = {"replans": 0, "cells_expanded": 0, "key_updates": 0}
        self.u_insert(s_goal, (self.h(self.s_start, s_goal), 0))

    # the priority queue U: insert and update are one operation on a lazy heap
    def u_insert(self, s, key: tuple) -> None:
        """U.Insert(s, key) or U.Update(s, key)."""
        self.open[s] = key
        heapq.heappush(self.heap, (key[0], key[1], next(self._tie), s))
        if len(self.heap) > 4 * len(self.open) + 1024:
            # drop the stale entries once they outnumber the live ones
            self.heap = [(k[0], k[1], next(self._tie), v) for v, k in self.open.items()]
            heapq.heapify(self.heap)

    def u_remove(self, s) -> None:
        """U.Remove(s): the heap entry goes stale."""
        del self.open[s]

    def u_top(self):
        """(U.Top(), U.TopKey()); (None, [inf; inf]) when U is empty."""
        heap, live = self.heap, self.open
        while heap:
            k1, k2, _, s = heap[0]
            key = live.get(s)
            if key is not None and key[0] == k1 and key[1] == k2:
                return s, (k1, k2)
            heapq.heappop(heap)
        return None, (INF, INF)

    def update_vertex(self, u) -> None:
        """Insert, update or remove u in U according to whether g(u) != rhs(u).

        Called only where g(u) or rhs(u) changed: elsewhere it changes nothing, because
        s_start and k_m are fixed during a search and a stale key left in U is caught by
        the k_old < k_new test of compute_shortest_path.
        """
        g_u, rhs_u = self.g.get(u, INF), self.rhs.get(u, INF)
        if g_u != rhs_u:
            key = self.calculate_key(u)
            if self.open.get(u) != key:
                self.u_insert(u, key)                   # U.Update or U.Insert
        elif u in self.open:
            self.u_remove(u)

    def min_successor(self, s):
        """min over s' in Succ(s) of c(s, s') + g(s'): rhs(s) from scratch."""
        g = self.g
        return min((c + g.get(t, INF) for t, c in self.succ(s)), default=INF)

    def relax_predecessors(self, u) -> None:
        """u became consistent with g(u) = rhs(u): for s in Pred(u),
        rhs(s) = min(rhs(s), c(s, u) + g(u))."""
        rhs, g_u, s_goal = self.rhs, self.g[u], self.s_goal
        for s, c in self.succ(u):
            if s != s_goal:
                via = c + g_u
                if via < rhs.get(s, INF):
                    rhs[s] = via
                    self.update_vertex(s)

    def repair_predecessors(self, u, g_old) -> None:
        """g(u) went up from g_old to inf: for s in Pred(u) whose rhs(s) leant on u,
        rhs(s) = min over s' in Succ(s) of c(s, s') + g(s')."""
        rhs, s_goal = self.rhs, self.s_goal
        for s, c in self.succ(u):
            rhs_s = rhs.get(s, INF)
            # (an infinite rhs(s) cannot have leant on u: skipped)
            if s != s_goal and rhs_s != INF and rhs_s == c + g_old:
                rhs[s] = self.min_successor(s)
                self.update_vertex(s)

    def compute_shortest_path(self) -> None:
        """Expand the vertex with the smallest key until s_start is locally consistent and
        its key is not above U's top key."""
        self.counts["replans"] += 1
        g, rhs, counts = self.g, self.rhs, self.counts
        start = self.s_start
        while True:
            u, k_old = self.u_top()
            if not (k_old < self.calculate_key(start)
                    or rhs.get(start, INF) > g.get(start, INF)):
                break
            if u is None:
                break                                   # U is empty: nothing left to expand
            k_new = self.calculate_key(u)
            if k_old < k_new:
                self.u_insert(u, k_new)                 # the key was stale (k_m grew)
                counts["key_updates"] += 1
            elif g.get(u, INF) > rhs.get(u, INF):
                # over-consistent: u's goal distance is now known
                g[u] = rhs[u]
                self.u_remove(u)
                counts["cells_expanded"] += 1
                self.relax_predecessors(u)
            else:
                # under-consistent: u's goal distance went up; re-derive what leant on it
                g_old = g.get(u, INF)
                g[u] = INF
                counts["cells_expanded"] += 1
                self.repair_predecessors(u, g_old)
                # s = u itself: rhs(u) does not depend on g(u) (no self-loops)
                self.update_vertex(u)

    # ------------------------------------------------------------ Fig. 4, main loop

    def move_start(self) -> None:
        """Edge costs changed after the robot moved: k_m = k_m + h(s_last, s_start);
        s_last = s_start."""
        self.k_m += self.h(self.s_last, self.s_start)
        self.s_last = self.s_start

    def update_edge(self, u, v, c_old, c_new) -> None:
        """The directed edge (u, v) changed its cost from c_old to c_new: update rhs(u)."""
        if c_new == c_old or u == self.s_goal:
            return                                      # rhs(s_goal) stays 0
        rhs, g = self.rhs, self.g
        rhs_u = rhs.get(u, INF)
        if c_old > c_new:
            # a decreased cost: rhs(u) = min(rhs(u), c(u, v) + g(v))
            if c_new + g.get(v, INF) < rhs_u:
                rhs[u] = c_new + g.get(v, INF)
                self.update_vertex(u)
        elif rhs_u != INF and rhs_u == c_old + g.get(v, INF):
            # an increased cost that rhs(u) leant on: recompute rhs(u) from u's successors
            # (an infinite rhs(u) cannot change by an increase: skipped)
            rhs[u] = self.min_successor(u)
            self.update_vertex(u)
