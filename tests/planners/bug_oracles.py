"""The numpy statements of the Bug family's compiled ring loops: the oracles of their twins.

Each function here states, as numpy array expressions, what one of the
compiled loops of :mod:`nspmr.kernels.ring` computes for the Bug planners
(the bumper of motion to goal, the follower's clearances, TangentBug's
discontinuities, free lengths and free disk, VisBug's verdicts).  They are
not shipped: the planners always call the compiled loops, and
``tests/kernels/test_ring_kernels.py`` demands that each loop gives exactly
what its statement here gives (the same floating-point operations in the
same order).
"""

from __future__ import annotations

import math

import numpy as np

from nspmr.core.observation import Observation, Point
from nspmr.planners.bug.ltg import hit_offsets
from nspmr.planners.bug.motion import ring_trig
from nspmr.planners.bug.visbug import BLOCKED, FREE, UNKNOWN, _View
from nspmr.planners.lattice import DI, DJ

# ---------------------------------------------------------------- motion to goal

def goal_step_reference(obs: Observation, step: float, standoff: float,
                        inner: float | None = None,
                        min_progress: float | None = None) -> Point | None:
    """:func:`nspmr.planners.bug.motion.goal_step` in numpy: the bumper as array expressions."""
    d = obs.goal_distance
    if d == 0.0:
        return None
    inner = standoff if inner is None else inner
    x, y = obs.position
    gx, gy = obs.goal
    ux, uy = (gx - x) / d, (gy - y) / d
    free = obs.goal_range if obs.goal_range < obs.max_range else math.inf
    if free > d + 1e-9:
        length = min(step, d)
    else:
        length = min(step, free - standoff)
    if d > standoff + step:
        hit = obs.ranges < obs.max_range
        if hit.any():
            r = obs.ranges[hit]
            a = obs.angles[hit]
            along = r * (np.cos(a) * ux + np.sin(a) * uy)   # projection on the goal direction
            across2 = np.maximum(r * r - along * along, 0.0)
            near = across2 < inner * inner             # the path would pass within inner
            inside = r < standoff
            if np.any(inside & (along > 0) & near):
                return None                            # would pass too near a point
            ahead = ~inside & (along > 0) & near
            if ahead.any():
                enter = along[ahead] - np.sqrt(standoff * standoff - across2[ahead])
                length = min(length, float(enter.min()))
    if length < (0.25 * step if min_progress is None else min_progress):
        return None
    if length >= d:
        return (gx, gy)
    return (x + length * ux, y + length * uy)


def free_travel_reference(obs: Observation, standoff: float, inner: float, near: float) -> float:
    """:func:`nspmr.planners.bug.motion.free_travel` in numpy."""
    d = obs.goal_distance
    if d == 0.0:
        return 0.0
    if obs.goal_range > d + 1e-9:
        length = d                                     # the goal ray sees the goal
    else:
        length = obs.goal_range - standoff             # an obstacle, or the range, on the ray
    hit = obs.ranges < obs.max_range
    if hit.any() and d > near:
        ux = (obs.goal[0] - obs.position[0]) / d
        uy = (obs.goal[1] - obs.position[1]) / d
        # the end points of each seen surface (a hit whose neighbouring ray sees nothing, or
        # something more than a standoff away from it): beyond them, between two rays, a
        # corner the scan missed can stand out by up to half the gap between the rays
        px, py = obs.ranges * np.cos(obs.angles), obs.ranges * np.sin(obs.angles)
        nxt = hit & np.roll(hit, -1) & (np.hypot(np.roll(px, -1) - px, np.roll(py, -1) - py)
                                        <= standoff)
        end = hit & ~(nxt & np.roll(nxt, 1))
        r = obs.ranges[hit]
        a = obs.angles[hit]
        along = r * (np.cos(a) * ux + np.sin(a) * uy)
        across2 = np.maximum(r * r - along * along, 0.0)
        inside = r < standoff
        if np.any(inside & (along > 0) & (across2 < inner * inner)):
            return 0.0
        wide = standoff + np.where(end[hit], 0.5 * r * (2.0 * math.pi / len(obs.angles)), 0.0)
        ahead = ~inside & (along > 0) & (across2 < wide * wide)
        if ahead.any():
            enter = along[ahead] - np.sqrt(wide[ahead] ** 2 - across2[ahead])
            # once within `near` of the goal, motion to goal heeds the goal ray only
            enter = enter[enter < d - near]
            if enter.size:
                length = min(length, float(enter.min()))
    return max(0.0, length)


# ---------------------------------------------------------------- boundary following

def clearances_reference(obs: Observation, standoff: float, pitch: float) -> np.ndarray:
    """``BoundaryFollower._clearances`` in numpy: each lattice neighbour's distance to the surface."""
    hit = obs.ranges < obs.max_range
    if not hit.any():
        return np.full(8, np.inf)
    c, s = np.cos(obs.angles), np.sin(obs.angles)
    px, py = obs.ranges * c, obs.ranges * s
    qx, qy = np.roll(px, -1), np.roll(py, -1)
    joined = hit & np.roll(hit, -1) & (np.hypot(qx - px, qy - py) <= standoff)
    # segments: joined pairs, plus every hit as a degenerate segment
    ax = np.concatenate([px[joined], px[hit]])
    ay = np.concatenate([py[joined], py[hit]])
    bx = np.concatenate([qx[joined], px[hit]])
    by = np.concatenate([qy[joined], py[hit]])
    nx = (np.array(DI, dtype=float) * pitch)[:, None]
    ny = (np.array(DJ, dtype=float) * pitch)[:, None]
    ex, ey = bx - ax, by - ay
    ee = ex * ex + ey * ey
    t = np.where(ee > 0, ((nx - ax) * ex + (ny - ay) * ey) / np.where(ee > 0, ee, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    dx, dy = nx - (ax + t * ex), ny - (ay + t * ey)
    return np.sqrt((dx * dx + dy * dy).min(axis=1))


# ---------------------------------------------------------------- TangentBug

def range_breaks_reference(obs: Observation, gap: float, tolerance: float) -> np.ndarray:
    """:func:`nspmr.planners.bug.ltg.range_breaks` in numpy."""
    n = len(obs.ranges)
    r = obs.ranges
    hit, px, py = hit_offsets(obs)
    i = np.arange(n)
    j = (i + 1) % n
    one = hit[i] != hit[j]
    both = hit[i] & hit[j]
    far_apart = np.hypot(px[j] - px[i], py[j] - py[i]) > gap
    # the nearer point of the pair, its other neighbour, and the farther ray
    near_is_i = r[i] <= r[j]
    near = np.where(near_is_i, i, j)
    far = np.where(near_is_i, j, i)
    other = np.where(near_is_i, (i - 1) % n, (j + 1) % n)
    ex, ey = px[near] - px[other], py[near] - py[other]      # the surface, onwards
    elen = np.hypot(ex, ey)
    fx, fy = np.cos(obs.angles[far]), np.sin(obs.angles[far])
    den = fx * ey - fy * ex
    with np.errstate(invalid="ignore", divide="ignore"):
        t = (px[near] * ey - py[near] * ex) / den           # where the far ray meets the line
        lam = (px[near] * fy - py[near] * fx) / den
        off_line = np.abs(ex * (py[far] - py[near]) - ey * (px[far] - px[near])) / elen
    meets = (np.abs(den) > 1e-12 * np.maximum(elen, 1e-300)) & (t > 0) & (lam > 0)
    onward = (ex * (px[far] - px[near]) + ey * (py[far] - py[near])) > 0
    continued = np.where(meets, r[far] <= t + tolerance, onward & (off_line <= tolerance))
    continued &= hit[other] & (elen > 0)
    return one | (both & far_apart & ~continued)


def free_lengths_reference(obs: Observation, angles: np.ndarray, base: np.ndarray,
                 standoff: float, inner: float, ignore_within: float = 0.0,
                 widen: float = 0.0) -> np.ndarray:
    """:func:`nspmr.planners.bug.ltg.free_lengths` in numpy."""
    hit, px, py = hit_offsets(obs)
    length = np.maximum(np.asarray(base, dtype=float), 0.0)
    hit &= obs.ranges >= ignore_within
    if not hit.any() or len(length) == 0:
        return length
    hx, hy = px[hit], py[hit]
    hr = obs.ranges[hit]
    pad = (widen * hr)[None, :]
    ux, uy = np.cos(angles)[:, None], np.sin(angles)[:, None]
    along = hx[None, :] * ux + hy[None, :] * uy
    across2 = np.maximum(hr[None, :] ** 2 - along * along, 0.0)
    near = (along > 0) & (across2 < (inner + pad) ** 2)
    inside = (hr < standoff)[None, :]
    blocked = (inside & near).any(axis=1)
    ahead = ~inside & near
    reach2 = (standoff + pad) ** 2
    enter = np.where(ahead, along - np.sqrt(np.maximum(reach2 - across2, 0.0)), np.inf)
    length = np.minimum(length, enter.min(axis=1))
    length[blocked] = 0.0
    return np.maximum(length, 0.0)


def reach_reference(obs: Observation, goal: Point, standoff: float, pitch: float, limit: float
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`nspmr.planners.bug.ltg.reach` in numpy (``inner`` = s less a third of a pitch)."""
    n = len(obs.ranges)
    x, y = obs.position
    tx, ty = goal[0] - x, goal[1] - y
    d = obs.goal_distance
    big_r = obs.max_range
    s = standoff
    angles = np.append(obs.angles, obs.goal_bearing)
    reading = np.append(obs.ranges, obs.goal_range)
    base = np.where(reading < big_r, reading - s, big_r - s)
    if obs.goal_range > d + 1e-9:
        base[n] = d                                      # T is visible
    base = np.maximum(base, 0.0)
    cosa, sina = ring_trig(obs.angles)
    gb = np.array([obs.goal_bearing])
    ux, uy = np.append(cosa, np.cos(gb)), np.append(sina, np.sin(gb))
    proj = tx * ux + ty * uy
    t = np.clip(proj, 0.0, base)
    bound = np.hypot(tx - t * ux, ty - t * uy)           # with the unbumpered length
    dist = np.full(n + 1, np.inf)
    zx = np.full(n + 1, x)
    zy = np.full(n + 1, y)
    need = bound < limit
    if need.any():
        # widened by the ray spacing, so that a corner missed between two
        # rays does not stop the leave on its ray
        length = free_lengths_reference(obs, angles[need], base[need], s, s - pitch / 3.0,
                                        widen=2.0 * math.pi / n)
        t = np.clip(proj[need], 0.0, length)
        dist[need] = np.hypot(tx - t * ux[need], ty - t * uy[need])
        zx[need] = x + t * ux[need]
        zy[need] = y + t * uy[need]
    seen = reading < big_r
    ahead = np.maximum(reading - s, 0.0)
    front = np.where(seen, np.hypot(tx - ahead * ux, ty - ahead * uy), np.inf)
    return dist, zx, zy, front


# ---------------------------------------------------------------- VisBug

def point_segment_distances(px, py, ax, ay, bx, by) -> np.ndarray:
    """Distance from each point (rows) to each segment (columns)."""
    px = px[:, None]
    py = py[:, None]
    ex, ey = bx - ax, by - ay
    ee = ex * ex + ey * ey
    t = np.where(ee > 0, ((px - ax) * ex + (py - ay) * ey) / np.where(ee > 0, ee, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    dx, dy = px - (ax + t * ex), py - (ay + t * ey)
    return np.sqrt(dx * dx + dy * dy)


def verdicts_reference(view: _View, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """VisBug's ``_View.verdicts`` in numpy: FREE, BLOCKED or UNKNOWN for each point."""
    out = np.full(len(x), UNKNOWN)
    clear = nearest_reference(x, y, view.sx0, view.sy0, view.sx1, view.sy1,
                                    view.threshold)
    blocked = clear < view.threshold
    out[blocked] = BLOCKED
    # inside the star polygon: on the robot's side of the edge of its sector
    step = 2.0 * math.pi / view.n
    i = np.floor((np.arctan2(y, x) % (2.0 * math.pi)) / step).astype(int) % view.n
    j = (i + 1) % view.n
    ex, ey = view.px[j] - view.px[i], view.py[j] - view.py[i]
    inside = ex * (y - view.py[i]) - ey * (x - view.px[i]) > 0
    opening = nearest_reference(x, y, view.ox0, view.oy0, view.ox1, view.oy1,
                                      view.standoff)
    out[~blocked & inside & (opening >= view.standoff)] = FREE
    return out


def nearest_reference(x, y, ax, ay, bx, by, reach: float) -> np.ndarray:
    """VisBug's ``_View._nearest`` in numpy: distance to the nearest segment, up to ``reach``."""
    if ax.size == 0:
        return np.full(len(x), np.inf)
    # only segments within reach of the points' bounding circle can matter
    cx, cy = float(x.mean()), float(y.mean())
    spread = float(np.hypot(x - cx, y - cy).max())
    near = point_segment_distances(np.array([cx]), np.array([cy]), ax, ay, bx, by)[0] \
        < spread + reach
    if not near.any():
        return np.full(len(x), np.inf)
    return point_segment_distances(x, y, ax[near], ay[near], bx[near], by[near]).min(1)
