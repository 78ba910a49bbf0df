"""nspmr-m's memory: the lattice, its integer costs, and what the robot's own rays taught it.

See :mod:`nspmr.planners.nspmr_m` for the design and the measured reason of each decision.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

# the lattice directions, their lengths and the octile distance in its two units, from the
# one lattice module (ANGLES, SQRT2, LEN, INF: re-exported for the planner)
from ..lattice import ANGLES, AXIS, COST, DI, DIAG, DJ, SQRT2, octile, octile_cost  # noqa: F401
from ..lattice import LENGTH as LEN
from ..search.core import INF  # noqa: F401

_TWO_PI = 2.0 * math.pi
# The search counts in exact integers, micro lattice units, so that its keys tie exactly
# where they should (float round-off in D* Lite's key comparisons loses repairs).
# (AXIS, DIAG = 1_000_000, 1_414_214 in _lattice: DIAG >= sqrt(2) * AXIS, octile stays a norm)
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


#: per lattice ray k: (k, its length, DN[k], its edge-key stride, edge_key(n, k) - 4 n, DI[k], DJ[k])
_RAYS = tuple((k, LEN[k], DN[k], DN[k] * 4, k if k < 4 else DN[k] * 4 + k - 4, DI[k], DJ[k])
              for k in range(8))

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
        self.blocked: dict[int, float] = {}  # edge key -> when a ray last found an obstacle on it
        self.free_nodes: set[int] = {0}      # lattice points a ray swept or the robot stood on
        self.suspect: set[int] = set()       # far ends of blocked edges, not known free
        self.certified: set[int] = set()     # lattice squares (lower-left node) known free
        self.box: list[int] | None = None    # bounding box of the blocked edges' ends
        self.moved = False                   # a reading contradicted the memory: things move
        self.corners: set[int] = set()       # diagonal edges closed between two suspect points
        self.use_corners = True              # off once a verdict had to be checked without them

    def record(self, n: int, ranges: list[float], max_range: float, pitch: float,
               now: float = 0.0) -> tuple[list[int], dict[int, bool], list[int]]:
        """Store the 8 lattice readings taken at lattice point n at time ``now``.

        Returns the newly blocked edges, the points whose suspicion changed
        (a dict point -> True (now suspect) or False (swept free)) and the
        edges that were blocked and that a ray now sweeps free (something
        moved away: a contradiction, which sets ``moved``).  An edge found
        blocked again gets the new time (``forget`` ages it from there).
        """
        new_edges: list[int] = []
        hits: list[int] = []
        freed: list[int] = []
        swept_all: list[Iterable[int]] = [(n,)]
        free, blocked, free_nodes, suspect = self.free, self.blocked, self.free_nodes, self.suspect
        corners = self.corners
        free_nodes.add(n)
        ni, nj = ij_of(n)
        ends_i: list[int] = []                    # the lattice ends of the newly blocked edges,
        ends_j: list[int] = []                    # for the box (one update at the end)
        n4 = n * 4
        for k, lk, dn, stride, off, di, dj in _RAYS:
            rk = ranges[k]
            r = rk / pitch
            nf = int((r - TOL) / lk)              # edges 0 .. nf-1 end before the reading
            first = n4 + off                      # edge_key(n, k)
            if nf > 0:
                edges = range(first, first + nf * stride, stride)
                free.update(edges)
                if blocked and not blocked.keys().isdisjoint(edges):
                    for e in edges:
                        if e in blocked:          # blocked before, free now: it moved away
                            del blocked[e]
                            freed.append(e)
                swept = range(n + dn, n + (nf + 1) * dn, dn)
                free_nodes.update(swept)
                swept_all.append(swept)
            if rk < max_range:                    # an obstacle point: its edge is blocked
                e = first + nf * stride
                if e in free:                     # swept free before, blocked now: it came
                    self.moved = True
                if e not in blocked:
                    new_edges.append(e)
                    ai, aj = ni + nf * di, nj + nf * dj
                    ends_i += (ai, ai + di)
                    ends_j += (aj, aj + dj)
                blocked[e] = now
                if corners:
                    corners.discard(e)            # a ray touched it: a fact, not a guess
                # the cell it falls in: the lattice point just beyond it on the ray, unless
                # a diagonal ray meets the obstacle at the crossing of two diagonals, where
                # any of three points beyond may be the one touched
                if not (k % 2 and abs(r - (nf + 0.5) * SQRT2) < 1e-6):
                    hits.append(n + (nf + 1) * dn)
        if ends_i:
            self._grow_box_ij(min(ends_i), min(ends_j), max(ends_i), max(ends_j))
        if freed:
            self.moved = True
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
        if self.use_corners:
            for m, now_suspect in changes.items():
                self._corners_at(m, now_suspect, now, new_edges, freed)
        return new_edges, changes, freed

    def _corners_at(self, m: int, now_suspect: bool, now: float, new_edges: list[int],
                    freed: list[int]) -> None:
        """The corner rule: the diagonal edge that passes between two suspect points is closed.

        Two suspect points that are diagonal neighbours are two obstacle cells
        touching at a corner (a staircase wall on a grid map): the other
        diagonal of their square squeezes between them.  Closed, unless a ray
        has swept it free; reopened when either point is cleared.
        """
        for k in (1, 3, 5, 7):
            m2 = m + DN[k]
            a, b = m + DN[k - 1], m + DN[(k + 1) % 8]
            e = edge_key(a, DIR_OF[b - a])
            if now_suspect:
                if m2 in self.suspect and e not in self.free and e not in self.blocked:
                    self.blocked[e] = now
                    self.corners.add(e)
                    new_edges.append(e)
                    self._grow_box(a, b)
            elif e in self.corners:
                self.corners.discard(e)
                if self.blocked.pop(e, None) is not None:
                    freed.append(e)

    def drop_corners(self) -> list[int]:
        """Forget every corner closure (they are guesses); returns the edges reopened."""
        out = [e for e in self.corners if self.blocked.pop(e, None) is not None]
        self.corners.clear()
        self.use_corners = False
        return out

    def mark_suspect(self, m: int) -> bool:
        """An off-lattice ray's obstacle point falls in lattice cell m (72 rays): suspect it."""
        if m in self.free_nodes or m in self.suspect:
            return False
        self.suspect.add(m)
        return True

    def forget(self, now: float, after: float) -> list[int]:
        """Ageing for moving obstacles: unblock the edges not seen blocked for ``after`` s."""
        old = [e for e, t in self.blocked.items() if t < now - after and e not in self.corners]
        for e in old:
            del self.blocked[e]
        return old

    def _grow_box(self, a: int, b: int) -> None:
        (ai, aj), (bi, bj) = ij_of(a), ij_of(b)
        self._grow_box_ij(min(ai, bi), min(aj, bj), max(ai, bi), max(aj, bj))

    def _grow_box_ij(self, lo_i: int, lo_j: int, hi_i: int, hi_j: int) -> None:
        """Widen the box of the blocked edges' ends to hold [lo_i, hi_i] x [lo_j, hi_j]."""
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


