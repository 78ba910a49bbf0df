"""The world: geometry the robot cannot see in advance.

A world answers two queries, the distance along a ray and whether a move
collides (:class:`~nspmr.world.polygon.World`), at a cost that does not grow
with the obstacle count.  Backends: polygons (:mod:`.polygon`), occupancy
grids (:mod:`.grid`), moving obstacles (:mod:`.dynamic`); map loaders in
:mod:`.maps`; the compiled ray walks in ``_kernels`` and ``_grid_kernels``.
"""

from nspmr.world.polygon import EdgeGrid, PolygonWorld, World, polygon_edges

__all__ = ["EdgeGrid", "PolygonWorld", "World", "polygon_edges"]
