"""The search box's edge rule, one function for the readable and the compiled search.

Plain Python that numba can compile: the readable planners (:mod:`nspmr.planners.search.graph`)
call it as it is, and :mod:`nspmr.kernels.search_graph` registers it with numba
(``register_jitable``), so that the compiled twin runs the very same lines.  This module
imports no numba, so a readable planner never loads it.
"""

from __future__ import annotations

# the directions (bits k = 0..7, k * 45 degrees) that leave a cell east, west, north, south
EAST = 1 << 7 | 1 << 0 | 1 << 1
WEST = 1 << 3 | 1 << 4 | 1 << 5
NORTH = 1 << 1 | 1 << 2 | 1 << 3
SOUTH = 1 << 5 | 1 << 6 | 1 << 7


def box_mask(m: int, i: int, j: int, i0: int, j0: int, i1: int, j1: int) -> int:
    """The directions of ``m`` that stay inside the box [i0, i1] x [j0, j1] from cell (i, j).

    0 when (i, j) is outside the box (it is no vertex); ``m`` itself inside the box's ring.
    """
    if not (i0 < i < i1 and j0 < j < j1):
        # on the box's ring or outside it: drop the directions that leave the box
        if not (i0 <= i <= i1 and j0 <= j <= j1):
            return 0
        if i == i1:
            m &= ~EAST
        if i == i0:
            m &= ~WEST
        if j == j1:
            m &= ~NORTH
        if j == j0:
            m &= ~SOUTH
    return m
