"""The compiled search core's state for the planners that use it (Python glue, no numba).

:mod:`nspmr.kernels.search` and :mod:`nspmr.kernels.search_steps` hold the kernels; this
module holds their arrays and translates the planners' ids to the kernels' node indices
(see :mod:`nspmr.kernels.search` for the encoding).  :func:`compiled` is the one switch:
the planners use the compiled core unless ``NSPMR_REFERENCE=1`` selects the readable one
(:mod:`nspmr.planners.search.core`), the reference.  The kernels are imported on first use, so
that importing a planner never loads numba.
"""

from __future__ import annotations

import numpy as np

from nspmr import kernels


def compiled() -> bool:
    """Whether a planner starting now uses the compiled core (not ``NSPMR_REFERENCE=1``)."""
    return kernels.wanted()


def _k():
    return kernels.load("search"), kernels.load("search_steps")


def _field():
    return kernels.load("search_field")


def _ks():
    return kernels.load("search")


def _kg():
    """The graphs' layout: the slots of ``sc`` and the rows of ``cel`` and ``gra``."""
    return kernels.load("search_graph")


def _kl():
    return kernels.load("search_lattice")


_warm = False


def warm_up() -> None:
    """Load (or compile, the first time on a machine) every kernel of the grid planners.

    Called by ``reset``, which the simulator does not count as planning time, so that no
    run's planning time holds numba's loading: a tiny search with one blocked cell, one cut
    edge and one goal edge, through every kernel with the types the planners pass.
    """
    global _warm
    if _warm:
        return
    _warm = True
    from types import SimpleNamespace
    def vertex(i, j):
        return i * 1000 + j

    def ij(s):
        return divmod(s, 1000)

    for field in (False, True):
        t = GridTwin(field, (0, 0, 2, 0), {vertex(2, 0): 1_000_000}, (2.0, 0.0), 0.45e6,
                     (0, 0), ij, vertex)
        angles = np.linspace(0.0, 2 * np.pi, 8, endpoint=False)
        obs = SimpleNamespace(position=(0.0, 0.0), ranges=np.full(8, 0.7), max_range=1.0)
        t.set_start(vertex(0, 0))
        t.visit(vertex(0, 0))
        t.compute()
        t.sense(0, 0, obs, np.cos(angles), np.sin(angles), (0.0, 0.0), 1.0, True)
        t.learn([(0, 1)], [(vertex(0, 0), vertex(1, 0))], True)
        t.learn([], [(vertex(0, 0), vertex(0, 1))])
        t.learn([(0, 40)])                              # the region grows (remap)
        t.choose()
        t.settle(vertex(0, 0))
        t.next_point(vertex(0, 0), (0.0, 0.0), True)
        t.next_point(vertex(0, 0), (0.0, 0.5), False)
    mem = SimpleNamespace(blocked={(3 << 20) * 4: 0.0}, suspect={(4 << 20) + 1})
    s = LatticeTwin(mem, (-2, -2, 6, 2), {(5 << 20): 0.5, (6 << 20): float("inf")}, (5.0, 0.0),
                    0, 1_000_000, True)
    s.advance(1 << 20)
    s.change([((1 << 20) + 1) * 4 + 0], [5 << 20], {(4 << 20) + 1: False}, [(3 << 20) * 4])
    s.compute()
    s.best_step(s.start, 0.5, True, None)
    s.best_step(s.start, 0.5, False, 3)
    s.cost_to_goal(s.start)
    rng = np.full(16, 0.3)
    LatticeTwin.off_lattice(rng, np.cos(rng), np.sin(rng), 2, 1.0, 0.1, 0, 0)
    _ = s.start in s.open


class GridTwin:
    """dstar-lite's (and field-dstar's) search state in the compiled core's arrays.

    ``ij`` maps the planner's cell id to (i, j) and ``vertex`` back; ``goal_cells`` is the
    planner's dict cell id -> the goal edge's cost, in its order; ``core`` the box core.
    """

    def __init__(self, field: bool, core, goal_cells: dict, goal_xy, h_scale: float,
                 start_ij, ij, vertex) -> None:
        ks, kg = _ks(), _kg()
        self.ij, self.vertex = ij, vertex
        sc = self.sc = np.zeros(kg.NSLOTS, dtype=np.int64)
        sc[kg.KIND] = kg.FIELD if field else kg.DSTAR
        sc[kg.CI0], sc[kg.CJ0], sc[kg.CI1], sc[kg.CJ1] = core
        sc[kg.BI0], sc[kg.BJ0] = core[0] - 1, core[1] - 1
        sc[kg.BI1], sc[kg.BJ1] = core[2] + 1, core[3] + 1
        cells = [ij(c) for c in goal_cells]
        self.gc = np.array([[c[0] for c in cells], [c[1] for c in cells],
                            list(goal_cells.values())], dtype=np.int64).reshape(3, -1)
        self.fp = np.array([goal_xy[0], goal_xy[1], h_scale])
        box = tuple(int(v) for v in sc[kg.BI0:kg.BJ1 + 1])
        ri0, rj0, rw, rh = self._region(box)
        sc[kg.RI0], sc[kg.RJ0], sc[kg.RW], sc[kg.RH] = ri0, rj0, rw, rh
        n = rw * rh
        self.cel = np.empty((5, n + 1), dtype=np.int64)
        self.cel[kg.G:kg.RHS + 1] = kg.INF
        self.cel[kg.K1:kg.K2 + 1] = 0
        self.cel[kg.OSEQ] = -1
        self.gra = np.zeros((6, n + 1), dtype=np.int64)
        self.gra[kg.OPEN] = 0xFF
        self.gra[kg.GOALW] = -1
        for (i, j), w in zip(cells, goal_cells.values()):
            self.gra[kg.GOALW, self.local(i, j)] = w
        self.hp = np.empty((4, 64), dtype=np.int64)
        sc[kg.START] = self.local(*start_ij)
        self.hp = ks.initialize(sc, self.cel, self.gc, self.fp, self.hp)

    @staticmethod
    def _region(box):
        """A region holding the box, widened by a margin (at least 2) that grows with it."""
        i0, j0, i1, j1 = box
        m = max(8, (i1 - i0) // 2, (j1 - j0) // 2)
        return i0 - m, j0 - m, i1 - i0 + 1 + 2 * m, j1 - j0 + 1 + 2 * m

    def local(self, i: int, j: int) -> int:
        sc, kg = self.sc, _kg()
        return (i - int(sc[kg.RI0])) * int(sc[kg.RH]) + j - int(sc[kg.RJ0])

    def of(self, s: int) -> int:
        """The node of a planner's cell id."""
        return self.local(*self.ij(s))

    # ------------------------------------------------------------ the planner's queries

    def set_start(self, s: int) -> None:
        self.sc[_kg().START] = self.of(s)

    def visit(self, s: int) -> None:
        self.gra[_kg().FLAGS, self.of(s)] |= _kg().VISITED

    def rhs(self, s: int):
        v = int(self.cel[_kg().RHS, self.of(s)])
        return float("inf") if v == _kg().INF else v

    def g_rhs_start(self):
        u = int(self.sc[_kg().START])
        return int(self.cel[_kg().G, u]), int(self.cel[_kg().RHS, u])

    def count(self, slot: str) -> int:
        return int(self.sc[getattr(_kg(), slot)])

    # ------------------------------------------------------------ the steps

    def sense(self, i: int, j: int, obs, cosa, sina, origin, size, first: bool):
        """The step's prologue in one call (:func:`~nspmr.kernels.search_steps.sense`):
        (rhs(s_start) is infinite, dstar-lite's choice of direction)."""
        _, st = _k()
        ox = (obs.position[0] - origin[0]) / size + 0.5
        oy = (obs.position[1] - origin[1]) / size + 0.5
        self.cel, self.gra, self.hp, unreachable, k = st.sense(
            self.sc, self.cel, self.gra, self.gc, self.fp, self.hp, i, j, obs.ranges.copy(),
            float(obs.max_range), cosa, sina, ox, oy, size, first)
        return unreachable, int(k)

    def learn(self, cells_ij, edges=(), goal_edge=False) -> None:
        """``learn``: the changed costs (cells as (i, j), edges as pairs of cell ids, the
        robot's own goal edge when ``goal_edge``) and the search."""
        _, st = _k()
        eij = np.array([(*self.ij(u), *self.ij(v)) for u, v in edges],
                       dtype=np.int64).reshape(-1, 4)
        cij = np.asarray(cells_ij, dtype=np.int64).reshape(-1, 2)
        self.cel, self.gra, self.hp = st.learn_ij(self.sc, self.cel, self.gra, self.gc,
                                                  self.fp, self.hp, cij, eij, goal_edge)

    def compute(self) -> None:
        ks, _ = _k()
        self.hp = ks.compute_shortest_path(self.sc, self.cel, self.gra, self.gc, self.fp,
                                           self.hp)

    def choose(self) -> int:
        _, st = _k()
        return int(st.choose(self.sc, self.cel, self.gra, self.fp))

    def settle(self, here: int) -> None:
        """Field D*'s ``settle([])`` from the robot's node ``here``."""
        self.hp = _field().settle(self.sc, self.cel, self.gra, self.gc, self.fp, self.hp,
                                  np.empty(0, dtype=np.int64), self.of(here))

    def next_point(self, here: int, p, at_node: bool):
        """Field D*'s ``next_point``: the next point in cell units, or None."""
        found, x, y, self.hp = _field().next_point(self.sc, self.cel, self.gra, self.gc,
                                                   self.fp, self.hp, self.of(here),
                                                   float(p[0]), float(p[1]), at_node)
        return (x, y) if found else None


class _Open:
    """``u in open``: whether node u is in U (``Search.open``'s one use by the planner)."""

    def __init__(self, twin) -> None:
        self.twin = twin

    def __contains__(self, u) -> bool:
        return bool(self.twin.cel[4, u] >= 0)                 # OSEQ


class LatticeTwin:
    """nspmr-m's :class:`~nspmr.planners.nspmr_m.search.Search` on the compiled core: the
    same constructor and the same methods the planner calls."""

    def __init__(self, memory, box, links: dict, goal_ij, start: int, penalty: int,
                 side: bool = False) -> None:
        import math
        kg, kl = _kg(), _kl()
        bi0, bj0, bi1, bj1 = box
        self.box = box
        self.fi, self.fj = bi0 - 1, bj0 - 1
        self.H = H = bj1 - bj0 + 3
        self.W = W = bi1 - bi0 + 3
        self.GOAL = n = W * H
        self.penalty = penalty
        sc = self.sc = np.zeros(kg.NSLOTS, dtype=np.int64)
        sc[kg.KIND] = kg.LATTICE
        sc[kg.SIDE] = bool(side)
        sc[kg.RI0], sc[kg.RJ0], sc[kg.RW], sc[kg.RH] = self.fi, self.fj, W, H
        self.cel = np.empty((5, n + 1), dtype=np.int64)
        self.cel[kg.G:kg.RHS + 1] = kg.INF
        self.cel[kg.K1:kg.K2 + 1] = 0
        self.cel[kg.OSEQ] = -1
        self.gra = np.zeros((6, n + 1), dtype=np.int64)
        self.gra[kg.GOALW] = -1
        order = []
        inf = float("inf")
        for node, c in links.items():
            loc = self.local(node)
            if loc is not None:
                order.append(loc)
                self.gra[kg.GOALW, loc] = kg.INF if c == inf else math.ceil(AXIS_ * c)
        self.gc = np.array([order, order, order], dtype=np.int64).reshape(3, -1)
        self.fp = np.array([float(goal_ij[0]), float(goal_ij[1]), 0.0])
        self.hp = np.empty((4, 64), dtype=np.int64)
        sc[kg.START] = self.local(start)
        blocked = np.fromiter(memory.blocked, dtype=np.int64, count=len(memory.blocked))
        suspects = np.fromiter(memory.suspect, dtype=np.int64, count=len(memory.suspect))
        self.hp = kl.lattice_setup(sc, self.cel, self.gra, self.gc, self.fp, self.hp,
                                   blocked, suspects, int(penalty))
        self.open = _Open(self)

    def local(self, n: int):
        i = (n + (1 << 19)) >> 20
        li, lj = i - self.fi, n - (i << 20) - self.fj
        if 1 <= li <= self.W - 2 and 1 <= lj <= self.H - 2:
            return li * self.H + lj
        return None

    def global_of(self, loc: int) -> int:
        li, lj = divmod(loc, self.H)
        return ((li + self.fi) << 20) + lj + self.fj

    @property
    def start(self) -> int:
        return int(self.sc[_kg().START])

    @property
    def expansions(self) -> int:
        return int(self.sc[_kg().EXPANDED])

    def cost_to_goal(self, s: int):
        v = int(self.cel[_kg().RHS, s])
        return float("inf") if v == _kg().INF else v

    def compute(self) -> None:
        self.hp = _ks().compute_shortest_path(self.sc, self.cel, self.gra, self.gc,
                                                self.fp, self.hp)

    def advance(self, n: int) -> None:
        self.sc[_kg().START] = self.local(n)

    def change(self, edges, links, suspects: dict, freed=()) -> None:
        if not (edges or links or suspects or freed):
            return
        def arr(xs):
            return np.fromiter(xs, dtype=np.int64, count=len(xs))

        self.hp = _kl().lattice_change(
            self.sc, self.cel, self.gra, self.gc, self.fp, self.hp, arr(edges), arr(links),
            arr(list(suspects)), np.fromiter(suspects.values(), dtype=np.bool_,
                                             count=len(suspects)),
            arr(freed), int(self.penalty))

    @staticmethod
    def off_lattice(ranges, cosv, sinv, every, max_range, pitch, i, j) -> list:
        """``NSPMRM.off_lattice_hits``' obstacle cells, in ray order (memory nodes)."""
        kl = kernels.load("search_lattice")
        return kl.off_lattice_points(ranges.copy(), cosv, sinv, every, float(max_range),
                                     float(pitch), i, j).tolist()

    def best_step(self, here: int, theta_d: float, by_distance: bool, exclude):
        """``NSPMRM.best_step``: (k, t, cost) or None."""
        found, k, t, cost = _kl().best_step(self.sc, self.cel, self.gra, self.fp, here,
                                              float(theta_d), by_distance, exclude is not None,
                                              0 if exclude is None else int(exclude))
        return (int(k), int(t), int(cost)) if found else None


AXIS_ = 1_000_000
