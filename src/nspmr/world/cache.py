"""The one way to build a world, once per geometry: a small cache keyed on the content.

Building a :class:`~nspmr.world.polygon.PolygonWorld` buckets every obstacle
edge (about 80 ms for 1,000 polygons) and a :class:`~nspmr.world.grid.GridWorld`
copies its grid; a sweep runs many rows on one geometry (every ``.scen`` row
of a MovingAI map, every planner on one world), so :func:`world_for` keeps
the static worlds it built and hands the same one to every run whose
geometry is equal.

* The key is a digest of the content: for polygons, every vertex (as
  float64 bytes), the polygon sizes and the bounds; for a grid, its blocked
  cells, shape, resolution and origin.  Equal geometry gives an equal key
  whatever object holds it, so every row of one map file shares one world.
  An identity fast path skips the digest when the very same obstacle tuple
  or grid object comes again (the cache then holds a reference to it, so its
  ``id`` cannot be reused while the entry lives).
* Same answers: a static world's queries depend only on its geometry (the
  edge-bucket's de-duplication stamp only grows), so a reused world answers
  every query exactly as a new one would.  Moving obstacles are wrapped
  around the cached static part anew for each run.
* Bounded: at most :data:`MAX_WORLDS` static worlds per thread, least
  recently used first out.  The cache is per thread (a world's query
  scratch space must not be shared by two runs at once) and so per process.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from collections.abc import Sequence

import numpy as np

from nspmr.core.errors import ScenarioError
from nspmr.world.dynamic import DynamicWorld
from nspmr.world.grid import GridMap, GridWorld
from nspmr.world.polygon import PolygonWorld

#: the most static worlds one thread keeps (least recently used first out)
MAX_WORLDS = 8

_local = threading.local()
_size = MAX_WORLDS


def set_cache_size(n: int) -> None:
    """Keep at most ``n`` static worlds per thread; 0 turns the cache off (and empties it)."""
    global _size
    if not isinstance(n, int) or isinstance(n, bool) or n < 0:
        raise ValueError(f"the world cache size must be a whole number >= 0, got {n!r}")
    _size = n
    clear_cache()


def clear_cache() -> None:
    """Forget every cached world of this thread."""
    _local.__dict__.clear()


def cache_info() -> dict:
    """This thread's counts: ``hits``, ``misses``, ``size`` and ``max_size``."""
    st = _state()
    return {"hits": st["hits"], "misses": st["misses"], "size": len(st["worlds"]),
            "max_size": _size}


def _state() -> dict:
    d = _local.__dict__
    if "worlds" not in d:
        d.update(worlds=OrderedDict(), ids={}, hits=0, misses=0)
    return d


def _digest_polygons(obstacles: Sequence, bounds) -> tuple:
    h = hashlib.blake2b(digest_size=20)
    sizes = np.fromiter((len(p) for p in obstacles), dtype=np.int64, count=len(obstacles))
    h.update(sizes.tobytes())
    if len(obstacles):
        flat = np.asarray([c for poly in obstacles for p in poly for c in p], dtype=np.float64)
        h.update(flat.tobytes())
    h.update(np.asarray(bounds if bounds is not None else [], dtype=np.float64).tobytes())
    return ("polygons", bounds is not None, h.hexdigest())


def _digest_grid(grid: GridMap) -> tuple:
    h = hashlib.blake2b(digest_size=20)
    blocked = np.ascontiguousarray(grid.blocked, dtype=np.bool_)
    h.update(blocked.tobytes())
    return ("grid", blocked.shape, float(grid.resolution),
            (float(grid.origin[0]), float(grid.origin[1])), h.hexdigest())


def static_world(obstacles: Sequence = (), bounds=None, grid: GridMap | None = None,
                 radius: float = 0.0, source: str = "world"):
    """The static world of this geometry, its obstacles grown by ``radius`` (cached).

    Parameters
    ----------
    obstacles, bounds : polygons and walls, used when ``grid`` is None
    grid : GridMap or None
        An occupancy grid; it wins over the polygons.
    radius : float
        The robot's radius: the world is then the configuration space of its
        centre (:mod:`nspmr.world.configspace`).
    source : str
        Names the scenario in the error when the robot does not fit.

    Raises
    ------
    ScenarioError
        When the robot does not fit between the bounds.
    """
    if _size == 0:
        return _build(obstacles, bounds, grid, radius, source)
    st = _state()
    holder = grid if grid is not None else obstacles
    known = st["ids"].get(id(holder))
    if known is not None and known[0] is holder and (grid is not None or known[1] == bounds):
        key = known[2]
    else:
        key = _digest_grid(grid) if grid is not None else _digest_polygons(obstacles, bounds)
    ids = st["ids"]
    ids[id(holder)] = (holder, bounds, key)
    while len(ids) > 4 * _size:                      # bounded too: the oldest first out
        ids.pop(next(iter(ids)))
    key = (key, float(radius))
    worlds = st["worlds"]
    world = worlds.get(key)
    if world is not None:
        st["hits"] += 1
        worlds.move_to_end(key)
    else:
        st["misses"] += 1
        world = _build(obstacles, bounds, grid, radius, source)
        worlds[key] = world
        while len(worlds) > _size:
            worlds.popitem(last=False)
    return world


def _build(obstacles, bounds, grid, radius: float, source: str):
    if radius <= 0:
        return GridWorld(grid) if grid is not None else PolygonWorld(obstacles, bounds)
    from nspmr.world import configspace as cs

    if grid is not None:
        return GridWorld(cs.inflate_grid(grid, radius))
    if bounds is not None:
        bounds = cs.shrink_bounds(bounds, radius)
        if bounds is None:
            raise ScenarioError(source, "robot.radius", f"{radius:g} m: the robot does not "
                                "fit between the bounds")
    return PolygonWorld(cs.rings(cs.grow_polygons(obstacles, radius)), bounds)


def world_for(obstacles: Sequence = (), bounds=None, grid: GridMap | None = None,
              dynamic_obstacles: Sequence = (), radius: float = 0.0, source: str = "world"):
    """The world a run's centre moves in: the cached static world (grown by ``radius``),
    with any moving obstacles (grown too) around it.  The one way nspmr builds a world."""
    static = static_world(obstacles, bounds, grid, radius, source)
    if dynamic_obstacles:
        moving = [m.grown(radius) for m in dynamic_obstacles] if radius > 0 \
            else list(dynamic_obstacles)
        return DynamicWorld(static, moving)
    return static
