"""Compiled loops over the sensor ring for the Bug family's shared machinery (numba).

:mod:`nspmr.planners.bug.boundary` and the Bug planners state their geometry as
numpy expressions over the ring; on 72 rays most of their time went into
the overhead of a dozen small numpy calls per step.  Each function here is
one of those expressions as a single loop, computing the same floating-point
operations in the same order, so that every reading, every verdict and every
trajectory is unchanged (``tests/kernels/test_ring_kernels.py`` compares each with
its numpy form).  Sines and cosines are never taken here: the callers pass
numpy's, so that no value depends on which library computes them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_DI = np.array([1.0, 1.0, 0.0, -1.0, -1.0, -1.0, 0.0, 1.0])
_DJ = np.array([0.0, 1.0, 1.0, 1.0, 0.0, -1.0, -1.0, -1.0])


@njit(cache=True, error_model="numpy")
def clearances(ranges, cosa, sina, max_range, standoff, pitch, out):
    """``BoundaryFollower._clearances``: distance from each of the 8 lattice neighbours
    (at ``pitch``) to the polyline through neighbouring hits, into ``out``."""
    n = ranges.shape[0]
    # the seen surface: every hit as a point, and each hit joined to the next one
    # when they lie within the standoff of each other (the numpy form's segments)
    ax = np.empty(n)
    ay = np.empty(n)
    ex = np.empty(n)
    ey = np.empty(n)
    ee = np.empty(n)
    joined = np.zeros(n, dtype=np.bool_)
    hits = 0
    for i in range(n):
        if ranges[i] < max_range:
            ax[hits] = ranges[i] * cosa[i]
            ay[hits] = ranges[i] * sina[i]
            j = i + 1 if i + 1 < n else 0
            if ranges[j] < max_range:
                bx = ranges[j] * cosa[j]
                by = ranges[j] * sina[j]
                if math.hypot(bx - ax[hits], by - ay[hits]) <= standoff:
                    joined[hits] = True
                    ex[hits] = bx - ax[hits]
                    ey[hits] = by - ay[hits]
                    ee[hits] = ex[hits] * ex[hits] + ey[hits] * ey[hits]
            hits += 1
    if hits == 0:
        for k in range(8):
            out[k] = math.inf
        return
    for k in range(8):
        nx = _DI[k] * pitch
        ny = _DJ[k] * pitch
        best = math.inf
        for h in range(hits):
            # the hit itself (a degenerate segment: t = 0)
            dx = nx - (ax[h] + 0.0)
            dy = ny - (ay[h] + 0.0)
            d2 = dx * dx + dy * dy
            if d2 < best:
                best = d2
            if joined[h]:
                if ee[h] > 0:
                    t = ((nx - ax[h]) * ex[h] + (ny - ay[h]) * ey[h]) / ee[h]
                else:
                    t = 0.0
                t = min(max(t, 0.0), 1.0)
                dx = nx - (ax[h] + t * ex[h])
                dy = ny - (ay[h] + t * ey[h])
                d2 = dx * dx + dy * dy
                if d2 < best:
                    best = d2
        out[k] = math.sqrt(best)


@njit(cache=True, error_model="numpy")
def bumper(ranges, cosa, sina, max_range, ux, uy, standoff, inner, length):
    """The virtual bumper of ``goal_step`` along the unit direction (ux, uy).

    Returns (refused, length): refused when a point already within ``standoff``
    lies ahead within ``inner`` of the path, else ``length`` cut where the path
    comes within ``standoff`` of a seen point it passes within ``inner`` of.
    """
    inner2 = inner * inner
    s2 = standoff * standoff
    cut = math.inf
    found = False
    nan = False
    for i in range(ranges.shape[0]):
        r = ranges[i]
        if not r < max_range:
            continue
        along = r * (cosa[i] * ux + sina[i] * uy)      # projection on the direction
        across2 = max(r * r - along * along, 0.0)
        if not (along > 0 and across2 < inner2):
            continue
        if r < standoff:
            return True, length                        # would pass too near a point
        enter = along - math.sqrt(s2 - across2)
        if enter != enter:
            nan = True                                 # numpy's min would be nan: no cut
        elif not found or enter < cut:
            cut = enter
            found = True
    if found and not nan and cut < length:
        return False, cut
    return False, length


@njit(cache=True, error_model="numpy")
def _points(ranges, cosa, sina):
    """Every reading as a point relative to the robot (hit or not): (x, y) arrays."""
    n = ranges.shape[0]
    px = np.empty(n)
    py = np.empty(n)
    for i in range(n):
        px[i] = ranges[i] * cosa[i]
        py[i] = ranges[i] * sina[i]
    return px, py


@njit(cache=True, error_model="numpy")
def free_travel(ranges, cosa, sina, max_range, ux, uy, d, standoff, inner, near, length):
    """The cut of :func:`nspmr.planners.bug.boundary.free_travel` on ``length``; -1.0 for 0."""
    n = ranges.shape[0]
    px, py = _points(ranges, cosa, sina)
    # nxt[i]: hits i and i+1 are close enough to be one surface
    nxt = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        nxt[i] = (ranges[i] < max_range and ranges[j] < max_range
                  and math.hypot(px[j] - px[i], py[j] - py[i]) <= standoff)
    spacing = 2.0 * math.pi / n
    inner2 = inner * inner
    cut = math.inf
    found = False
    limit = d - near
    for i in range(n):
        r = ranges[i]
        if not r < max_range:
            continue
        along = r * (cosa[i] * ux + sina[i] * uy)
        across2 = max(r * r - along * along, 0.0)
        inside = r < standoff
        if inside and along > 0 and across2 < inner2:
            return -1.0
        # the end point of a seen surface: a missed corner may stand out by half a gap
        end = not (nxt[i] and nxt[i - 1 if i > 0 else n - 1])
        wide = standoff + (0.5 * r * spacing if end else 0.0)
        if not inside and along > 0 and across2 < wide * wide:
            enter = along - math.sqrt(wide * wide - across2)
            if enter < limit and (not found or enter < cut):
                cut = enter
                found = True
    if found and cut < length:
        return cut
    return length


@njit(cache=True, error_model="numpy")
def range_breaks(ranges, cosa, sina, max_range, gap, tolerance, out):
    """TangentBug's ``range_breaks``: out[i] when rays i and i+1 are in different intervals."""
    n = ranges.shape[0]
    px, py = _points(ranges, cosa, sina)
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        hi = ranges[i] < max_range
        hj = ranges[j] < max_range
        if hi != hj:
            out[i] = True                              # exactly one of them hits
            continue
        if not (hi and hj) or not math.hypot(px[j] - px[i], py[j] - py[i]) > gap:
            out[i] = False
            continue
        # the nearer point of the pair, its other neighbour, and the farther ray
        if ranges[i] <= ranges[j]:
            near, far, other = i, j, (i - 1) % n
        else:
            near, far, other = j, i, (j + 1) % n
        ex = px[near] - px[other]
        ey = py[near] - py[other]
        elen = math.hypot(ex, ey)
        fx = cosa[far]
        fy = sina[far]
        den = fx * ey - fy * ex
        t = (px[near] * ey - py[near] * ex) / den      # where the far ray meets the line
        lam = (px[near] * fy - py[near] * fx) / den
        off_line = abs(ex * (py[far] - py[near]) - ey * (px[far] - px[near])) / elen
        meets = abs(den) > 1e-12 * max(elen, 1e-300) and t > 0 and lam > 0
        if meets:
            continued = ranges[far] <= t + tolerance
        else:
            onward = (ex * (px[far] - px[near]) + ey * (py[far] - py[near])) > 0
            continued = onward and off_line <= tolerance
        continued = continued and ranges[other] < max_range and elen > 0
        out[i] = not continued


@njit(cache=True, error_model="numpy", inline="always")
def _free_length(ranges, cosa, sina, max_range, ux, uy, base, standoff, inner, ignore_within,
                 widen):
    """The bumper along one unit direction (ux, uy), starting from ``base``."""
    length = max(base, 0.0)
    blocked = False
    cut = math.inf
    for i in range(ranges.shape[0]):
        hr = ranges[i]
        if not (hr < max_range and hr >= ignore_within):
            continue
        hx = hr * cosa[i]
        hy = hr * sina[i]
        pad = widen * hr
        along = hx * ux + hy * uy
        across2 = max(hr * hr - along * along, 0.0)
        w = inner + pad
        if not (along > 0 and across2 < w * w):
            continue
        if hr < standoff:
            blocked = True
            continue
        reach = standoff + pad
        enter = along - math.sqrt(max(reach * reach - across2, 0.0))
        if enter < cut:
            cut = enter
    if blocked:
        return 0.0
    v = length if length <= cut else cut
    return max(v, 0.0)


@njit(cache=True, error_model="numpy")
def free_lengths(ranges, cosa, sina, max_range, ucos, usin, base, standoff, inner,
                 ignore_within, widen, out):
    """TangentBug's ``free_lengths``: the bumper along each direction (ucos, usin), into out."""
    for d in range(ucos.shape[0]):
        out[d] = _free_length(ranges, cosa, sina, max_range, ucos[d], usin[d], base[d],
                              standoff, inner, ignore_within, widen)


@njit(cache=True, error_model="numpy")
def free_disk(ranges, cosa, sina, max_range, goal_range, d, x, y, tx, ty, gcos, gsin,
              standoff, inner, limit, dist, zx, zy, front):
    """The arithmetic of TangentBug's ``free_disk`` over the ring and the goal ray (last).

    Fills ``dist``, ``zx``, ``zy`` and ``front`` (n + 1 entries each).
    """
    n = ranges.shape[0]
    widen = 2.0 * math.pi / n
    for k in range(n + 1):
        if k < n:
            reading = ranges[k]
            ux = cosa[k]
            uy = sina[k]
        else:
            reading = goal_range
            ux = gcos
            uy = gsin
        if reading < max_range:
            base = reading - standoff
        else:
            base = max_range - standoff
        if k == n and goal_range > d + 1e-9:
            base = d                                   # T is visible
        base = max(base, 0.0)
        proj = tx * ux + ty * uy
        t = min(max(proj, 0.0), base)
        bound = math.hypot(tx - t * ux, ty - t * uy)   # with the unbumpered length
        dist[k] = math.inf
        zx[k] = x
        zy[k] = y
        if bound < limit:
            length = _free_length(ranges, cosa, sina, max_range, ux, uy, base, standoff,
                                  inner, 0.0, widen)
            t = min(max(proj, 0.0), length)
            dist[k] = math.hypot(tx - t * ux, ty - t * uy)
            zx[k] = x + t * ux
            zy[k] = y + t * uy
        if reading < max_range:
            ahead = max(reading - standoff, 0.0)
            front[k] = math.hypot(tx - ahead * ux, ty - ahead * uy)
        else:
            front[k] = math.inf


@njit(cache=True, inline="always")
def _point_segment(px, py, ax, ay, bx, by):
    ex = bx - ax
    ey = by - ay
    ee = ex * ex + ey * ey
    if ee > 0:
        t = ((px - ax) * ex + (py - ay) * ey) / ee
    else:
        t = 0.0
    t = min(max(t, 0.0), 1.0)
    dx = px - (ax + t * ex)
    dy = py - (ay + t * ey)
    return math.sqrt(dx * dx + dy * dy)


@njit(cache=True, error_model="numpy")
def nearest(x, y, ax, ay, bx, by, cx, cy, limit, out):
    """VisBug's ``_View._nearest``: distance from each point to the nearest segment,
    over the segments nearer than ``limit`` to (cx, cy) (inf when there are none)."""
    m = ax.shape[0]
    keep = np.empty(m, dtype=np.int64)
    kept = 0
    for s in range(m):
        if _point_segment(cx, cy, ax[s], ay[s], bx[s], by[s]) < limit:
            keep[kept] = s
            kept += 1
    for p in range(x.shape[0]):
        best = math.inf
        for q in range(kept):
            s = keep[q]
            d = _point_segment(x[p], y[p], ax[s], ay[s], bx[s], by[s])
            if d < best:
                best = d
        out[p] = best


@njit(cache=True, error_model="numpy")
def view_verdicts(x, y, sector, px, py, sx0, sy0, sx1, sy1, ox0, oy0, ox1, oy1, mx, my,
                  spread, threshold, standoff, out):
    """VisBug's ``_View.verdicts`` (FREE 1, BLOCKED 0, UNKNOWN -1) for points (x, y).

    ``sector`` is each point's sector of the star polygon (numpy's arctan2);
    (mx, my) and ``spread`` are the points' centre and radius for the culling
    of :func:`nearest`.
    """
    k = x.shape[0]
    n = px.shape[0]
    clear = np.empty(k)
    opening = np.empty(k)
    nearest(x, y, sx0, sy0, sx1, sy1, mx, my, spread + threshold, clear)
    nearest(x, y, ox0, oy0, ox1, oy1, mx, my, spread + standoff, opening)
    for p in range(k):
        if clear[p] < threshold:
            out[p] = 0
            continue
        i = sector[p]
        j = (i + 1) % n
        ex = px[j] - px[i]
        ey = py[j] - py[i]
        inside = ex * (y[p] - py[i]) - ey * (x[p] - px[i]) > 0
        out[p] = 1 if inside and opening[p] >= standoff else -1
