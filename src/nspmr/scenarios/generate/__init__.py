"""Seeded generators of trap worlds, random clutter, indoor floors and moving obstacles.

Every generator returns a :class:`~nspmr.scenarios.spec.Scenario` whose start and
goal lie in free space.  Walls are thin rectangles that overlap at joints, so
that no two of them meet only at a corner (a zero-width gap that a point
robot could never pass, since touching counts as a collision).

Every count a generator takes (obstacles, cups, turns, maze cells, rooms,
moving boxes) is a whole number of at most ``nspmr.core.limits.MAX_GENERATED``
(``MAX_MOVERS`` for moving boxes), every seed one in [0, 2^64 - 1], and the
world's bounds stay within the coordinate limit: a generator's work is bounded
whatever it is asked, and a bad argument raises :class:`~nspmr.core.errors.InputError` naming it.

The families: :mod:`.traps` (cups, spiral, maze, walled goal), :mod:`.clutter`
(random triangles and polygons), :mod:`.rooms` (the office, indoor floors),
:mod:`.moving` (moving obstacles); :mod:`.common` holds what they share.
:data:`SUITES` maps a suite name (``nspmr bench --suite``) to its seeded
generator.
"""

from __future__ import annotations

from collections.abc import Callable

from nspmr.scenarios.generate.clutter import random_polygons, triangles
from nspmr.scenarios.generate.common import wall
from nspmr.scenarios.generate.moving import corridor, crossing, dynamic_world, paper1_dynamic
from nspmr.scenarios.generate.rooms import indoor, office
from nspmr.scenarios.generate.traps import cup_row, maze, spiral, trap_world, u_cup, walled_goal
from nspmr.scenarios.spec import Scenario

#: a suite's name and the generator of its world for one seed
SUITES: dict[str, Callable[[int], Scenario]] = {
    "indoor": indoor,
    "random": lambda seed: random_polygons(40, seed=seed, density=0.12),
    "traps": trap_world,
    "dynamic": dynamic_world,
}

__all__ = ["SUITES", "corridor", "crossing", "cup_row", "dynamic_world", "indoor", "maze",
           "office", "paper1_dynamic", "random_polygons", "spiral", "trap_world", "triangles",
           "u_cup", "wall", "walled_goal"]
