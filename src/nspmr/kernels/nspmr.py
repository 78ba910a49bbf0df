"""The compiled twin of :class:`~nspmr.planners.nspmr.planner.NSPMR`'s decision (numba).

:mod:`nspmr.planners.nspmr.planner` is the reference: it reads like the paper, and
what it does is what NSPMR does.  This module decides exactly the same thing
(same direction, same step back, same verdict) for the planner's default
configuration (no ``forget_after``, no ``caution``; rules I-III and
``literal_eq3`` as set), compiled, so that a whole run can stay in one
compiled loop (:mod:`nspmr.sim.compiled`).  ``tests/kernels/test_nspmr_twin.py``
runs both on every built-in world and on dev-map rows and demands identical
trajectories.

Identical means bit for bit, so the twin copies Python's own arithmetic
where numba's differs:

* :func:`py_hypot` is CPython 3.11's ``math.hypot`` (``vector_norm``:
  exact squares by Dekker's product, a compensated sum, one correction
  step); numba calls the C library's ``hypot``, which differs in the last
  bit for about 1 pair in 500;
* :func:`py_round9` is Python's ``round(x, 9)`` (correctly rounded to 9
  decimals, ties to even, on the exact binary value), which Eq. 4's
  tie-break uses;
* float ``%`` in numba already follows Python (the sign of the divisor).

The state of the search lives in arrays and typed dicts: the lattice node,
the previous direction (rule I, -1 for none), a dict of used-direction
bitmasks per node (rule II), a dict of dead nodes (rule III) and the trail
of nodes to step back along.  A node (i, j) is the key ``i * 2**32 + j``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: direction k: lattice offset (DI[k], DJ[k]) at angle k * 45 deg (as in nspmr.py)
DI = np.array([1, 1, 0, -1, -1, -1, 0, 1], dtype=np.int64)
DJ = np.array([0, 1, 1, 1, 0, -1, -1, -1], dtype=np.int64)
_EPS = 1e-9
_TWO_PI = 2.0 * math.pi
_PI_EPS = math.pi + _EPS

# what act() returns besides a move
MOVED, GOAL, GIVE_UP_NO_RULE_III, GIVE_UP_EXHAUSTED = 0, 1, 2, 3


@njit(cache=True, inline="always")
def _split(a):
    # Dekker's split: a == hi + lo exactly, each half 26 bits wide
    c = 134217729.0 * a
    hi = c - (c - a)
    return hi, a - hi


@njit(cache=True, inline="always")
def _two_prod(x, y):
    """(p, e) with p = fl(x y) and p + e == x y exactly (Dekker 1971)."""
    p = x * y
    xh, xl = _split(x)
    yh, yl = _split(y)
    e = ((xh * yh - p) + xh * yl + xl * yh) + xl * yl
    return p, e


@njit(cache=True)
def py_hypot(x, y):
    """``math.hypot(x, y)`` exactly as CPython 3.11 computes it."""
    x = abs(x)
    y = abs(y)
    m = max(x, y)
    if math.isinf(m):
        return m
    if math.isnan(x) or math.isnan(y):
        return math.nan
    if m == 0.0:
        return m
    _, e = math.frexp(m)
    if e < -1021:
        return math.hypot(x, y)        # subnormal inputs: never met on a robot's scale
    scale = math.ldexp(1.0, -e)
    csum = 1.0
    frac1 = 0.0
    frac2 = 0.0
    for v in (x, y):
        v *= scale
        ph, pl = _two_prod(v, v)
        s = csum + ph
        frac2 += ph - (s - csum)
        csum = s
        frac1 += pl
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    ph, pl = _two_prod(-h, h)
    s = csum + ph
    frac2 += ph - (s - csum)
    csum = s
    frac1 += pl
    v = csum - 1.0 + (frac1 + frac2)
    h += v / (2.0 * h)
    return h / scale


@njit(cache=True)
def py_round9(x):
    """``round(x, 9)`` exactly as Python computes it, for 0 <= x < 2**22."""
    p, e = _two_prod(x, 1e9)           # x * 10**9 == p + e exactly
    r = math.floor(p)
    f = p - r                          # exact
    if f > 0.5 or (f == 0.5 and (e > 0.0 or (e == 0.0 and r % 2.0 == 1.0))):
        r += 1.0
    return r / 1e9


@njit(cache=True, inline="always")
def node_key(i, j):
    return i * 4294967296 + j


@njit(cache=True)
def choose(ranges, dist, theta_d, sensor_range, lens, angles, i, j, prev_dir, used_mask,
           dead, rule_i, rule_ii, rule_iii, literal_eq3):
    """``NSPMR.choose``: Eq. 4 over the valid directions after rules I-III; -1 if none."""
    need = min(sensor_range, dist)                     # Eq. 3, goal nearer than obstacle
    best = -1
    b_open = 0
    b_dev = 0.0
    b_ccw = 0
    for k in range(8):
        if rule_i and prev_dir >= 0 and k == (prev_dir + 4) % 8:
            continue                                   # rule I: no reversal
        if rule_ii and (used_mask >> k) & 1:
            continue                                   # rule II: used from here before
        if rule_iii and node_key(i + DI[k], j + DJ[k]) in dead:
            continue                                   # rule III: never re-enter a dead point
        r = ranges[k]
        if r <= lens[k] + _EPS:
            continue                                   # the step itself is blocked
        is_open = r >= need
        if literal_eq3 and not is_open:
            continue
        diff = (angles[k] - theta_d) % _TWO_PI
        ccw = 0 if diff <= _PI_EPS else 1              # tie-break: counter-clockwise first
        dev = py_round9(min(diff, _TWO_PI - diff))     # |theta_i - theta_d| of Eq. 4
        o = 0 if is_open else 1
        if best < 0 or o < b_open or (o == b_open and (dev < b_dev or (dev == b_dev
                                                                       and ccw < b_ccw))):
            best, b_open, b_dev, b_ccw = k, o, dev, ccw
    return best


@njit(cache=True)
def act(ranges, goal_range, px, py, gx, gy, sensor_range, lens, angles, state, used, dead,
        trail, rule_i, rule_ii, rule_iii, literal_eq3):
    """``NSPMR.act`` without caution and forgetting.

    ``state`` is int64 [i, j, prev_dir, trail length, open moves, passable moves,
    step backs]; ``trail`` is an (N, 2) int64 array of nodes.  Returns
    (what, direction): MOVED onto node (state[0], state[1]), GOAL (the last step
    onto the goal), or a give-up code; ``trail`` may come back reallocated, so
    the caller takes it from the third value.
    """
    dist = py_hypot(gx - px, gy - py)
    if dist <= lens[1] + _EPS and goal_range > dist + _EPS:
        return GOAL, -1, trail                         # last step onto the goal
    theta_d = math.atan2(gy - py, gx - px) % _TWO_PI   # Eq. 2
    i = state[0]
    j = state[1]
    key = node_key(i, j)
    used_mask = used.get(key, 0)
    k = choose(ranges, dist, theta_d, sensor_range, lens, angles, i, j, state[2], used_mask,
               dead, rule_i, rule_ii, rule_iii, literal_eq3)
    if k >= 0:
        if rule_ii:
            used[key] = used_mask | (1 << k)
        if ranges[k] >= min(sensor_range, dist):
            state[4] += 1
        else:
            state[5] += 1
        i += DI[k]
        j += DJ[k]
        n = state[3]
        if n == trail.shape[0]:
            bigger = np.empty((2 * n, 2), dtype=np.int64)
            for r in range(n):                         # a loop, not bigger[:n] = trail: the
                bigger[r, 0] = trail[r, 0]             # slice's shape check alone costs ~3 s
                bigger[r, 1] = trail[r, 1]             # of compilation (its error message)
            trail = bigger
        trail[n, 0] = i
        trail[n, 1] = j
        state[0], state[1], state[2], state[3] = i, j, k, n + 1
        return MOVED, k, trail
    if not rule_iii:
        return GIVE_UP_NO_RULE_III, -1, trail
    n = state[3]
    if n <= 1:
        return GIVE_UP_EXHAUSTED, -1, trail            # rule III past the start
    # rule III: step back along the own trajectory and mark this point dead
    bi = trail[n - 2, 0]
    bj = trail[n - 2, 1]
    k_back = -1
    for kk in range(8):
        if DI[kk] == bi - i and DJ[kk] == bj - j:
            k_back = kk
    dead[key] = 1
    state[0], state[1], state[2], state[3] = bi, bj, k_back, n - 1
    state[6] += 1
    return MOVED, k_back, trail
