"""Motion to goal with a virtual bumper: the straight moves every Bug planner shares.

Bug1, Bug2 and their descendants (Lumelsky & Stepanov 1987; Kamon & Rivlin
1997; Kamon, Rivlin & Rimon 1998; Lumelsky & Skewis 1990) move straight at
the goal between two episodes of boundary following.  The sources assume a
point robot that touches obstacles; ours keeps a standoff s from every
obstacle point its scan sees.  :func:`goal_step` is that move, one step long;
:func:`free_travel` is the same bumper applied to the whole goal ray (how far
motion to goal could go from here by this scan, DistBug's F read for a robot
with a standoff).

Both are numpy expressions over the sensor ring compiled as one loop each
(:mod:`nspmr.kernels.ring`, loaded on first use by :func:`ring_kernels`), with
numpy's sines and cosines passed in (:func:`ring_trig`), so that no value
depends on the library that computes them.  Their numpy statements are the
test oracles of ``tests/kernels/test_ring_kernels.py``.
"""

from __future__ import annotations

import math
from types import ModuleType

import numpy as np

from nspmr import kernels
from nspmr.core.observation import Observation, Point

_TRIG: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}


def ring_kernels() -> ModuleType:
    """The compiled ring loops (:mod:`nspmr.kernels.ring`), loaded on first use."""
    return kernels.load("ring")


def ring_trig(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """numpy's cos and sin of a ring's angles, computed once per (read-only) ring array."""
    if angles.flags.writeable:
        return np.cos(angles), np.sin(angles)
    got = _TRIG.get(id(angles))
    if got is None or got[0] is not angles:
        if len(_TRIG) > 64:
            _TRIG.clear()
        got = (angles, np.cos(angles), np.sin(angles))
        _TRIG[id(angles)] = got
    return got[1], got[2]


def distance(a: Point, b: Point) -> float:
    """The Euclidean distance between two points."""
    return math.hypot(b[0] - a[0], b[1] - a[1])


def segment_intersection(p: Point, q: Point, a: Point, b: Point) -> Point | None:
    """The point where closed segments pq and ab meet (None if they don't, or are parallel)."""
    rx, ry = q[0] - p[0], q[1] - p[1]
    sx, sy = b[0] - a[0], b[1] - a[1]
    denom = rx * sy - ry * sx
    if abs(denom) < 1e-15 * (abs(rx * sy) + abs(ry * sx) + 1e-300):
        return None
    wx, wy = a[0] - p[0], a[1] - p[1]
    t = (wx * sy - wy * sx) / denom
    u = (wx * ry - wy * rx) / denom
    if -1e-12 <= t <= 1.0 + 1e-12 and -1e-12 <= u <= 1.0 + 1e-12:
        return (p[0] + t * rx, p[1] + t * ry)
    return None


def goal_step(obs: Observation, step: float, standoff: float,
              inner: float | None = None, min_progress: float | None = None) -> Point | None:
    """Motion to goal: a straight step towards the goal, or None at a hit point.

    The step is at most ``step`` long and lands exactly on the goal when it is
    nearer.  A virtual bumper keeps the robot clear of the obstacle points the
    scan sees: a point that the straight path would pass within ``inner``
    (default: the standoff) stops the robot where it would come within
    ``standoff`` of it, or at once if it is nearer than that already; a point
    the path passes farther than ``inner`` away does not stop it.  The step is
    refused (None: this is a hit point) when it would gain less than
    ``min_progress`` (default: a quarter of a step).  Within ``standoff + step``
    of the goal only the goal ray counts, so that a goal near a wall can still
    be reached.

    Parameters
    ----------
    obs : Observation
        This step's scan.
    step : float
        The longest step (m).
    standoff : float
        How near an obstacle point the robot may come (m).
    inner : float, optional
        Points the path passes farther away than this do not stop it (m).
    min_progress : float, optional
        The least gain a step must make (m).

    Returns
    -------
    (float, float) or None
        Where the step ends, or None: a hit point.
    """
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
        # the bumper, as one compiled loop over the ring
        cosa, sina = ring_trig(obs.angles)
        refused, length = ring_kernels().bumper(obs.ranges, cosa, sina, float(obs.max_range),
                                                ux, uy, float(standoff), float(inner),
                                                float(length))
        if refused:
            return None                                # would pass too near a point
    if length < (0.25 * step if min_progress is None else min_progress):
        return None
    if length >= d:
        return (gx, gy)
    return (x + length * ux, y + length * uy)


def free_travel(obs: Observation, standoff: float, inner: float, near: float) -> float:
    """How far motion to goal can go from here by this scan: F, read for a robot with a standoff.

    This is the bumper of :func:`goal_step` applied to the whole goal ray
    instead of one step: the goal ray's reading less ``standoff`` (the whole
    distance to the goal when the ray sees it), cut where a point seen beside
    the ray comes within ``standoff`` of it (plus, at the end points of each
    seen surface, half the gap between neighbouring rays at that range, which a
    corner between two rays can stand out by), and 0 when a point already
    within the standoff lies ahead within ``inner`` of the ray.  Points that
    motion to goal ignores (within ``near`` of the goal, where only the goal
    ray counts) are ignored here too.

    Parameters
    ----------
    obs : Observation
        This step's scan.
    standoff : float
        How near an obstacle point the robot may come (m).
    inner : float
        Points the goal ray passes farther away than this do not stop it (m).
    near : float
        Within this distance of the goal only the goal ray counts (m).

    Returns
    -------
    float
        The free travel towards the goal (m, at least 0).
    """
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
        # one compiled loop over the ring
        cosa, sina = ring_trig(obs.angles)
        length = ring_kernels().free_travel(obs.ranges, cosa, sina, float(obs.max_range),
                                            ux, uy, float(d), float(standoff), float(inner),
                                            float(near), float(length))
        if length == -1.0:
            return 0.0
    return max(0.0, length)


def goal_in_reach(obs: Observation, radius: float) -> bool:
    """The goal is within ``radius`` and the ray to it is free: the last move goes there."""
    return obs.goal_distance <= radius and obs.goal_range > obs.goal_distance + 1e-9
