"""The world: geometry the robot cannot see in advance.

A world answers two queries, the distance along a ray and whether a move
collides (:class:`~nspmr.world.polygon.World`), at a cost that does not grow
with the obstacle count.  Backends: polygons (:mod:`.polygon`), occupancy
grids (:mod:`.grid`), moving obstacles (:mod:`.dynamic`); map loaders in
:mod:`.maps`; the compiled ray walks in :mod:`nspmr.kernels` (``rays``, ``grid``),
compiled (or loaded from numba's on-disk cache) the first time a world is built
(:mod:`.compiled`).  :mod:`.cache` builds every world, :mod:`.configspace` grows
it by the robot's radius.
"""

import importlib

_LAZY = {"EdgeGrid": "polygon", "PolygonWorld": "polygon", "World": "polygon",
         "polygon_edges": "polygon"}


def __getattr__(name: str):
    # PEP 562: the world's modules load on first use, so that importing a
    # subpackage above this one does not pull in numpy or the compiled kernels
    if name in _LAZY:
        return getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = ["EdgeGrid", "PolygonWorld", "World", "polygon_edges"]
