"""A compiled world loads its kernels when built and again when unpickled, and answers alike."""

import pickle

import numpy as np

from nspmr.world import compiled
from nspmr.world.grid import GridMap, GridWorld
from nspmr.world.polygon import PolygonWorld


def _worlds():
    blocked = np.zeros((20, 30), dtype=bool)
    blocked[5:9, 10:14] = True
    yield GridWorld(GridMap(blocked, resolution=0.5))
    yield PolygonWorld([((4.0, 4.0), (6.0, 4.0), (5.0, 7.0))], ((0.0, 0.0), (12.0, 10.0)))


def test_an_unpickled_world_loads_its_kernels_and_answers_as_the_original(monkeypatch):
    worlds = list(_worlds())
    loaded = []
    real = compiled.kernels.load
    monkeypatch.setattr(compiled.kernels, "load", lambda name: loaded.append(name) or real(name))
    a = np.linspace(0.0, 2 * np.pi, 32, endpoint=False)
    dx, dy = np.cos(a), np.sin(a)
    for w in worlds:
        loaded.clear()
        again = pickle.loads(pickle.dumps(w))
        assert loaded == [type(w).KERNELS]
        origin = (2.0, 2.0)
        assert np.array_equal(again.ray_distances(origin, dx, dy, 8.0),
                              w.ray_distances(origin, dx, dy, 8.0))
        for b in [(9.0, 3.0), (5.5, 5.0), (2.0, 9.5)]:
            assert again.collides(origin, b) == w.collides(origin, b)
    assert [type(w).KERNELS for w in worlds] == ["grid", "rays"]
