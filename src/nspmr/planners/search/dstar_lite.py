"""D* Lite (Koenig & Likhachev), the optimised version, on the robot's own grid.

Source: S. Koenig and M. Likhachev, "D* Lite", Proc. AAAI 2002, 476-483, Fig. 4 (the
optimised version); and S. Koenig and M. Likhachev, "Fast replanning for navigation in
unknown terrain", IEEE Transactions on Robotics 21(3) (2005) 354-363.

D* Lite searches backwards, from the goal vertex s_goal to the robot's vertex s_start,
keeping for every vertex s a goal distance estimate g(s) and a one-step lookahead rhs(s) =
min over s' in Succ(s) of c(s, s') + g(s'). The procedures of Fig. 4 (``calculate_key``,
``initialize``, ``update_vertex``, ``compute_shortest_path``) are the shared search core's
(:mod:`nspmr.planners.search.core`); the graph, its costs and Fig. 4's update of changed
edge costs are :mod:`nspmr.planners.search.graph`'s; this module runs the main loop
(``act``): move s_start to the successor minimising c(s_start, s') + g(s'), scan the rays
for changed edge costs, and when any changed, add h(s_last, s_start) to k_m and search
again.

What makes it ours (the source assumes a grid robot that sees its 8 neighbours; ours has
range rays only).  The decisions, each argued in full in ``docs/search.md``:

* The graph: an 8-connected grid of cells of side ``cell`` (default: the lattice pitch
  step / 2), the start at the centre of cell (0, 0); moves go centre to centre and cost
  1 or sqrt 2 cells, a diagonal needs both side cells free; h is the octile distance.
* Exact costs: integers in millionths of a cell (:mod:`nspmr.planners.lattice`), so that
  every comparison of Fig. 4 is exact (float sums of 1 and sqrt 2 made the search stop
  with an under-consistent vertex on the robot's path).
* A finite graph: the vertices are the cells of the smallest box holding the start, the
  goal cells, every cell known blocked and both cells of every cut edge, widened by one
  cell.  No shortest path of the unbounded grid needs to leave it, so the answers are the
  unbounded grid's; cells entering a growing box are Fig. 4's decreased costs.
* Freespace assumption: a cell is free until the robot's own rays show otherwise.
* Blocked cells: a ray reading below the maximum range marks the cell of its hit point,
  nudged 1e-6 cells along the ray; a hit on a cell vertex marks nothing (any of three
  cells may be the one touched), and a cell the robot stood in is never marked.  Cells
  are never cleared, so costs only increase, except where the box grows.
* Safe moves: the 8 move directions are rays of the ring (a multiple of 8 rays, default
  72); a move is made only when its ray reads longer than the move, and otherwise the
  *edge* is cut (not the neighbour cell, which may be free), and the robot replans (at
  most 8 times in one step).
* The goal: a vertex of its own at the goal point, linked to every cell whose centre is
  within one diagonal step of it, by an edge of the octile length (h stays consistent);
  from such a cell the robot moves onto the goal when the goal ray is free, and a blocked
  goal ray cuts that edge.
* Unreachable: rhs(s_start) infinite after the search, the source's "there is no known
  path" (the optimised version may leave s_start over-consistent: rhs, not g).
* Ties among successors of equal c + g go to the centre nearest the goal, then to the
  lowest direction index.
* Termination: each search ends (a finite graph); between two changes of knowledge the
  robot follows a fixed shortest path whose cost falls with every move, and every change
  marks a new cell or cuts a new edge near one of finitely many obstacles, so the run
  ends with ``reached`` or ``unreachable``.

The compiled twin (:mod:`nspmr.planners.search.twin`, the kernels of
:mod:`nspmr.kernels.search`) is used unless ``NSPMR_REFERENCE=1``;
``tests/planners/test_search_twin.py`` demands identical runs.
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
from ..lattice import AXIS, DIAG, LENGTH, SQRT2, octile_cost
from .core import INF
from .graph import DIR_OF, DN, GOAL, CellGraph, ij, vertex
from .twin import GridTwin, compiled, warm_up

__all__ = ["DStarLite", "AXIS", "DIAG", "DIR_OF", "DN", "GOAL", "INF", "vertex", "ij"]

_EPS = 1e-9          # metres, for ray readings and distances
_NUDGE = 1e-6        # cells: a hit point is pushed this far along its ray
_VERTEX_TOL = 1e-6   # cells: a hit this near a cell vertex marks nothing


@dataclass
class DStarLite(CellGraph, Planner):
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

    # ------------------------------------------------------------ Fig. 4, main loop

    def trig(self, obs: Observation) -> tuple[np.ndarray, np.ndarray]:
        """cos and sin of the ring's angles (computed once: the ring is fixed)."""
        if self._cos is None or self._sin is None:
            self._cos, self._sin = np.cos(obs.angles), np.sin(obs.angles)
        return self._cos, self._sin

    def scan(self, obs: Observation) -> list[int]:
        """The cells this observation newly shows blocked (the scan for changed edge costs)."""
        hit = obs.ranges < obs.max_range
        if not hit.any():
            return []
        cos, sin = self.trig(obs)
        r = obs.ranges[hit] / self.size
        c, s = cos[hit], sin[hit]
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
            self.prologue = twin.sense(*ij(here), obs, *self.trig(obs), self.origin,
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
