"""The any-angle grid optimum's kernels: the readable text of :mod:`nspmr.kernels.sight`, compiled.

Line of sight, the corner graph build, visible corners and A* are written once, in
:mod:`nspmr.kernels.sight`, as plain Python in numba's subset; the readable optimum
(:mod:`nspmr.evaluation.grid_optimum`, ``NSPMR_REFERENCE=1``) runs them as they are, and
this module compiles them: the helpers with ``register_jitable`` (so that a compiled
caller compiles them too, and a Python caller still runs Python), the entry points with
``njit``.  ``tests/evaluation/test_grid_optimum.py`` demands identical results.
"""

from __future__ import annotations

from numba import njit
from numba.extending import register_jitable

from . import sight

for _helper in (sight.blocked_at, sight.supporting, sight.heap_less, sight.vertex_ok,
                sight.line_of_sight, sight.heap_push, sight.heap_pop):
    register_jitable(_helper)

line_of_sight = njit(cache=True)(sight.line_of_sight)
build_rows = njit(cache=True)(sight.build_rows)
visible_corners = njit(cache=True)(sight.visible_corners)
astar = njit(cache=True)(sight.astar)
