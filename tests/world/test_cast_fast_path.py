"""The single-cell fast path of the polygon ray cast reads exactly what the cell walk reads."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from nspmr.kernels import rays as k
from nspmr.scenarios.generate import random_polygons


def walk(w, origin, dx, dy, tmax):
    """Each ray through the cell walk (_first_hit), as cast_rays does off the fast path."""
    g = w.grid
    out = np.empty(len(dx))
    stamp = int(g.mark[-1])
    for i in range(len(dx)):
        stamp += 1
        t = k._first_hit(origin[0], origin[1], dx[i], dy[i], tmax, g.ex1, g.ey1, g.ex2, g.ey2,
                         g.cell_start, g.cell_items, g.x0, g.y0, g.h, g.nx, g.ny, stamp, g.mark)
        out[i] = min(t, tmax)
    g.mark[-1] = stamp
    return out


@settings(max_examples=60, deadline=None)
@given(st.sampled_from([10, 100, 1000]), st.integers(0, 5), st.sampled_from([8, 72, 360]),
       st.floats(0.2, 3.0), st.integers(0, 2**32 - 1))
def test_fast_path_reads_what_the_walk_reads(n_obstacles, seed, rays, tmax, pick):
    scen = random_polygons(n_obstacles, seed=seed)
    w = scen.world()
    rng = np.random.default_rng(pick)
    (x0, y0), (x1, y1) = scen.bounds
    a = np.arange(rays) * (2 * math.pi / rays)
    dx, dy = np.cos(a), np.sin(a)
    for _ in range(20):
        origin = (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)))
        got = w.ray_distances(origin, dx, dy, tmax)
        assert np.array_equal(got, walk(w, origin, dx, dy, tmax))
