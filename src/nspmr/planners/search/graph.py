"""The graph that ``dstar-lite`` and ``field-dstar`` search: the cells of the robot's memory.

The memory is an 8-connected grid of square cells, anchored so that the start is the
centre of cell (0, 0); the vertices are the cells of a finite *box* (the start, the goal
cells, every cell known blocked and both cells of every cut edge, widened by one cell)
and the goal vertex ``GOAL``, the goal point itself.  Why the box and why integer costs:
``docs/search.md`` ("D* Lite").

Encoding.  A cell (i, j) is one int, its id ``(i + OFF) * W + (j + OFF)`` (:func:`vertex`,
:func:`ij`), so that a neighbour is an addition away (``DN[k]``) and g, rhs, U and the sets
of blocked and visited cells hash ints.  Ids order like (i, j) tuples, so every sorted list,
and with it every tie in U, is in (i, j) order.  The cut edges are a bit mask of
directions per cell (``cut``); the directions a cell's known-blocked neighbours leave open
are another (``open_dirs``, kept by :meth:`CellGraph.close`).

:class:`CellGraph` gives the shared search core (:mod:`nspmr.planners.search.core`) its
graph: the one-edge definition of a cost (:meth:`~CellGraph.cost`), the successors read
from the masks (:meth:`~CellGraph.succ`, which a test checks against ``cost``), the
heuristic, and Fig. 4's update of changed edge costs (:meth:`~CellGraph.change_costs`).
The compiled twin of the same graph is :mod:`nspmr.kernels.search_graph`; both drop the
directions that leave the box with one function, :func:`nspmr.kernels.cells.box_mask`.
"""

from __future__ import annotations

from nspmr.kernels.cells import box_mask

from ..lattice import AXIS, COST, DI, DIAG, DJ
from .core import INF, IncrementalSearch

GOAL = -1            # the goal vertex: the goal point itself, not a cell

# cell ids: (i + OFF) * W + (j + OFF), for |i|, |j| < OFF
W = 1 << 32
OFF = 1 << 31
DN = tuple(DI[k] * W + DJ[k] for k in range(8))     # id offset of direction k
DIR_OF = {DN[k]: k for k in range(8)}
_FULL = 0xFF                                         # a bit mask of all 8 directions
#: _STEPS[mask]: the (id offset, cost) of the directions whose bit is set, in order
_STEPS = tuple(tuple((DN[k], COST[k]) for k in range(8) if m >> k & 1) for m in range(256))

Box = tuple[int, int, int, int]                      # i0, j0, i1, j1 (inclusive)


def vertex(i: int, j: int) -> int:
    """The id of cell (i, j)."""
    return (i + OFF) * W + (j + OFF)


def ij(s: int) -> tuple[int, int]:
    """The cell (i, j) of an id."""
    a, b = divmod(s, W)
    return a - OFF, b - OFF


class CellGraph(IncrementalSearch):
    """The search core over the robot's cells (a mixin: the planner's ``reset`` sets the state).

    State: ``box`` and ``core`` (the box before its one-cell widening), ``blocked``,
    ``open_dirs``, ``cut``, ``goal_cells`` (goal cell -> the cost of its edge to ``GOAL``)
    and ``goal_cut`` (the goal cells whose goal ray was found blocked).
    """

    s_start: int
    box: Box
    core: Box
    blocked: set[int]
    open_dirs: dict[int, int]
    cut: dict[int, int]
    goal_cells: dict[int, int]
    goal_cut: set[int]

    def neighbours(self, s: int) -> list[int]:
        """The neighbours of s, finite edge or not, in direction order (then s_goal)."""
        if s == GOAL:
            return list(self.goal_cells)
        out = [s + d for d in DN]
        if s in self.goal_cells:
            out.append(GOAL)
        return out

    def cost(self, u: int, v: int) -> float:
        """c(u, v) for neighbours u and v (integer units), from what the robot knows."""
        if v == GOAL:
            if u in self.blocked or u in self.goal_cut:
                return INF
            return self.goal_cells[u]
        if u == GOAL:
            return self.cost(v, u)
        i0, j0, i1, j1 = self.box
        ui, uj = divmod(u, W)                           # ij(u) and ij(v), inlined
        vi, vj = divmod(v, W)
        ui, uj, vi, vj = ui - OFF, uj - OFF, vi - OFF, vj - OFF
        if not (i0 <= ui <= i1 and j0 <= uj <= j1 and i0 <= vi <= i1 and j0 <= vj <= j1):
            return INF                                  # not a vertex (outside the box)
        blocked = self.blocked
        if u in blocked or v in blocked:
            return INF
        k = DIR_OF[v - u]
        if k % 2:
            # no corner cutting: a diagonal move needs both side cells free
            if u + DN[k - 1] in blocked or u + DN[(k + 1) % 8] in blocked:
                return INF
        if self.cut.get(u, 0) >> k & 1:
            return INF
        return DIAG if k % 2 else AXIS

    def succ(self, u: int) -> list[tuple[int, int]]:
        """Succ(u) = Pred(u): the (s', c(u, s')) of u's finite edges, in neighbours' order.

        The same costs as :meth:`cost`, read from u's bit mask of open directions
        (``open_dirs``, kept by :meth:`close`), less the directions that leave the box
        and the cut ones.
        """
        if u == GOAL:
            blocked, cut = self.blocked, self.goal_cut
            return [(c, w) for c, w in self.goal_cells.items()
                    if c not in blocked and c not in cut]
        m = self.open_mask(u)
        out = [(u + d, c) for d, c in _STEPS[m]] if m else []
        w = self.goal_cells.get(u)
        if w is not None and u not in self.goal_cut and u not in self.blocked:
            out.append((GOAL, w))
        return out

    def open_mask(self, u: int) -> int:
        """The bit mask of the directions k with c(u, u + DN[k]) finite (u a cell)."""
        i, j = divmod(u, W)
        m = box_mask(self.open_dirs.get(u, _FULL), i - OFF, j - OFF, *self.box)
        cut = self.cut.get(u)
        if cut:
            m &= ~cut
        return m

    def close(self, b: int) -> None:
        """Cell b is now known blocked: close its edges and the diagonals past its corners."""
        open_dirs = self.open_dirs
        open_dirs[b] = 0
        for k in range(8):
            n = b + DN[k]
            back = (k + 4) % 8                          # the direction from n to b
            m = open_dirs.get(n, _FULL) & ~(1 << back)
            if k % 2 == 0:
                # b is a side cell of n's two diagonals beside the direction back
                m &= ~(1 << (back + 1) % 8) & ~(1 << (back + 7) % 8)
            open_dirs[n] = m

    def h(self, a: int, b: int) -> int:
        """The heuristic between two vertices: :meth:`cell_h`, via the goal cells to s_goal."""
        if a == GOAL:
            a, b = b, a
        if b == GOAL:
            if a == GOAL:
                return 0
            return min(self.cell_h(a, c) + w for c, w in self.goal_cells.items())
        return self.cell_h(a, b)

    def cell_h(self, a: int, b: int) -> int:
        """The heuristic between two cells: the octile distance."""
        ai, aj = divmod(a, W)
        bi, bj = divmod(b, W)
        dx, dy = abs(ai - bi), abs(aj - bj)
        if dx < dy:
            dx, dy = dy, dx
        return AXIS * (dx - dy) + DIAG * dy

    def calculate_key(self, s: int) -> tuple:
        # the core's calculate_key with h(s_start, s) inlined for cells (the hot path)
        g, rhs = self.g.get(s, INF), self.rhs.get(s, INF)
        m = g if g < rhs else rhs
        if s == GOAL:
            return (m + self.h(self.s_start, s) + self.k_m, m)
        ai, aj = divmod(self.s_start, W)
        bi, bj = divmod(s, W)
        dx, dy = abs(ai - bi), abs(aj - bj)
        if dx < dy:
            dx, dy = dy, dx
        return (m + (AXIS * (dx - dy) + DIAG * dy) + self.k_m, m)

    # ------------------------------------------------------------ Fig. 4, changed edge costs

    def change_costs(self, cells=(), edges=(), goal_edge: int | None = None) -> None:
        """Fig. 4's scan and update of changed edge costs (k_m, then rhs of each edge's tail).

        ``cells`` are newly blocked cells, ``edges`` newly cut edges (pairs of cells), and
        ``goal_edge`` a goal cell whose goal ray was found blocked.
        """
        self.move_start()                               # k_m += h(s_last, s_start)
        # every directed edge whose cost may change, with its old cost c_old
        old: dict[tuple[int, int], float] = {}
        cost = self.cost

        def consider(u: int, v: int) -> None:
            if (u, v) not in old:
                old[(u, v)] = cost(u, v)
                old[(v, u)] = cost(v, u)

        for b in cells:
            for t in self.neighbours(b):
                consider(b, t)
            # the diagonal edges that pass b's corners (b is one of their side cells)
            e, n, w, s = b + DN[0], b + DN[2], b + DN[4], b + DN[6]
            for p, q in ((e, n), (n, w), (w, s), (s, e)):
                consider(p, q)
        for u, v in edges:
            consider(u, v)
        if goal_edge is not None:
            consider(goal_edge, GOAL)
        # the box grows with the blocked cells and both cells of every cut edge (a cut
        # edge on the ring would break the ring's freedom that the box rests on)
        grow = [ij(c) for c in (*cells, *(c for edge in edges for c in edge))]
        box = self.grow_box(grow, old) if grow else self.box
        # update the edge costs
        self.box = box
        self.blocked.update(cells)
        for b in cells:
            self.close(b)
        for u, v in edges:
            self.cut[u] = self.cut.get(u, 0) | 1 << DIR_OF[v - u]
            self.cut[v] = self.cut.get(v, 0) | 1 << DIR_OF[u - v]
            self.counts["edges_cut"] += 1
        if goal_edge is not None:
            self.goal_cut.add(goal_edge)
            self.counts["goal_edges_cut"] += 1
        g = self.g
        for (u, v), c_old in old.items():
            if c_old == INF and g.get(v, INF) == INF:
                continue        # c(u, v) cannot drop below inf, nor lower rhs(u): no change
            self.update_edge(u, v, c_old, cost(u, v))

    def grow_box(self, grow: list[tuple[int, int]], old: dict[tuple[int, int], float]) -> Box:
        """The box holding ``core`` and the cells ``grow``; sets ``core`` and records in
        ``old`` the edges of the cells entering the box that can lower an rhs.

        A cell n entering the box was no vertex: both costs of its edges were infinite,
        and so was g(n).  Of its edges, only (n, t) with g(t) finite can lower an rhs
        (Fig. 4's decreased-cost branch), and such a t lies in the old box: so only the
        entering cells next to the old box are visited, and only those edges recorded.
        """
        core = (min(self.core[0], *(c[0] for c in grow)),
                min(self.core[1], *(c[1] for c in grow)),
                max(self.core[2], *(c[0] for c in grow)),
                max(self.core[3], *(c[1] for c in grow)))
        box = (core[0] - 1, core[1] - 1, core[2] + 1, core[3] + 1)
        i0, j0, i1, j1 = self.box
        near = (max(box[0], i0 - 1), max(box[1], j0 - 1),
                min(box[2], i1 + 1), min(box[3], j1 + 1))
        g = self.g
        for n in self.entering(self.box, near):
            for t in self.neighbours(n):
                if (n, t) not in old and g.get(t, INF) != INF:
                    ti, tj = ij(t)
                    if i0 <= ti <= i1 and j0 <= tj <= j1:
                        old[(n, t)] = INF
        self.core = core
        return box

    @staticmethod
    def entering(old: Box, new: Box) -> list[int]:
        """The cells of box ``new`` that are not in box ``old``."""
        out: list[int] = []
        for j in range(new[1], new[3] + 1):
            if old[1] <= j <= old[3]:
                out.extend(vertex(i, j) for i in range(new[0], old[0]))
                out.extend(vertex(i, j) for i in range(old[2] + 1, new[2] + 1))
            else:
                out.extend(vertex(i, j) for i in range(new[0], new[2] + 1))
        return out
