"""NSPMR-M: NSPMR with memory (ours, not the paper's).

Builds on: H. T. Nguyen and H. X. Le, "Path planning and Obstacle avoidance
approaches for Mobile robot" (NSPMR: sec. 4.1, Eqs. 2-4, Table 1, rules
I-III; assumption 5 of sec. 3.1, "the MR has a large memory enough to store
all the points which it passed"); S. Koenig and M. Likhachev, "D* Lite",
Proc. AAAI 2002, 476-483 (Fig. 4, the optimised version); A. Nash, K. Daniel,
S. Koenig and A. Felner, "Theta*: Any-Angle Path Planning on Grids", Proc.
AAAI 2007, 1177-1183 (its line-of-sight test, used here as A*'s
post-smoothing along the current plan, one of the baselines of that paper).

The robot senses exactly what ``nspmr`` senses: the 8 rays I1..I8 along the
lattice directions (range d, never less than a diagonal step) and the goal
ray of ``Observation.goal_range``.  It keeps NSPMR's lattice of pitch
delta/2 anchored at the start.  It adds a memory of its own readings and,
once the greedy motion would loop, plans over that memory.

The memory (``Memory``), built only from the robot's own readings:

* every ray runs from a lattice point along a lattice line, so a reading
  says which lattice edges of that line are free (the free ray segments) and,
  below the range, which edge holds the obstacle point it met (blocked).
  Blocked edges are hard facts: the unreachable verdict rests on them alone;
* the cell an obstacle point falls in: the lattice point just beyond it on
  the ray is *suspect* (decision: suspect, not blocked, because a thin or
  slanted obstacle may leave it free).  Entering a suspect point costs
  ``penalty`` (1000 m: only when no other way is known); a ray that later
  sweeps the point clears it.  Decision: a diagonal ray that meets the
  obstacle exactly at the crossing of two diagonals (a grid vertex on a
  MovingAI map) makes nothing suspect, since any of three points may be the
  one touched;
* the lattice squares that the free ray segments close off (for any-angle
  moves, below).

Open space: NSPMR's motion.  Each step takes the lattice direction of Eq. 4
(nearest the goal bearing of Eq. 2) among the directions open by Eq. 3, else
among the passable ones, ties counter-clockwise, exactly as ``nspmr`` does;
and, where the goal ray itself is open (nothing within d, Eq. 3), Eq. 4
with theta_i = theta_d: a *flight* along the goal ray.  The goal ray is one of
the robot's own rays, so each leg, shorter than its reading, is free by
construction.  A leg ends where the ray last crosses a lattice row or column
within its reading; from any stop one move along a lattice ray of the stop
(row: E or W, column: N or S), shorter than that ray's reading, brings the
robot back onto the lattice when the goal ray closes; if both are blocked it
retraces the flight.  Decisions: a flight starts only where the octile
staircase would be at least 1 % longer than the straight line (the bearing
at least about 1.4 deg off a lattice direction) and its first leg is at
least one pitch; each lattice point starts at most one flight, so flights
cannot cycle; flight stops record nothing in the memory (their rays are
off the lattice).  NSPMR's rules I-III are not used: where they would fire
the robot plans instead.

Traps: planning.  The greedy phase ends for good the first time Eq. 4
chooses a lattice point already visited (a loop, where rule II fires) or no
direction is passable (a dead end, where rule III fires).  From then on the
robot follows D* Lite (``Search``), run backwards from the goal over the
memory with the freespace assumption (an edge costs its length unless it is
known blocked), replanning incrementally from the edges, suspect points and
goal links that each step's readings change.  It moves to the successor
minimising c + g, ties to Eq. 4.  Against D* Lite as published:

* the graph is NSPMR's lattice and the sensor its 8 rays, so an obstacle is
  learnt edge by edge, where it cuts the rays (the source assumes a robot
  that senses whole cells around it);
* the goal is a virtual vertex linked, at the Euclidean distance, to the
  lattice points within one diagonal step of it; a link is cut when the
  robot stands at that point and the goal ray does not reach the goal;
* the search runs on a box: the bounding box of the start, the goal links,
  the robot and every blocked edge, grown by a margin, and restarted larger
  when knowledge reaches its ring.  A ring that holds no known obstacle
  changes neither connectivity nor octile lengths (project a path onto the
  box), so the box loses nothing and makes every search finite, also in an
  unbounded world;
* costs are exact integers (micro lattice units): with floats, round-off in
  the key comparisons made D* Lite miss repairs and the robot oscillate;
* ``compute()`` runs every step (it returns at once when nothing changed),
  so that the robot's own vertex is always consistent after a shortcut or a
  flight.

Where the plan is open again (its cost from here is the octile distance, as
if nothing were known) and the goal ray is open, the robot flies as in open
space.  Otherwise, with ``any_angle``, it looks ahead along the plan (up to
``lookahead`` sensor ranges) and moves straight to the farthest plan point
whose segment is certified: every lattice square within ``clearance``
pitches of it must be closed off by free ray segments (its two diagonals
free, and each side free or closed by the next square's diagonals into a
diamond).  An obstacle that meets such a square without touching a free
segment lies wholly inside a face at most half a robot length across.
Decision: that is assumed not to happen (no obstacle is smaller than half
the robot); on a MovingAI map, whose blocked cells are centred on lattice
points, it cannot.  With 8 rays the faces ahead of the robot are never
closed (one point's rays only radiate), so these shortcuts exist only where
the robot comes back through ground it has swept; they are rare, and the
flights are the any-angle moves that count.  Field D* (Ferguson & Stentz
2006) and Incremental Phi* (Nash, Koenig & Likhachev 2009) are not used:
both interpolate over cells known free or blocked around the robot, which 8
rays do not give.

Every move is therefore along one of the robot's rays and shorter than its
reading (a lattice step, a flight leg, a rejoin), a retrace of moves made,
the final step onto the goal in sight, or a certified shortcut.

Completeness.  The robot answers ``unreachable`` when, after the update, its
vertex has no finite path to the goal over edges not known blocked (suspect
points only cost more), within the box: then the free region known to be
connected to it is closed and holds no goal link.  Every known-blocked edge
was touched by a ray, so in a bounded world (or whenever the goal or the
robot is walled in) the verdict is exact for the lattice.  The run always
ends: between two changes of knowledge the robot's cost to go falls with
every move, flights are finite (one per lattice point), and there are
finitely many edges and points to learn about in a bounded box.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

from nspmr.planners.options import option
from nspmr.core.observation import Observation, Point, SensorConfig
from .base import Action, Planner
from .nspmr import ANGLES, DI, DJ

SQRT2 = math.sqrt(2.0)
INF = math.inf
_TWO_PI = 2.0 * math.pi
#: lengths of the 8 lattice moves in lattice units (one unit = the pitch delta/2)
LEN = tuple(SQRT2 if k % 2 else 1.0 for k in range(8))
# The search counts in exact integers, micro lattice units, so that its keys tie exactly
# where they should (float round-off in D* Lite's key comparisons loses repairs).
AXIS, DIAG = 1_000_000, 1_414_214          # DIAG >= sqrt(2) * AXIS: octile stays a norm
COST = tuple(DIAG if k % 2 else AXIS for k in range(8))
#: a reading must exceed an edge's far end by this much (lattice units) to call it free
TOL = 1e-7

# Lattice points are stored as one int: node = i * M + j, with |j| < M / 2.
M = 1 << 20
HALF = M // 2
DN = tuple(DI[k] * M + DJ[k] for k in range(8))
DIR_OF = {DN[k]: k for k in range(8)}


def node_of(i: int, j: int) -> int:
    return i * M + j


def ij_of(n: int) -> tuple[int, int]:
    i = (n + HALF) // M
    return i, n - i * M


def edge_key(n: int, k: int) -> int:
    """One int per undirected lattice edge: 4 * (its lower end) + its direction 0..3."""
    if k < 4:
        return n * 4 + k
    return (n + DN[k]) * 4 + (k - 4)


def octile_cost(di: int, dj: int) -> int:
    """The octile distance in the search's integer unit."""
    di, dj = abs(di), abs(dj)
    return AXIS * (di + dj) + (DIAG - 2 * AXIS) * min(di, dj)


def octile(di: float, dj: float) -> float:
    di, dj = abs(di), abs(dj)
    return max(di, dj) + (SQRT2 - 1.0) * min(di, dj)


#: OPEN_DIRS[mask]: the directions k whose bit is clear in an 8-bit mask of blocked edges
OPEN_DIRS = tuple(tuple(k for k in range(8) if not m >> k & 1) for m in range(256))


class Memory:
    """What the robot has learnt from its own readings (the paper's assumption 5, sec. 3.1).

    Every ray is cast from a lattice point along a lattice line, so a reading
    r along direction k says: the lattice edges of that line wholly closer than
    r are free, and, when r < max_range, the edge holding the obstacle point at
    r is blocked.  Both sets only grow.  ``blocked`` holds only what a ray
    touched: it is a hard fact, and the only thing the unreachable verdict
    rests on.
    """

    def __init__(self) -> None:
        self.free: set[int] = set()          # edge keys some ray swept free
        self.blocked: set[int] = set()       # edge keys some ray found an obstacle point on
        self.free_nodes: set[int] = {0}      # lattice points a ray swept or the robot stood on
        self.suspect: set[int] = set()       # far ends of blocked edges, not known free
        self.certified: set[int] = set()     # lattice squares (lower-left node) known free
        self.box = None                      # bounding box of the blocked edges' ends

    def record(self, n: int, ranges: list[float], max_range: float, pitch: float):
        """Store the 8 readings taken at lattice point n.

        Returns the newly blocked edges and the points whose suspicion changed,
        as a dict point -> True (now suspect) or False (swept free).
        """
        new_edges, hits, swept_all = [], [], [(n,)]
        free, blocked, free_nodes, suspect = self.free, self.blocked, self.free_nodes, self.suspect
        free_nodes.add(n)
        for k in range(8):
            rk = ranges[k]
            r = rk / pitch
            nf = int((r - TOL) / LEN[k])          # edges 0 .. nf-1 end before the reading
            stride = DN[k] * 4
            first = edge_key(n, k)
            if nf > 0:
                free.update(range(first, first + nf * stride, stride))
                swept = range(n + DN[k], n + (nf + 1) * DN[k], DN[k])
                free_nodes.update(swept)
                swept_all.append(swept)
            if rk < max_range:                    # an obstacle point: its edge is blocked
                e = first + nf * stride
                if e not in blocked:
                    blocked.add(e)
                    new_edges.append(e)
                    self._grow_box(n + nf * DN[k], n + (nf + 1) * DN[k])
                # the cell it falls in: the lattice point just beyond it on the ray, unless
                # a diagonal ray meets the obstacle at the crossing of two diagonals, where
                # any of three points beyond may be the one touched
                if not (k % 2 and abs(r - (nf + 0.5) * SQRT2) < 1e-6):
                    hits.append(n + (nf + 1) * DN[k])
        changes: dict[int, bool] = {}
        if suspect:                               # swept free: no longer suspect
            for sw in swept_all:
                for m in suspect.intersection(sw):
                    suspect.discard(m)
                    changes[m] = False
        for m in hits:
            if m not in free_nodes and m not in suspect:
                suspect.add(m)
                changes[m] = True
        return new_edges, changes

    def _grow_box(self, a: int, b: int) -> None:
        (ai, aj), (bi, bj) = ij_of(a), ij_of(b)
        lo_i, hi_i, lo_j, hi_j = min(ai, bi), max(ai, bi), min(aj, bj), max(aj, bj)
        if self.box is None:
            self.box = [lo_i, lo_j, hi_i, hi_j]
        else:
            bx = self.box
            bx[0], bx[1] = min(bx[0], lo_i), min(bx[1], lo_j)
            bx[2], bx[3] = max(bx[2], hi_i), max(bx[3], hi_j)

    # --- any-angle moves: which squares of the lattice are known to be free -------------

    def _diagonals_free(self, n: int) -> bool:
        """Both diagonals of the square whose lower-left corner is n were swept free."""
        return n * 4 + 1 in self.free and (n + M) * 4 + 3 in self.free

    def square_certified(self, i: int, j: int) -> bool:
        """Whether the lattice square [i, i+1] x [j, j+1] is covered by closed free faces.

        The free ray segments cut the plane into faces.  The square's two
        diagonals cut it into four triangles; a triangle is a closed face when
        its side is free too, and it closes with the triangle across its side
        into a diamond when that square's diagonals are free and no ray has
        met an obstacle on the side between them.  An obstacle that meets a
        closed face without touching its free boundary lies wholly inside it,
        and the largest face here is half a robot length across.
        """
        n = i * M + j
        if n in self.certified:
            return True
        free, blocked = self.free, self.blocked
        if not (n * 4 + 1 in free and (n + M) * 4 + 3 in free):
            return False                                  # the two diagonals
        for side, beyond in ((n * 4, n - 1), ((n + 1) * 4, n + 1),          # bottom, top
                             (n * 4 + 2, n - M), ((n + M) * 4 + 2, n + M)):   # left, right
            if side in free:
                continue
            if side in blocked or not self._diagonals_free(beyond):
                return False
        self.certified.add(n)
        return True

    def segment_certified(self, a: tuple[float, float], b: tuple[float, float],
                          margin: float) -> bool:
        """Whether every lattice square within ``margin`` of segment ab is certified.

        a, b and margin are in lattice units.  For each column of squares, the
        part of the segment that can come within ``margin`` of it, widened by
        ``margin``, gives the rows to check: a superset of the squares the
        segment's margin-neighbourhood meets.
        """
        x0, y0 = a
        x1, y1 = b
        if x0 > x1:
            x0, y0, x1, y1 = x1, y1, x0, y0
        e = 1e-9
        dx = x1 - x0
        for i in range(math.floor(x0 - margin - e), math.floor(x1 + margin + e) + 1):
            lo = max(x0, i - margin - e)
            hi = min(x1, i + 1 + margin + e)
            if lo > hi:
                lo = hi = x0 if abs(i - x0) < abs(i - x1) else x1
            if dx > 0:
                ya = y0 + (y1 - y0) * (lo - x0) / dx
                yb = y0 + (y1 - y0) * (hi - x0) / dx
            else:
                ya, yb = y0, y1
            if ya > yb:
                ya, yb = yb, ya
            for j in range(math.floor(ya - margin - e), math.floor(yb + margin + e) + 1):
                if not self.square_certified(i, j):
                    return False
        return True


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

    def change(self, edges: list[int], links: list[int], suspects: dict[int, bool]) -> None:
        """The update step of D* Lite's main loop, for every edge cost that changed."""
        g, rhs, mask, pen = self.g, self.rhs, self.mask, self.pen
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


@dataclass
class NSPMRM(Planner):
    """NSPMR with memory; see the module docstring for the design and every decision."""

    name = "nspmr-m"
    reference = ("ours: NSPMR (Nguyen & Le, Eqs. 2-4) with a memory of its own readings, "
                 "D* Lite (Koenig & Likhachev 2002) in traps, goal-ray flights and "
                 "line-of-sight shortcuts (Theta*, Nash et al. 2007)")

    flights: bool = option(True)        # Eq. 4 with the goal ray itself as a direction (any angle)
    any_angle: bool = option(True)      # shortcuts through certified free space while planning
    clearance: float = option(0.25, low=0.0,
                              doc="margin of a shortcut, in lattice pitches (delta / 2)")
    lookahead: float = option(3.0, low=0.0,
                              doc="how far along the plan a shortcut may reach, in sensor ranges")
    penalty: float = option(1000.0, low=0.0,
                            doc="extra cost (m) of moving into a suspect lattice point")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.rays not in (None, 8):
            raise ValueError(f"nspmr-m reads exactly NSPMR's 8 rays I1..I8, not {self.rays}")
        for key in ("clearance", "lookahead", "penalty"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{key} must be a finite number >= 0, got {v!r}")
        self.pitch = self.step / 2.0

    def sensor(self) -> SensorConfig:
        # NSPMR's ring: 8 lattice rays, never shorter than a diagonal step
        reach = self.pitch * SQRT2 * (1.0 + 1e-6)
        return SensorConfig(rays=8, range=max(float(self.sensor_range), reach))

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        self.start = (float(start[0]), float(start[1]))
        self.goal = (float(goal[0]), float(goal[1]))
        p = self.pitch
        gi, gj = (self.goal[0] - self.start[0]) / p, (self.goal[1] - self.start[1]) / p
        self.goal_ij = (gi, gj)
        # the lattice points within one diagonal step of the goal, linked to it
        self.links: dict[int, float] = {}
        for i in range(math.floor(gi) - 1, math.floor(gi) + 3):
            for j in range(math.floor(gj) - 1, math.floor(gj) + 3):
                dd = math.hypot(i - gi, j - gj)
                if dd <= SQRT2 + 1e-9:
                    self.links[node_of(i, j)] = dd
        self.memory = Memory()
        self.node: int | None = 0            # lattice point of the robot; None in flight
        self.visited: set[int] = {0}
        self.blocked_links: set[int] = set()
        self.planning = False
        self.search: Search | None = None
        self.flight: tuple | None = None     # (origin node, stop (x, y), stop on a row?)
        self.no_flight: set[int] = set()
        self.counts = {"greedy_moves": 0, "flight_legs": 0, "rejoins": 0, "plan_moves": 0,
                       "shortcut_moves": 0, "searches": 0, "replans": 0, "expansions": 0}

    def point(self, n: int) -> Point:
        i, j = ij_of(n)
        return (self.start[0] + self.pitch * i, self.start[1] + self.pitch * j)

    def stats(self) -> dict:
        exp = self.counts["expansions"] + (self.search.expansions if self.search else 0)
        return {**self.counts, "expansions": exp, "free_edges": len(self.memory.free),
                "blocked_edges": len(self.memory.blocked),
                "lattice_points_visited": len(self.visited)}

    # --- the step ---------------------------------------------------------------------------

    def act(self, obs: Observation) -> Action:
        dist = obs.goal_distance
        if obs.goal_range > dist + 1e-9:
            return Action.move_to(self.goal)             # the goal is in sight: go straight
        if self.node is None:
            return self.continue_flight(obs)
        n = self.node
        ranges = obs.ranges.tolist()
        new, suspects = self.memory.record(n, ranges, obs.max_range, self.pitch)
        new_links = []
        if n in self.links and n not in self.blocked_links:
            self.blocked_links.add(n)                    # within a step, yet not in sight
            new_links.append(n)
        if not self.planning:
            action = self.greedy(obs, ranges)
            if action is not None:
                return action
            self.planning = True
            self.search = None
        return self.plan(obs, ranges, (new, new_links, suspects))

    # --- open space: NSPMR's Eqs. 2-4 -----------------------------------------------------

    def greedy(self, obs: Observation, ranges: list[float]) -> Action | None:
        """One step of NSPMR's motion; None when it would loop or has no way (rules II, III)."""
        n = self.node
        if self.flights and n not in self.no_flight and obs.goal_range >= obs.max_range:
            action = self.start_flight(obs)
            if action is not None:
                return action
        k = self.eq4(obs, ranges)
        if k is None:
            self.mark("plan", obs, "no valid direction (where rule III fires)")
            return None
        nxt = n + DN[k]
        if nxt in self.visited:
            self.mark("plan", obs, "the greedy step would close a loop (where rule II fires)")
            return None
        self.counts["greedy_moves"] += 1
        return self.go(nxt)

    def eq4(self, obs: Observation, ranges: list[float]) -> int | None:
        """Eq. 4 over the open directions (Eq. 3), else over the passable ones; ties CCW."""
        theta_d = obs.goal_bearing                       # Eq. 2
        need = min(self.sensor_range, obs.goal_distance)
        best, best_key = None, None
        for k in range(8):
            r = ranges[k]
            if r <= LEN[k] * self.pitch * (1.0 + TOL):
                continue                                 # the step itself is blocked
            is_open = r >= need                          # Eq. 3
            diff = (ANGLES[k] - theta_d) % _TWO_PI
            dev = min(diff, _TWO_PI - diff)
            key = (0 if is_open else 1, round(dev, 9), 0 if diff <= math.pi + 1e-9 else 1)
            if best_key is None or key < best_key:
                best, best_key = k, key
        return best

    def flight_step(self, obs: Observation, x: float, y: float) -> tuple | None:
        """The next leg along the goal ray from lattice position (x, y), or None.

        Eq. 4 with theta_i = theta_d: the goal ray is one of the robot's own
        rays, so a move along it shorter than its reading is free by
        construction.  A leg ends where the ray last crosses a lattice row or
        column within its reading, so that from any stop one short move along
        a lattice ray of that point brings the robot back onto the lattice.
        """
        if obs.goal_range < obs.max_range:
            return None                                  # not open (Eq. 3): something ahead
        gi, gj = self.goal_ij
        dx, dy = gi - x, gj - y
        dist = math.hypot(dx, dy)
        ux, uy = dx / dist, dy / dist
        tmax = obs.goal_range / self.pitch * (1.0 - 1e-6)
        best = None
        for on_row, pos, u in ((True, y, uy), (False, x, ux)):
            if abs(u) < 1e-9:
                continue
            m = math.floor(pos + tmax * u) if u > 0 else math.ceil(pos + tmax * u)
            t = (m - pos) / u
            if t > 1e-6 and (best is None or t > best[0]):
                best = (t, on_row, m)
        if best is None:
            return None
        t, on_row, m = best
        if on_row:
            return (x + t * ux, float(m)), True, t
        return (float(m), y + t * uy), False, t

    def start_flight(self, obs: Observation) -> Action | None:
        """Leave the lattice along the goal ray when that beats the staircase of Eq. 4."""
        ni, nj = ij_of(self.node)
        gi, gj = self.goal_ij
        phi = math.atan2(abs(gj - nj), abs(gi - ni))
        phi = min(phi, math.pi / 2 - phi)                # angle from the nearest axis
        phi = min(phi, math.pi / 4 - phi) if phi > math.pi / 8 else phi
        excess = math.cos(phi) + (SQRT2 - 1.0) * math.sin(phi) - 1.0   # octile / Euclid - 1
        if abs(phi) < 1e-12 or excess < 0.01:
            return None                                  # the lattice is as short here
        leg = self.flight_step(obs, ni, nj)
        if leg is None or leg[2] < 1.0:
            return None
        self.no_flight.add(self.node)                     # one flight per lattice point
        self.flight = (self.node, leg[0], leg[1])
        self.node = None
        self.counts["flight_legs"] += 1
        return Action.move_to(self.lattice_point(*leg[0]))

    def continue_flight(self, obs: Observation) -> Action:
        """At a flight stop: fly on while the goal ray is open, else back onto the lattice."""
        origin, (x, y), on_row = self.flight
        if self.flights:
            leg = self.flight_step(obs, x, y)
            if leg is not None and leg[2] >= 1.0:
                self.flight = (origin, leg[0], leg[1])
                self.counts["flight_legs"] += 1
                return Action.move_to(self.lattice_point(*leg[0]))
        # back onto the lattice: along the row (E or W) or the column (N or S) of this stop
        ranges = obs.ranges.tolist()
        self.flight = None
        gi, gj = self.goal_ij
        if on_row:
            j = round(y)
            options = [(math.floor(x), j, x - math.floor(x), 4), (math.ceil(x), j,
                                                                   math.ceil(x) - x, 0)]
        else:
            i = round(x)
            options = [(i, math.floor(y), y - math.floor(y), 6), (i, math.ceil(y),
                                                                  math.ceil(y) - y, 2)]
        options.sort(key=lambda o: o[2] + octile(gi - o[0], gj - o[1]))
        for oi, oj, off, k in options:
            if off < 1e-9 or ranges[k] > off * self.pitch * (1.0 + 1e-6) + 1e-9:
                self.counts["rejoins"] += 1
                return self.go(node_of(oi, oj))
        return self.go(origin)                            # retrace the flight: free by construction

    def lattice_point(self, x: float, y: float) -> Point:
        return (self.start[0] + self.pitch * x, self.start[1] + self.pitch * y)

    def go(self, n: int) -> Action:
        self.node = n
        self.visited.add(n)
        return Action.move_to(self.point(n))

    # --- traps: plan over the memory ---------------------------------------------------------

    def box_needed(self) -> tuple[int, int, int, int]:
        """The lattice box the search must cover: all that is known, with a free ring round it."""
        ri, rj = ij_of(self.node)
        gi, gj = self.goal_ij
        lo_i, lo_j = min(0, ri, math.floor(gi) - 1), min(0, rj, math.floor(gj) - 1)
        hi_i, hi_j = max(0, ri, math.floor(gi) + 2), max(0, rj, math.floor(gj) + 2)
        bx = self.memory.box
        if bx is not None:
            lo_i, lo_j = min(lo_i, bx[0]), min(lo_j, bx[1])
            hi_i, hi_j = max(hi_i, bx[2]), max(hi_j, bx[3])
        return lo_i, lo_j, hi_i, hi_j

    def plan(self, obs: Observation, ranges: list[float], changes: tuple) -> Action:
        """One step over the memory: update D* Lite with what changed, then follow it."""
        need = self.box_needed()
        s = self.search
        inside = s is not None and (s.box[0] < need[0] and s.box[1] < need[1]
                                    and need[2] < s.box[2] and need[3] < s.box[3])
        if not inside:
            # (re)start D* Lite on a box with a margin: a ring that holds no known obstacle
            # changes neither connectivity nor octile lengths (project onto the box)
            reach = int(obs.max_range / self.pitch) + 2
            lo_i, lo_j, hi_i, hi_j = need
            grow = max(2 * reach, 16, (hi_i - lo_i) // 4, (hi_j - lo_j) // 4)
            box = (lo_i - grow, lo_j - grow, hi_i + grow, hi_j + grow)
            if s is not None:
                self.counts["expansions"] += s.expansions
            links = {n: (INF if n in self.blocked_links else c) for n, c in self.links.items()}
            s = self.search = Search(self.memory, box, links, self.goal_ij, self.node,
                                     round(AXIS * self.penalty / self.pitch))
            self.counts["searches"] += 1
        else:
            s.advance(self.node)
            if any(changes):
                s.change(*changes)
                self.counts["replans"] += 1
            s.compute()                                   # little to do when nothing changed
        here = s.start
        if s.cost_to_goal(here) == INF:
            return Action.give_up("the free region known to be connected to the robot is "
                                  "closed and does not hold the goal")
        if self.flights and self.node not in self.no_flight and obs.goal_range >= obs.max_range:
            # the way is open again: nothing known lengthens the lattice path from here, and
            # the goal ray is open (Eq. 3), so fly as in open space; once per lattice point
            i, j = ij_of(self.node)
            gi, gj = self.goal_ij
            if s.cost_to_goal(here) <= AXIS * octile(gi - i, gj - j) + DIAG:
                action = self.start_flight(obs)
                if action is not None:
                    return action
        step = self.best_step(s, here, obs.goal_bearing)
        k, nxt, cost = step
        if k < 0:                                         # only the goal link is left
            return Action.give_up("the goal is within a step but out of sight")
        if ranges[k] <= LEN[k] * self.pitch * (1.0 + TOL):
            # never happens: the memory update above has blocked this edge
            raise AssertionError("planned a move its own ray reads blocked")
        if self.any_angle:
            far = self.shortcut(s, here, k, nxt)
            if far is not None:
                self.counts["shortcut_moves"] += 1
                return self.go(far)
        self.counts["plan_moves"] += 1
        return self.go(s.global_of(nxt))

    def best_step(self, s: Search, here: int, theta_d: float, allowed=None):
        """argmin of c + g over the successors, ties to Eq. 4 (nearest the goal bearing)."""
        best, best_key = None, None
        for cost, k, t in s.successors(here):
            if cost == INF or (allowed is not None and (k < 0 or not allowed(k, t))):
                continue
            if k < 0:
                key = (cost, 0.0, 0)
            else:
                diff = (ANGLES[k] - theta_d) % _TWO_PI
                dev = min(diff, _TWO_PI - diff)
                key = (cost, round(dev, 9), 0 if diff <= math.pi + 1e-9 else 1)
            if best_key is None or key < best_key:
                best, best_key = (k, t, cost), key
        return best

    def shortcut(self, s: Search, here: int, k: int, nxt: int) -> int | None:
        """The farthest point of the plan that a certified straight segment reaches.

        This is the line-of-sight test of Theta* (Nash et al. 2007) used as
        A*'s post-smoothing along the current plan: the segment must lie, with
        its clearance margin, in lattice squares that the memory's free ray
        segments close off (``Memory.square_certified``).
        """
        mem = self.memory
        i0, j0 = ij_of(s.global_of(here))
        margin = self.clearance
        if not mem.segment_certified((i0, j0), (i0, j0), margin):
            return None                                   # the robot's own squares first
        far_nodes = max(2, int(self.lookahead * self.sensor_range / self.pitch))
        gi, gj = self.goal_ij
        best = None
        cur, first, straight = nxt, k, True
        for _ in range(far_nodes):
            if cur == s.GOAL or cur in s.open:
                break                                     # only consistent points of the plan
            ci, cj = ij_of(s.global_of(cur))
            st = self.best_step(s, cur, math.atan2(gj - cj, gi - ci) % _TWO_PI)
            if st is None or st[0] < 0 or st[1] in s.open:
                break
            cur = st[1]
            straight = straight and st[0] == first
            if straight:
                continue                                  # still one lattice line
            ti, tj = ij_of(s.global_of(cur))
            if not mem.segment_certified((i0, j0), (ti, tj), margin):
                break
            best = cur
        return None if best is None else s.global_of(best)
