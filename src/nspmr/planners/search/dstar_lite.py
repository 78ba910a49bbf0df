"""D* Lite (Koenig & Likhachev), the optimised version, on the robot's own grid.

Source: S. Koenig and M. Likhachev, "D* Lite", Proc. AAAI 2002, 476-483,
Fig. 4 (the optimised version); and S. Koenig and M. Likhachev, "Fast
replanning for navigation in unknown terrain", IEEE Transactions on Robotics
21(3) (2005) 354-363.

D* Lite searches backwards, from the goal vertex s_goal to the robot's vertex
s_start, and keeps for every vertex s a goal distance estimate g(s) and a
one-step lookahead rhs(s) = min over s' in Succ(s) of c(s, s') + g(s')
(rhs(s_goal) = 0).  The names of Fig. 4 are the names of this module:

* ``calculate_key(s)``: [min(g, rhs) + h(s_start, s) + k_m; min(g, rhs)];
* ``initialize()``: U empty, k_m = 0, g = rhs = inf, rhs(s_goal) = 0, s_goal
  into U with key [h(s_start, s_goal); 0];
* ``update_vertex(u)``: insert, update or remove u in U according to whether
  g(u) != rhs(u);
* ``compute_shortest_path()``: expand the vertex with the smallest key until
  s_start is locally consistent and its key is not above U's top key; an
  over-consistent vertex gets g = rhs, an under-consistent one g = inf;
* the main loop (``act``): move s_start to the successor minimising
  c(s_start, s') + g(s'), scan for changed edge costs, and if any changed add
  h(s_last, s_start) to k_m, set s_last = s_start, update the rhs of the tail
  of each changed edge, and call compute_shortest_path again.

The procedures of Fig. 4 are the shared search core's
(:mod:`nspmr.planners.search.core`: g, rhs, U as a heap with lazy deletion, k_m);
this module describes the graph (``succ``, ``h``), scans the rays for changed
edge costs and runs the main loop.

Data layout (0.2; the trajectories are 0.1's, step for step).  A cell (i, j)
is one int, its *id* ``(i + OFF) * W + (j + OFF)`` (``vertex``/``ij``), so that
neighbours are an addition away and g, rhs, U and the sets of blocked and
visited cells hash ints, not tuples; the goal vertex is ``GOAL`` = -1.  The cut
edges are a bit mask of directions per cell.  ``succ(u)`` lists u's finite
edges at once from a bit mask of open directions per cell (``open_dirs``,
updated by ``close`` when a cell is found blocked), where 0.1 called
``cost(u, v)`` once per neighbour, re-deriving side cells from the blocked set;
``cost`` stays as the one-edge definition that ``learn`` and ``choose`` use, and
a test checks that the two agree.  The cells entering the box had infinite
edge costs: only their edges that can lower an rhs are recorded (``learn``).  Ids order like (i, j) tuples, so every sorted
list, and with it every tie in U, is in 0.1's order.

What makes it ours (the source assumes a grid robot that sees its 8
neighbours; ours has range rays only):

* The graph.  The planner's memory is an 8-connected grid of square cells of
  side ``cell`` (default: the robot's lattice pitch step / 2), anchored so
  that the start is the centre of cell (0, 0).  Moves go from centre to
  centre and cost 1 (axis) or sqrt 2 (diagonal) cells; a diagonal move needs
  both side cells free (no corner cutting).  The heuristic h is the octile
  distance, which is a metric and never above the cost of a path, so it is
  forward-backward consistent as the source requires.
* Exact costs.  Decision: costs are integers, in millionths of a cell (an
  axis move costs 1,000,000 and a diagonal one 1,414,214).  With float
  costs, sums of 1 and sqrt 2 taken in different orders differ in their last
  bit; a key that should tie with k(s_start) then lands just above it, and
  the search stops with an under-consistent vertex on the robot's path (we
  saw the robot shuttle between two cells for ever).  Integers make every
  comparison of Fig. 4 exact.  The octile heuristic in the same units is
  still a norm, so it stays consistent; it is reported in metres.
* A finite graph.  With the freespace assumption the unknown plane is
  unbounded, and a search from the goal would never end when the robot's
  known surroundings are closed (the robot walled in, the goal outside).
  Decision: the vertices are the cells of the smallest box that holds the
  start, the goal cells, every cell known blocked and both cells of every
  edge found cut, widened by one cell.
  No shortest path of the unbounded grid needs to leave that box: clamping a
  path into it never lengthens it, and every cell that clamping creates lies
  on the box's outer ring, which holds no blocked cell and no cut edge (a
  clamped diagonal move is an unclamped one, so its side cells are
  unchanged).  The answers are therefore those of the unbounded grid.
  (Until 0.1.0 the cut edges did not widen the box: with 8 rays, a cut edge
  on the ring sealed a door and gave a false ``unreachable``; see
  ``tests/planners/test_dstar_lite.py``.)  When new knowledge widens the box, the edges of the
  cells entering it go from infinite to finite cost: that is the branch of
  Fig. 4 for decreased costs (c_old > c(u, v)).
* Freespace assumption.  Every cell is free until the robot's own rays show
  otherwise; the planner never sees the world.
* Blocked cells (the scan for changed edge costs).  A ray reading below the
  maximum range marks the cell containing its hit point, nudged 1e-6 cells
  along the ray, so that a hit on a face marks the cell behind the face.
  Decisions: (a) a hit exactly on a cell vertex (within 1e-6 cells) marks
  nothing, because any of the three cells beyond the vertex may be the one
  touched: from a cell centre the diagonal rays run through vertices, and
  marking the cell beyond would close an L-shaped corridor that is open.
  The other rays of the ring see those cells' faces.  (b) A cell the robot
  has stood in is never marked: its centre is known free, and a hit inside
  it (an obstacle within half a cell of a centre) would otherwise make
  the robot's own cost infinite.  Cells are never cleared again (no
  clearing by free rays: with the freespace assumption it changes nothing
  in a static world), so costs only increase, except where the box grows.
* Every move is collision-free by construction.  The 8 move directions are
  rays of the ring (a multiple of 8 rays, default 72), and a move is made
  only when its ray reads longer than the move.  Decision: when it does not,
  the *edge* between the two cells is cut (its cost becomes infinite in both
  directions), not the neighbour cell: the obstacle that stops the ray may
  lie in the robot's own cell or touch a side cell's corner, and blocking a
  free neighbour could make a reachable goal look unreachable.  An edge cost
  change is exactly what Fig. 4 reacts to; the robot replans and chooses
  again (at most 8 times, one per direction, in one step).
* The goal.  The goal point is usually off the grid of centres.  Decision:
  s_goal is a vertex of its own at the goal point, linked to every cell
  whose centre lies within one diagonal step (cell * sqrt 2) of it.  That
  last edge costs the octile length from the centre to the goal, so that h
  stays consistent, and is travelled straight along the goal ray.  When the
  robot stands in such a cell and the goal ray reads longer than the
  distance, it moves onto the goal: from there that edge is always a
  cheapest successor, because every cost is at least the octile
  length.  When the goal ray is blocked, that goal edge is cut.
* Unreachable.  When rhs(s_start) is infinite after compute_shortest_path, no
  path runs through cells not known to be blocked, and the answer is
  ``unreachable``, the source's "there is no known path".  The optimised
  version may leave s_start over-consistent, so its goal distance is in rhs,
  not g.
* Ties among successors of equal c + g go to the one whose centre is
  nearest the goal, then to the lowest direction index.
* UpdateVertex(s) is called only where g(s) or rhs(s) changed: elsewhere it
  changes nothing, because s_start and k_m are fixed during a search and a
  stale key left in U is caught by the k_old < k_new test.
* Termination.  Each search ends, because the graph is finite.  Between two
  changes of knowledge the robot follows a fixed shortest path, and its cost
  falls with every move, so it cannot loop.  Every change marks a new cell
  or cuts a new edge near an obstacle, and a world with finitely many
  obstacles has finitely many of those.  The run therefore always ends with
  ``reached`` or ``unreachable``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nspmr.core.errors import OptionError, PlannerError
from nspmr.core.limits import MAX_CELLS
from nspmr.core.observation import Observation, Point, SensorConfig
from nspmr.planners.options import option

from ..base import Action, Planner
from ..lattice import AXIS, COST, DI, DIAG, DJ, LENGTH, SQRT2, octile_cost
from .core import INF, IncrementalSearch
from .twin import GridTwin, compiled, warm_up

__all__ = ["DStarLite", "AXIS", "DIAG", "GOAL", "INF", "vertex", "ij"]

GOAL = -1            # the goal vertex: the goal point itself, not a cell
_NUDGE = 1e-6        # cells: a hit point is pushed this far along its ray
_VERTEX_TOL = 1e-6   # cells: a hit this near a cell vertex marks nothing
_EPS = 1e-9          # metres, for ray readings and distances

# cell ids: (i + OFF) * W + (j + OFF), for |i|, |j| < OFF
W = 1 << 32
OFF = 1 << 31
DN = tuple(DI[k] * W + DJ[k] for k in range(8))     # id offset of direction k
DIR_OF = {DN[k]: k for k in range(8)}
_FULL = 0xFF                                         # a bit mask of all 8 directions
#: _STEPS[mask]: the (id offset, cost) of the directions whose bit is set, in order
_STEPS = tuple(tuple((DN[k], COST[k]) for k in range(8) if m >> k & 1) for m in range(256))
# the directions that leave the box through its east, west, north and south sides
_EAST = 1 << 7 | 1 << 0 | 1 << 1
_WEST = 1 << 3 | 1 << 4 | 1 << 5
_NORTH = 1 << 1 | 1 << 2 | 1 << 3
_SOUTH = 1 << 5 | 1 << 6 | 1 << 7


def vertex(i: int, j: int) -> int:
    """The id of cell (i, j)."""
    return (i + OFF) * W + (j + OFF)


def ij(s: int) -> tuple[int, int]:
    """The cell (i, j) of an id."""
    a, b = divmod(s, W)
    return a - OFF, b - OFF


@dataclass
class DStarLite(IncrementalSearch, Planner):
    """D* Lite on a grid built from the robot's own range readings; see the module docstring."""

    name = "dstar-lite"
    #: the compiled core's graph: dstar-lite's (False) or field-dstar's (True), and h's scale
    field_graph = False
    h_scale = 0.0
    reference = ("Koenig & Likhachev, D* Lite, AAAI 2002 (Fig. 4, optimised version); "
                 "IEEE T-RO 21(3) 2005")

    cell: float | None = option(None, kind="float", low=0.0, low_open=True,
                                doc="side of a grid cell (m); None: the lattice pitch step / 2")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.rays is not None and self.rays % 8:
            self.refuse("rays", f"needs a multiple of 8 rays (its 8 move directions are "
                        f"rays), got {self.rays}")
        self.size = float(self.cell) if self.cell is not None else self.step / 2.0

    def sensor(self) -> SensorConfig:
        # never shorter than a diagonal move, so that every move is checked by its own ray
        reach = self.size * SQRT2 * (1.0 + 1e-6) + 1e-8
        return SensorConfig(rays=self.rays or 72, range=max(float(self.sensor_range), reach))

    # ------------------------------------------------------------ the grid

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        self.origin = (float(start[0]), float(start[1]))
        self.goal = (float(goal[0]), float(goal[1]))
        # the goal point in cell units (cell (i, j) has its centre at (i, j))
        self.goal_xy = ((self.goal[0] - self.origin[0]) / self.size,
                        (self.goal[1] - self.origin[1]) / self.size)
        gx, gy = self.goal_xy
        # the cells linked to s_goal, with the octile cost of their last edge
        self.goal_cells: dict[int, int] = {}
        for i in range(math.floor(gx) - 1, math.ceil(gx) + 2):
            for j in range(math.floor(gy) - 1, math.ceil(gy) + 2):
                if math.hypot(i - gx, j - gy) <= SQRT2 + _EPS:
                    self.goal_cells[vertex(i, j)] = max(1, round(self.goal_edge_cost(i - gx,
                                                                             j - gy)))
        self.blocked: set[int] = set()                 # cells known blocked
        # cell -> bit mask of the directions its known-blocked neighbours leave open
        # (absent: all 8 open)
        self.open_dirs: dict[int, int] = {}
        # the graph's vertices: the cells of the box round the start, the goal cells and
        # every blocked cell, widened by one cell (see the module docstring)
        cells = [(0, 0), *map(ij, self.goal_cells)]
        self.core = (min(c[0] for c in cells), min(c[1] for c in cells),
                     max(c[0] for c in cells), max(c[1] for c in cells))
        self.box = (self.core[0] - 1, self.core[1] - 1, self.core[2] + 1, self.core[3] + 1)
        # bounded work: a search box of more than MAX_CELLS cells is refused up front
        # (a tiny cell on a wide world would search for minutes, whatever --max-steps says)
        n = (self.box[2] - self.box[0] + 1) * (self.box[3] - self.box[1] + 1)
        if n > MAX_CELLS:
            raise OptionError(self.name, "cell", f"a cell of {self.size:g} m makes a search box "
                              f"of {n:,} cells from start to goal, above the limit of "
                              f"{MAX_CELLS:,} cells; use a larger cell")
        self.visited: set[int] = set()                 # cells the robot has stood in
        self.cut: dict[int, int] = {}                  # cell -> bit mask of its cut directions
        self.goal_cut: set[int] = set()                # goal cells whose goal ray is blocked
        self._cos: np.ndarray | None = None
        self._sin: np.ndarray | None = None
        self.s_start = vertex(0, 0)
        self.started = False
        self.initialize(GOAL)
        self.counts.update({"moves": 0, "edges_cut": 0, "goal_edges_cut": 0,
                            "vertex_hits_ignored": 0})
        # the compiled twin of the search and its bookkeeping, unless NSPMR_REFERENCE=1
        if compiled():
            warm_up()                                   # numba's loading: not planning time
        self.twin = GridTwin(self.field_graph, self.core, self.goal_cells, self.goal_xy,
                             self.h_scale, (0, 0), ij, vertex) if compiled() else None

    @staticmethod
    def goal_edge_cost(dx: float, dy: float) -> float:
        """The cost of the last edge, from a goal cell's centre to the goal: octile."""
        return octile_cost(dx, dy)

    def stats(self) -> dict:
        t = self.twin
        if t is not None:
            cost = t.rhs(self.s_start)
            counts = {**self.counts, "replans": t.count("REPLANS"),
                      "cells_expanded": t.count("EXPANDED"), "key_updates": t.count("KEYUPD"),
                      "edges_cut": t.count("ECUT"), "goal_edges_cut": t.count("GECUT"),
                      "vertex_hits_ignored": t.count("VHITS")}
            return {**counts, "cells_known_blocked": t.count("NBLOCKED"),
                    "cells_visited": len(self.visited),
                    "goal_cost_m": None if cost == INF else cost / AXIS * self.size}
        cost = self.rhs.get(self.s_start, INF)
        return {**self.counts, "cells_known_blocked": len(self.blocked),
                "cells_visited": len(self.visited),
                # rhs(s_start) in metres when the run stopped; None when infinite (JSON-safe)
                "goal_cost_m": None if cost == INF else cost / AXIS * self.size}

    def centre(self, s: int) -> Point:
        """World position of a cell's centre (always from the start: no drift)."""
        i, j = ij(s)
        return (self.origin[0] + self.size * i, self.origin[1] + self.size * j)

    def cell_of(self, p: Point) -> int:
        return vertex(math.floor((p[0] - self.origin[0]) / self.size + 0.5),
                      math.floor((p[1] - self.origin[1]) / self.size + 0.5))

    def neighbours(self, s) -> list:
        """The neighbours of s, finite edge or not, in direction order (then s_goal)."""
        if s == GOAL:
            return list(self.goal_cells)
        out = [s + d for d in DN]
        if s in self.goal_cells:
            out.append(GOAL)
        return out

    def cost(self, u, v) -> float:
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

    def succ(self, u) -> list:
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
        i0, j0, i1, j1 = self.box
        i, j = divmod(u, W)
        i, j = i - OFF, j - OFF
        m = self.open_dirs.get(u, _FULL)
        if not (i0 < i < i1 and j0 < j < j1):
            # on the box's ring or outside it: drop the directions that leave the box
            if not (i0 <= i <= i1 and j0 <= j <= j1):
                return 0                                # not a vertex (outside the box)
            if i == i1:
                m &= ~_EAST
            if i == i0:
                m &= ~_WEST
            if j == j1:
                m &= ~_NORTH
            if j == j0:
                m &= ~_SOUTH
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

    def h(self, a, b) -> int:
        """The heuristic: octile distance between two cells; via the goal cells to s_goal."""
        if a == GOAL:
            a, b = b, a
        if b == GOAL:
            if a == GOAL:
                return 0
            return min(self.h(a, c) + w for c, w in self.goal_cells.items())
        ai, aj = divmod(a, W)
        bi, bj = divmod(b, W)
        dx, dy = abs(ai - bi), abs(aj - bj)
        if dx < dy:
            dx, dy = dy, dx
        return AXIS * (dx - dy) + DIAG * dy

    def calculate_key(self, s) -> tuple:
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

    # ------------------------------------------------------------ Fig. 4, main loop

    def scan(self, obs: Observation) -> list[int]:
        """The cells this observation newly shows blocked (the scan for changed edge costs)."""
        hit = obs.ranges < obs.max_range
        if not hit.any():
            return []
        if self._cos is None:
            self._cos, self._sin = np.cos(obs.angles), np.sin(obs.angles)
        r = obs.ranges[hit] / self.size
        c, s = self._cos[hit], self._sin[hit]
        # hit points in cell units, shifted by half a cell so that cell faces are integers
        ox = (obs.position[0] - self.origin[0]) / self.size + 0.5
        oy = (obs.position[1] - self.origin[1]) / self.size + 0.5
        fx, fy = ox + r * c, oy + r * s
        on_vertex = ((np.abs(fx - np.round(fx)) < _VERTEX_TOL)
                     & (np.abs(fy - np.round(fy)) < _VERTEX_TOL))
        self.counts["vertex_hits_ignored"] += int(on_vertex.sum())
        keep = ~on_vertex
        ci = np.floor(fx[keep] + _NUDGE * c[keep]).astype(np.int64)
        cj = np.floor(fy[keep] + _NUDGE * s[keep]).astype(np.int64)
        ids = {vertex(i, j) for i, j in zip(ci.tolist(), cj.tolist())}   # (Python ints)
        new = [b for b in ids if b not in self.blocked and b not in self.visited]
        new.sort()                                      # ids sort like (i, j)
        return new

    def learn(self, cells=(), edges=(), goal_edge=None) -> None:
        """Edge costs changed: blocked cells, cut edges, a cut goal edge; then replan.

        With the compiled core, ``cells`` are (i, j) pairs.
        """
        if self.twin is not None:
            self.twin.learn(cells, edges, goal_edge is not None)
            return
        self.change_costs(cells, edges, goal_edge)
        self.compute_shortest_path()

    def start_cost(self):
        """rhs(s_start), from whichever core runs."""
        if self.twin is not None:
            return self.twin.rhs(self.s_start)
        return self.rhs.get(self.s_start, INF)

    def best_move(self) -> int:
        """:meth:`choose`, from whichever core runs."""
        return self.twin.choose() if self.twin is not None else self.choose()

    def change_costs(self, cells=(), edges=(), goal_edge=None) -> None:
        """Fig. 4's scan and update of changed edge costs (k_m, then rhs of each edge's tail)."""
        self.move_start()                               # k_m += h(s_last, s_start)
        # every directed edge whose cost may change, with its old cost c_old
        old: dict[tuple, float] = {}
        cost = self.cost

        def consider(u, v):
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
        # the box grows with the blocked cells: the edges of the cells entering it appear
        # (and with both cells of every cut edge: a cut edge on the ring would
        # break the ring's freedom that the box rests on)
        box = self.box
        grow = [ij(c) for c in (*cells, *(c for edge in edges for c in edge))]
        if grow:
            core = (min(self.core[0], *(c[0] for c in grow)),
                    min(self.core[1], *(c[1] for c in grow)),
                    max(self.core[2], *(c[0] for c in grow)),
                    max(self.core[3], *(c[1] for c in grow)))
            box = (core[0] - 1, core[1] - 1, core[2] + 1, core[3] + 1)
            # A cell n entering the box was no vertex: both costs of its edges were
            # infinite, and so was g(n).  Of its edges, only (n, t) with g(t) finite can
            # lower an rhs (Fig. 4's decreased-cost branch), and such a t lies in the
            # old box: so only the entering cells next to the old box are visited, and
            # only those edges recorded (in the order 0.1 recorded them).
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

    @staticmethod
    def entering(old, new) -> list[int]:
        """The cells of box ``new`` that are not in box ``old`` (boxes: i0, j0, i1, j1)."""
        out = []
        for j in range(new[1], new[3] + 1):
            if old[1] <= j <= old[3]:
                out.extend(vertex(i, j) for i in range(new[0], old[0]))
                out.extend(vertex(i, j) for i in range(old[2] + 1, new[2] + 1))
            else:
                out.extend(vertex(i, j) for i in range(new[0], new[2] + 1))
        return out

    def choose(self) -> int:
        """s_start = argmin over s' in Succ(s_start) of c(s_start, s') + g(s'): a direction."""
        here = self.s_start
        g = self.g
        gx, gy = self.goal_xy
        best, best_value, best_d = -1, INF, INF
        for k in range(8):
            t = here + DN[k]
            value = self.cost(here, t) + g.get(t, INF)
            if value == INF:
                continue
            ti, tj = ij(t)
            d = math.hypot(ti - gx, tj - gy)
            if value < best_value or (value == best_value and d < best_d - _EPS):
                best, best_value, best_d = k, value, d
        return best

    def sense(self, obs: Observation) -> Action | None:
        """The top of Fig. 4's loop, shared with Field D*: s_start = the robot's cell, the
        last move onto the goal when it is in sight, then the scan for changed edge costs
        and the search they call for (the first search, Main(), on the first step)."""
        # move to s_start: the robot stands at the centre of the cell it moved to
        self.s_start = self.cell_of(obs.position)
        here = self.s_start
        self.visited.add(here)
        twin = self.twin
        # the last move: from a goal cell, straight onto the goal along the free goal ray
        if here in self.goal_cells and obs.goal_range > obs.goal_distance + _EPS:
            return Action.move_to(self.goal)
        # scan graph for changed edge costs
        if twin is not None:
            # the scan, the changed costs and the search in one call (goal edge included)
            if self._cos is None:
                self._cos, self._sin = np.cos(obs.angles), np.sin(obs.angles)
            self.prologue = twin.sense(*ij(here), obs, self._cos, self._sin, self.origin,
                                       self.size, not self.started)
            self.started = True
            return None
        cells = self.scan(obs)
        goal_edge = here if (here in self.goal_cells and here not in self.goal_cut) else None
        if cells or goal_edge is not None:
            self.learn(cells=cells, goal_edge=goal_edge)
        elif not self.started:
            self.compute_shortest_path()                # Main(): the first search
        self.started = True
        return None

    def act(self, obs: Observation) -> Action:
        last = self.sense(obs)
        if last is not None:
            return last
        here = self.s_start
        every = len(obs.angles) // 8
        for attempt in range(9):
            if attempt == 0 and self.twin is not None:
                unreachable, k = self.prologue           # sense's kernel chose already
            else:
                unreachable = self.start_cost() == INF
                k = -1 if unreachable else self.best_move()
            # Fig. 4: "if (rhs(s_start) = inf) then there is no known path"
            if unreachable:
                return Action.declare_unreachable("rhs(s_start) is infinite: no path to the "
                                                  "goal through cells not known to be blocked")
            if k < 0:
                raise PlannerError("rhs(s_start) is finite but no successor is")
            t = here + DN[k]
            if float(obs.ranges[k * every]) > LENGTH[k] * self.size + _EPS:
                self.counts["moves"] += 1
                return Action.move_to(self.centre(t))
            # the move's own ray reads short: that edge is blocked; replan and choose again
            self.learn(edges=[(here, t)])
        raise PlannerError("more than 8 replans in one step")
