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

The priority queue U is a binary heap with lazy deletion: ``self.open`` maps
each vertex of U to its current key, and heap entries whose key is not the
current one are stale and skipped when they reach the top.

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
  ``tests/test_dstar_lite.py``.)  When new knowledge widens the box, the edges of the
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

import heapq
import itertools
import math
from dataclasses import dataclass

import numpy as np

from nspmr.planners.options import option
from nspmr.core.observation import Observation, Point, SensorConfig
from .base import Action, Planner

INF = math.inf
SQRT2 = math.sqrt(2.0)
# direction k: cell offset (DI[k], DJ[k]) along ray angle k * 45 deg
DI = (1, 1, 0, -1, -1, -1, 0, 1)
DJ = (0, 1, 1, 1, 0, -1, -1, -1)
LENGTH = tuple(SQRT2 if k % 2 else 1.0 for k in range(8))   # in cells
# edge costs are exact integers, in millionths of a cell (see the module docstring)
AXIS = 1_000_000
DIAG = 1_414_214
GOAL = "s_goal"      # the goal vertex: the goal point itself, not a cell
_NUDGE = 1e-6        # cells: a hit point is pushed this far along its ray
_VERTEX_TOL = 1e-6   # cells: a hit this near a cell vertex marks nothing
_EPS = 1e-9          # metres, for ray readings and distances


def octile(dx: float, dy: float) -> float:
    """The octile distance of a displacement, in the integer cost unit (1 cell = AXIS)."""
    dx, dy = abs(dx), abs(dy)
    return AXIS * (max(dx, dy) - min(dx, dy)) + DIAG * min(dx, dy)


@dataclass
class DStarLite(Planner):
    """D* Lite on a grid built from the robot's own range readings; see the module docstring."""

    name = "dstar-lite"
    reference = ("Koenig & Likhachev, D* Lite, AAAI 2002 (Fig. 4, optimised version); "
                 "IEEE T-RO 21(3) 2005")

    cell: float | None = option(None, kind="float", low=0.0, low_open=True,
                                doc="side of a grid cell (m); None: the lattice pitch step / 2")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.rays is not None and self.rays % 8:
            raise ValueError(f"dstar-lite needs a multiple of 8 rays (its 8 move directions "
                             f"are rays), got {self.rays}")
        if self.cell is not None and (isinstance(self.cell, bool)
                                      or not isinstance(self.cell, (int, float))
                                      or not math.isfinite(self.cell) or self.cell <= 0):
            raise ValueError(f"cell must be a positive number, got {self.cell!r}")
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
        self.goal_cells: dict[tuple[int, int], float] = {}
        for i in range(math.floor(gx) - 1, math.ceil(gx) + 2):
            for j in range(math.floor(gy) - 1, math.ceil(gy) + 2):
                if math.hypot(i - gx, j - gy) <= SQRT2 + _EPS:
                    self.goal_cells[(i, j)] = max(1, round(octile(i - gx, j - gy)))
        self.blocked: set[tuple[int, int]] = set()     # cells known blocked
        # the graph's vertices: the cells of the box round the start, the goal cells and
        # every blocked cell, widened by one cell (see the module docstring)
        cells = [(0, 0), *self.goal_cells]
        self.core = (min(c[0] for c in cells), min(c[1] for c in cells),
                     max(c[0] for c in cells), max(c[1] for c in cells))
        self.box = (self.core[0] - 1, self.core[1] - 1, self.core[2] + 1, self.core[3] + 1)
        self.visited: set[tuple[int, int]] = set()     # cells the robot has stood in
        self.cut: set[tuple] = set()                   # directed edges found blocked by a ray
        self.goal_cut: set[tuple[int, int]] = set()    # goal cells whose goal ray is blocked
        self._cos: np.ndarray | None = None
        self._sin: np.ndarray | None = None
        self.counts = {"replans": 0, "cells_expanded": 0, "key_updates": 0, "moves": 0,
                       "edges_cut": 0, "goal_edges_cut": 0, "vertex_hits_ignored": 0}
        self.s_start: tuple[int, int] = (0, 0)
        self.s_last: tuple[int, int] = (0, 0)
        self.started = False
        self.initialize()

    def stats(self) -> dict:
        cost = self.rhs.get(self.s_start, INF)
        return {**self.counts, "cells_known_blocked": len(self.blocked),
                "cells_visited": len(self.visited),
                # rhs(s_start) in metres when the run stopped; None when infinite (JSON-safe)
                "goal_cost_m": None if cost == INF else cost / AXIS * self.size}

    def centre(self, s: tuple[int, int]) -> Point:
        """World position of a cell's centre (always from the start: no drift)."""
        return (self.origin[0] + self.size * s[0], self.origin[1] + self.size * s[1])

    def cell_of(self, p: Point) -> tuple[int, int]:
        return (math.floor((p[0] - self.origin[0]) / self.size + 0.5),
                math.floor((p[1] - self.origin[1]) / self.size + 0.5))

    def neighbours(self, s) -> list:
        """Succ(s) = Pred(s): the graph is undirected."""
        if s == GOAL:
            return list(self.goal_cells)
        i, j = s
        out = [(i + 1, j), (i + 1, j + 1), (i, j + 1), (i - 1, j + 1),
               (i - 1, j), (i - 1, j - 1), (i, j - 1), (i + 1, j - 1)]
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
        if not (i0 <= u[0] <= i1 and j0 <= u[1] <= j1 and i0 <= v[0] <= i1 and j0 <= v[1] <= j1):
            return INF                                  # not a vertex (outside the box)
        blocked = self.blocked
        if u in blocked or v in blocked:
            return INF
        di, dj = v[0] - u[0], v[1] - u[1]
        if di and dj:
            # no corner cutting: a diagonal move needs both side cells free
            if (u[0] + di, u[1]) in blocked or (u[0], u[1] + dj) in blocked:
                return INF
            length = DIAG
        else:
            length = AXIS
        if (u, v) in self.cut:
            return INF
        return length

    def h(self, a, b) -> int:
        """The heuristic: octile distance between two cells; via the goal cells to s_goal."""
        if a == GOAL:
            a, b = b, a
        if b == GOAL:
            if a == GOAL:
                return 0
            return min(self.h(a, c) + w for c, w in self.goal_cells.items())
        dx, dy = abs(a[0] - b[0]), abs(a[1] - b[1])
        if dx < dy:
            dx, dy = dy, dx
        return AXIS * (dx - dy) + DIAG * dy

    # ------------------------------------------------------------ Fig. 4, procedures

    def calculate_key(self, s) -> tuple[float, float]:
        m = min(self.g.get(s, INF), self.rhs.get(s, INF))
        return (m + self.h(self.s_start, s) + self.k_m, m)

    def initialize(self) -> None:
        self.open: dict = {}                 # U: vertex -> its current key
        self.heap: list = []                 # (k1, k2, tie, vertex), lazily deleted
        self._tie = itertools.count()
        self.k_m = 0
        self.g: dict = {}
        self.rhs: dict = {GOAL: 0}
        self.u_insert(GOAL, (self.h(self.s_start, GOAL), 0))

    # the priority queue U: insert and update are one operation on a lazy heap
    def u_insert(self, s, key: tuple[float, float]) -> None:
        self.open[s] = key
        heapq.heappush(self.heap, (key[0], key[1], next(self._tie), s))
        if len(self.heap) > 4 * len(self.open) + 1024:
            # drop the stale entries once they outnumber the live ones
            self.heap = [(k[0], k[1], next(self._tie), v) for v, k in self.open.items()]
            heapq.heapify(self.heap)

    def u_remove(self, s) -> None:
        del self.open[s]

    def u_top(self):
        """(vertex, key) of U's smallest key; (None, [inf; inf]) when U is empty."""
        heap, live = self.heap, self.open
        while heap:
            k1, k2, _, s = heap[0]
            key = live.get(s)
            if key is not None and key[0] == k1 and key[1] == k2:
                return s, (k1, k2)
            heapq.heappop(heap)
        return None, (INF, INF)

    def update_vertex(self, u) -> None:
        # called only where g(u) or rhs(u) changed (module docstring)
        g_u, rhs_u = self.g.get(u, INF), self.rhs.get(u, INF)
        if g_u != rhs_u:
            key = self.calculate_key(u)
            if self.open.get(u) != key:
                self.u_insert(u, key)                   # U.Update or U.Insert
        elif u in self.open:
            self.u_remove(u)

    def min_successor(self, s) -> float:
        """min over s' in Succ(s) of c(s, s') + g(s')."""
        g = self.g
        return min(self.cost(s, t) + g.get(t, INF) for t in self.neighbours(s))

    def compute_shortest_path(self) -> None:
        self.counts["replans"] += 1
        g, rhs = self.g, self.rhs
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
                self.counts["key_updates"] += 1
            elif g.get(u, INF) > rhs.get(u, INF):
                # over-consistent: u's goal distance is now known
                g[u] = rhs[u]
                self.u_remove(u)
                self.counts["cells_expanded"] += 1
                for s in self.neighbours(u):
                    if s != GOAL:
                        via = self.cost(s, u) + g[u]
                        if via < rhs.get(s, INF):
                            rhs[s] = via
                            self.update_vertex(s)
            else:
                # under-consistent: u's goal distance went up; re-derive what leant on it
                g_old = g.get(u, INF)
                g[u] = INF
                self.counts["cells_expanded"] += 1
                for s in self.neighbours(u):
                    rhs_s = rhs.get(s, INF)
                    # (an infinite rhs(s) cannot have leant on u: skipped)
                    if s != GOAL and rhs_s != INF and rhs_s == self.cost(s, u) + g_old:
                        rhs[s] = self.min_successor(s)
                        self.update_vertex(s)
                # s = u itself: rhs(u) does not depend on g(u) (no self-loops)
                self.update_vertex(u)

    # ------------------------------------------------------------ Fig. 4, main loop

    def scan(self, obs: Observation) -> list[tuple[int, int]]:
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
        new = []
        for cellij in set(zip(ci.tolist(), cj.tolist())):
            if cellij not in self.blocked and cellij not in self.visited:
                new.append(cellij)
        new.sort()
        return new

    def learn(self, cells=(), edges=(), goal_edge=None) -> None:
        """Edge costs changed: blocked cells, cut edges, a cut goal edge; then replan."""
        # k_m = k_m + h(s_last, s_start); s_last = s_start
        self.k_m += self.h(self.s_last, self.s_start)
        self.s_last = self.s_start
        # every directed edge whose cost may change, with its old cost c_old
        old: dict[tuple, float] = {}

        def consider(u, v):
            if (u, v) not in old:
                old[(u, v)] = self.cost(u, v)
                old[(v, u)] = self.cost(v, u)

        for b in cells:
            i, j = b
            for t in self.neighbours(b):
                consider(b, t)
            # the diagonal edges that pass b's corners (b is one of their side cells)
            e, n, w, s = (i + 1, j), (i, j + 1), (i - 1, j), (i, j - 1)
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
        grow = [*cells, *(c for edge in edges for c in edge)]
        if grow:
            core = (min(self.core[0], *(c[0] for c in grow)),
                    min(self.core[1], *(c[1] for c in grow)),
                    max(self.core[2], *(c[0] for c in grow)),
                    max(self.core[3], *(c[1] for c in grow)))
            box = (core[0] - 1, core[1] - 1, core[2] + 1, core[3] + 1)
            for n in self.entering(self.box, box):
                for t in self.neighbours(n):
                    consider(n, t)
            self.core = core
        # update the edge costs
        self.box = box
        self.blocked.update(cells)
        for u, v in edges:
            self.cut.add((u, v))
            self.cut.add((v, u))
            self.counts["edges_cut"] += 1
        if goal_edge is not None:
            self.goal_cut.add(goal_edge)
            self.counts["goal_edges_cut"] += 1
        g, rhs = self.g, self.rhs
        for (u, v), c_old in old.items():
            c_new = self.cost(u, v)
            if c_new == c_old or u == GOAL:
                continue                                # rhs(s_goal) stays 0
            rhs_u = rhs.get(u, INF)
            if c_old > c_new:
                # a decreased cost (a cell entered the box): rhs(u) = min(rhs(u), c + g(v))
                if c_new + g.get(v, INF) < rhs_u:
                    rhs[u] = c_new + g.get(v, INF)
                    self.update_vertex(u)
            elif rhs_u != INF and rhs_u == c_old + g.get(v, INF):
                # an increased cost that rhs(u) leant on: recompute rhs(u) from u's
                # successors (an infinite rhs(u) cannot change by an increase: skipped)
                rhs[u] = self.min_successor(u)
                self.update_vertex(u)
        self.compute_shortest_path()

    @staticmethod
    def entering(old, new):
        """The cells of box ``new`` that are not in box ``old`` (boxes: i0, j0, i1, j1)."""
        out = []
        for j in range(new[1], new[3] + 1):
            if old[1] <= j <= old[3]:
                out.extend((i, j) for i in range(new[0], old[0]))
                out.extend((i, j) for i in range(old[2] + 1, new[2] + 1))
            else:
                out.extend((i, j) for i in range(new[0], new[2] + 1))
        return out

    def choose(self) -> int:
        """s_start = argmin over s' in Succ(s_start) of c(s_start, s') + g(s'): a direction."""
        here = self.s_start
        g = self.g
        best, best_value, best_d = -1, INF, INF
        for k in range(8):
            t = (here[0] + DI[k], here[1] + DJ[k])
            value = self.cost(here, t) + g.get(t, INF)
            if value == INF:
                continue
            d = math.hypot(t[0] - self.goal_xy[0], t[1] - self.goal_xy[1])
            if value < best_value or (value == best_value and d < best_d - _EPS):
                best, best_value, best_d = k, value, d
        return best

    def act(self, obs: Observation) -> Action:
        # move to s_start: the robot stands at the centre of the cell it moved to
        self.s_start = self.cell_of(obs.position)
        here = self.s_start
        self.visited.add(here)
        # the last move: from a goal cell, straight onto the goal along the free goal ray
        if here in self.goal_cells and obs.goal_range > obs.goal_distance + _EPS:
            return Action.move_to(self.goal)
        # scan graph for changed edge costs
        cells = self.scan(obs)
        goal_edge = here if (here in self.goal_cells and here not in self.goal_cut) else None
        if cells or goal_edge is not None:
            self.learn(cells=cells, goal_edge=goal_edge)
        elif not self.started:
            self.compute_shortest_path()                # Main(): the first search
        self.started = True
        every = len(obs.angles) // 8
        for _ in range(9):
            # Fig. 4: "if (rhs(s_start) = inf) then there is no known path"
            if self.rhs.get(here, INF) == INF:
                return Action.give_up("rhs(s_start) is infinite: no path to the goal through "
                                      "cells not known to be blocked")
            k = self.choose()
            if k < 0:
                return Action.give_up("internal error: rhs(s_start) is finite but no successor is")
            t = (here[0] + DI[k], here[1] + DJ[k])
            if float(obs.ranges[k * every]) > LENGTH[k] * self.size + _EPS:
                self.counts["moves"] += 1
                return Action.move_to(self.centre(t))
            # the move's own ray reads short: that edge is blocked; replan and choose again
            self.learn(edges=[(here, t)])
        return Action.give_up("internal error: more than 8 replans in one step")
