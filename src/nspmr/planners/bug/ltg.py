"""What one scan shows TangentBug: the local tangent graph and the free disk.

Source: I. Kamon, E. Rimon and E. Rivlin, "TangentBug: A range-sensor-based
navigation algorithm", IJRR 17(9) (1998) 934-953 (and ICRA 1996).  The robot
reads a ring of range rays; this module holds the geometry TangentBug reads
from one scan, as functions of the scan alone (the planner's modes are in
:mod:`nspmr.planners.bug.tangentbug`):

* the intervals of continuity and their endpoints, the LTG nodes
  (:func:`range_breaks`, :func:`ltg_nodes`, :func:`continuity_labels`);
* the blocking obstacle, the one the segment [x, T] meets
  (:func:`blocking_ray`, :func:`followed_ray`);
* the free disk, the points the robot can reach in a straight line, which
  gives d_reach (:func:`free_lengths`, :func:`reach`, :func:`followed_rays`).

The robot keeps a standoff s, has a finite ring of rays and a finite step,
so the source needs a reading:

* Discontinuities.  Two neighbouring rays are discontinuous when exactly one
  of them sees an obstacle, or when both do, their hit points are more than
  2 s apart (a gap the robot could pass), and the farther ray passes beyond
  the straight continuation of the nearer point's surface by more than s/2.
  A farther hit on or before that line is the same surface seen at a grazing
  angle (at long range its hits spread metres apart) or a concave corner.
* Nodes.  A node is the *nearer* endpoint P of a discontinuity, with the side
  where the free space is; the far endpoint of a hit-to-hit jump is only
  where the nearer obstacle occludes the farther one, and the way past it is
  the way past P, so it is not a node.
* The free disk.  The points the robot can reach along a ray: along each
  ray, and the goal ray, as far as the bumper of
  :func:`~nspmr.planners.bug.motion.goal_step` allows (the reading less s,
  R - s when nothing is seen, d(x, T) on the goal ray when T is visible),
  with the bumper's distances widened by r times the ray spacing for a point
  at range r (an obstacle corner between two rays may stick out that far).
  d_reach is the least distance from T to these segments.

The ring loops are compiled (:mod:`nspmr.kernels.ring`, computing the same
floating-point operations in the same order); their numpy statements are the
test oracles of ``tests/planners/bug_oracles.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nspmr.core.observation import Observation, Point

from .motion import ring_kernels, ring_trig

BIG = 1.0e6    # an aim point this far along a ray stands for "along this ray, no end"
TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Node:
    """An LTG node: the endpoint P of an interval of continuity of the scan."""

    ray: int        # the ray whose hit point is P
    point: Point    # P (world coordinates)
    side: int       # +1: the free space is counter-clockwise of P (seen from x); -1: clockwise


@dataclass(frozen=True)
class Candidate:
    """A node of the LTG with its heuristic distance h = d(x, V) + d(V, T)."""

    h: float
    node: Node | None       # None: the target T itself
    ray: int | None         # the ray the move runs along (None: the goal ray)
    aim: Point              # V, the point beside P the robot aims at (T for the target)


def hit_offsets(obs: Observation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Which rays hit, and their hit points relative to the robot."""
    r = obs.ranges
    hit = r < obs.max_range
    cosa, sina = ring_trig(obs.angles)                # numpy's cos and sin, once per ring
    return hit, r * cosa, r * sina


def range_breaks(obs: Observation, gap: float, tolerance: float) -> np.ndarray:
    """breaks[i]: rays i and i+1 (cyclically) lie in different intervals of continuity.

    They do when exactly one of them hits, or when both hit, their hit points
    are more than ``gap`` apart, and the farther ray passes beyond the
    straight continuation of the nearer point's surface (the line through the
    nearer hit and its other neighbour), by more than ``tolerance``.  A
    farther hit at or before that continuation is the same surface seen at a
    grazing angle, or a concave corner of it.

    Parameters
    ----------
    obs : Observation
        The scan.
    gap : float
        Hits farther apart than this may be two intervals (m).
    tolerance : float
        How far beyond the nearer surface's continuation the farther ray must pass (m).

    Returns
    -------
    ndarray of bool
        One entry per ray.
    """
    cosa, sina = ring_trig(obs.angles)
    out = np.empty(len(obs.ranges), dtype=bool)
    ring_kernels().range_breaks(obs.ranges, cosa, sina, float(obs.max_range), float(gap),
                                float(tolerance), out)
    return out


def ltg_nodes(obs: Observation, gap: float, tolerance: float) -> list[Node]:
    """Step 1: the nearer endpoint of every range discontinuity, with its free side."""
    n = len(obs.ranges)
    r = obs.ranges
    hit = r < obs.max_range
    breaks = range_breaks(obs, gap, tolerance)
    x, y = obs.position
    nodes = []
    for b in np.flatnonzero(breaks):
        i = int(b)
        j = (i + 1) % n
        if hit[i] and (not hit[j] or r[i] <= r[j]):
            k, side = i, +1            # free space beyond ray i, counter-clockwise
        else:
            k, side = j, -1            # free space beyond ray j, clockwise
        a = float(obs.angles[k])
        nodes.append(Node(k, (x + float(r[k]) * math.cos(a), y + float(r[k]) * math.sin(a)),
                          side))
    return nodes


def node_candidates(obs: Observation, goal: Point, gap: float, tolerance: float,
                    aim_clearance: float) -> list[Candidate]:
    """The LTG nodes with their heuristic distances h = d(x, V) + d(V, T), in ray order.

    The robot cannot pass a node's point P itself: it aims at V = P + s_a n,
    where n is perpendicular to the ray to P, on the free side, and s_a is
    ``aim_clearance``; h is measured through V.  The move runs along the
    first ray at or beyond the direction of V, on the free side.

    Parameters
    ----------
    obs : Observation
        The scan.
    goal : (float, float)
        T.
    gap, tolerance : float
        As for :func:`range_breaks` (m).
    aim_clearance : float
        s_a, how far beside P the robot aims (m).

    Returns
    -------
    list of Candidate
        One per node.
    """
    x = obs.position
    t = goal
    out = []
    n = len(obs.ranges)
    spacing = TWO_PI / n
    for node in ltg_nodes(obs, gap, tolerance):
        a = float(obs.angles[node.ray])
        px, py = node.point
        # V: s_a beside P, perpendicular to the ray to P, on the free side
        vx = px - node.side * aim_clearance * math.sin(a)
        vy = py + node.side * aim_clearance * math.cos(a)
        h = math.hypot(vx - x[0], vy - x[1]) + math.hypot(t[0] - vx, t[1] - vy)
        phi = math.atan2(vy - x[1], vx - x[0]) % TWO_PI
        # the first ray at or beyond the direction of V, on the free side
        f = phi / spacing
        k = (math.ceil(f - 1e-9) if node.side > 0 else math.floor(f + 1e-9)) % n
        out.append(Candidate(h, node, k, (vx, vy)))
    return out


def continuity_labels(obs: Observation, breaks: np.ndarray) -> np.ndarray:
    """The interval of continuity of each ray that hits (-1 for rays that see nothing)."""
    n = len(obs.ranges)
    hit = obs.ranges < obs.max_range
    labels = np.full(n, -1)
    if not hit.any():
        return labels
    cut = np.flatnonzero(breaks)
    if len(cut) == 0:
        labels[hit] = 0                # one interval all the way round
        return labels
    order = (np.arange(n) + cut[0] + 1) % n           # start just after a break
    labels[order] = np.cumsum(breaks[(order - 1) % n])
    labels[~hit] = -1
    return labels


def blocking_ray(obs: Observation, gap: float, tolerance: float) -> int | None:
    """The ray of the nearest point of the blocking obstacle, or None if none is seen.

    The blocking obstacle is the one the segment [x, T] meets within the
    range: the interval of continuity of the ring ray beside the goal ray
    whose hit is nearest the goal ray's own hit (no farther than a passable
    ``gap`` from it).

    Parameters
    ----------
    obs : Observation
        The scan.
    gap, tolerance : float
        A passable gap, and the tolerance of :func:`range_breaks` (m).

    Returns
    -------
    int or None
        The ray; None when nothing on [x, T] is seen.
    """
    d = obs.goal_distance
    if not obs.goal_range < min(d, obs.max_range):
        return None                      # nothing on [x, T] as far as the robot sees
    n = len(obs.ranges)
    g = obs.goal_bearing
    gx = obs.goal_range * math.cos(g)
    gy = obs.goal_range * math.sin(g)
    f = g / (TWO_PI / n)
    best, best_gap = None, gap
    hit, px, py = hit_offsets(obs)
    for k in {int(math.floor(f)) % n, int(math.ceil(f)) % n}:
        if hit[k]:
            e = math.hypot(px[k] - gx, py[k] - gy)
            if e <= best_gap:
                best, best_gap = k, e
    return None if best is None else followed_ray(obs, best, gap, tolerance)


def followed_ray(obs: Observation, ray: int | None, gap: float, tolerance: float) -> int:
    """The ray of the nearest point of the obstacle that ``ray`` hits.

    Parameters
    ----------
    obs : Observation
        The scan.
    ray : int or None
        A ray; None, or a ray that sees nothing, stands for the nearest hit of all.
    gap, tolerance : float
        As for :func:`range_breaks` (m).

    Returns
    -------
    int
        The ray of the interval's nearest hit.
    """
    nearest = int(np.argmin(obs.ranges))
    if ray is None or not obs.ranges[ray] < obs.max_range:
        return nearest
    labels = continuity_labels(obs, range_breaks(obs, gap, tolerance))
    members = np.flatnonzero(labels == labels[ray])
    return int(members[np.argmin(obs.ranges[members])])


def reach(obs: Observation, goal: Point, standoff: float, inner: float, limit: float
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The straight reach of every ray and of the goal ray (the last entry), compiled.

    One loop over the ring and the goal ray (:func:`nspmr.kernels.ring.free_disk`).

    Parameters
    ----------
    obs : Observation
        The scan.
    goal : (float, float)
        T.
    standoff, inner : float
        The bumper's standoff and reach across the path (m).
    limit : float
        Where a cheap lower bound is already this or more, the distance is inf.

    Returns
    -------
    dist, zx, zy, front : ndarray
        Per ray, the distance from T to the segment the robot can travel along
        it and the x and y of its point nearest T; and the distance from T to
        the point a standoff in front of the ray's hit (inf for rays that see
        nothing).
    """
    x, y = obs.position
    tx, ty = goal[0] - x, goal[1] - y
    cosa, sina = ring_trig(obs.angles)
    gb = np.array([obs.goal_bearing])
    m = len(obs.ranges) + 1
    dist, zx, zy, front = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    ring_kernels().free_disk(obs.ranges, cosa, sina, float(obs.max_range),
                             float(obs.goal_range), float(obs.goal_distance), float(x),
                             float(y), float(tx), float(ty), float(np.cos(gb)[0]),
                             float(np.sin(gb)[0]), float(standoff), float(inner),
                             float(limit), dist, zx, zy, front)
    return dist, zx, zy, front


def followed_rays(obs: Observation, gap: float, tolerance: float,
                  followed_ray: int | None = None) -> np.ndarray:
    """Which rays (and, last, the goal ray) hit the followed obstacle.

    The followed obstacle is the interval of continuity of the nearest hit,
    or of ``followed_ray``'s hit when that ray sees one.

    Parameters
    ----------
    obs : Observation
        The scan.
    gap, tolerance : float
        As for :func:`range_breaks` (m).
    followed_ray : int, optional
        A ray on the followed obstacle.

    Returns
    -------
    ndarray of bool
        One entry per ray, and one for the goal ray.
    """
    n = len(obs.ranges)
    labels = continuity_labels(obs, range_breaks(obs, gap, tolerance))
    nearest = int(np.argmin(obs.ranges))
    if followed_ray is not None and obs.ranges[followed_ray] < obs.max_range:
        nearest = followed_ray
    followed = np.zeros(n + 1, dtype=bool)
    if labels[nearest] >= 0:
        followed[:n] = labels == labels[nearest]
        ring = int(round(obs.goal_bearing / (TWO_PI / n))) % n
        followed[n] = followed[ring] and obs.goal_range < min(obs.max_range, obs.goal_distance)
    return followed


def free_lengths(obs: Observation, angles: np.ndarray, base: np.ndarray,
                 standoff: float, inner: float, ignore_within: float = 0.0,
                 widen: float = 0.0) -> np.ndarray:
    """How far the robot may travel along each direction: the bumper of ``goal_step``.

    ``base`` is the most the direction's own ray allows.  A point the straight
    path would pass within ``inner`` of stops the travel where it would come
    within ``standoff`` of the point, or at once (length 0) if it is nearer
    than that already; points the path passes farther away do not stop it.
    This is the rule of :func:`nspmr.planners.bug.motion.goal_step`, for many
    directions and no step limit (``tests/planners/test_tangentbug.py`` checks that
    the two agree).  Points nearer the robot than ``ignore_within`` are
    ignored.  ``widen`` > 0 adds ``widen`` times its range to both distances
    for each point: between two rays of spacing ``widen`` an unseen corner
    may stick out that much.

    Parameters
    ----------
    obs : Observation
        The scan.
    angles, base : ndarray
        The directions (rad) and the most each one's own ray allows (m).
    standoff, inner : float
        The bumper's standoff and reach across the path (m).
    ignore_within : float
        Points nearer the robot than this are ignored (m).
    widen : float
        The ray spacing by which a point's distances are widened (rad).

    Returns
    -------
    ndarray
        The free length along each direction (m, at least 0).
    """
    angles = np.asarray(angles, dtype=float)
    base = np.asarray(base, dtype=float)
    cosa, sina = ring_trig(obs.angles)
    out = np.empty(len(base))
    ring_kernels().free_lengths(obs.ranges, cosa, sina, float(obs.max_range), np.cos(angles),
                                np.sin(angles), base, float(standoff), float(inner),
                                float(ignore_within), float(widen), out)
    return out


def aimed(obs: Observation, angle: float, reading: float, target: Point | None = None
          ) -> Observation:
    """The same scan, with the 'goal' moved onto the ray at ``angle`` (read ``reading``).

    ``goal_step`` on it is a bumpered step along that ray: the shared bumper,
    reused for the moves towards LTG nodes.  Without a target the aim point
    is so far along the ray that the step never ends on it.
    """
    x, y = obs.position
    if target is None:
        target = (x + BIG * math.cos(angle), y + BIG * math.sin(angle))
    return Observation(position=obs.position, goal=target, angles=obs.angles,
                       ranges=obs.ranges, max_range=obs.max_range, goal_range=float(reading),
                       time=obs.time, step=obs.step)
