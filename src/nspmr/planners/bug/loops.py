"""When a Bug planner's loop is a proof, and what it does when it is not.

A Bug planner answers ``unreachable`` when its follower closes a loop
without meeting its source's leaving condition.  That is a proof about the
goal (Lumelsky & Stepanov 1987, lemma 1 and its descendants) only if the
loop ran along the boundary of one obstacle *as the robot meets it*.  The
follower traces the boundary of the obstacles grown by its standoff s, so
two obstacles closer together than about 2 s are traced as one, and the
passage between them, which the robot itself could take, is closed in the
trace: on a grid map inflated by a robot's radius nearly every doorway is
such a passage.  This module decides whether a closed loop is a proof
(:func:`loop_problem`) and finds the passages the trace closed
(:func:`narrow_gap`).  :class:`AdaptiveStandoff` holds what a planner does
when the loop is no proof: it lowers its standoff and starts its algorithm
afresh from where it stands, or, at the least standoff, gives up naming why.
See :mod:`nspmr.planners.bug.boundary` for the rationale of that choice.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from nspmr.core.actions import Action
from nspmr.core.observation import Observation, Point


class Follower(Protocol):
    """What the loop test reads of a follower (:class:`.boundary.BoundaryFollower`): the
    points it stood on, where it closed its loop, where it touched the surface, how far it
    drifted from it, its narrowest passage and the standoff it keeps."""

    standoff: float
    path: list[Point]
    closed_at: int | None
    contact: int | None
    drift: int
    narrowest: float
    narrow_at: Point | None

#: the least standoff is the configured one over this (four halvings)
FLOOR_DIVISOR = 16.0
#: neighbouring hits farther apart than a surface seen at 90 - BREAK degrees are two surfaces
BREAK = math.radians(10.0)


def narrow_gap(obs: Observation, standoff: float, width: float, reach: float,
               centres: np.ndarray | None = None) -> tuple[float, Point | None]:
    """The narrowest opening in the seen surface narrower than ``width`` near the robot.

    An opening lies between two ray hits that are neighbours among the hits
    (in ring order) and are not one surface: either rays between them see
    nothing, or they are neighbouring rays whose hits lie farther apart than
    both the follower's join distance ``standoff`` and the breakpoint of a
    surface seen at 80 degrees of incidence (the adaptive breakpoint test of
    range-scan segmentation, as in :mod:`nspmr.planners.bug.pointbug`); the
    robot must see it as less than half a turn wide.  Its width is that of its
    throat: the least distance from either edge to a hit across the opening
    within a quarter turn of rays, so that a passage seen obliquely, or one
    through which the rays see a far wall, is measured across, not along.
    The throat's middle must lie within ``reach`` of the robot (or of one of
    ``centres``, offsets from the robot of points the planner passes by
    without standing on them).

    Parameters
    ----------
    obs : Observation
        The scan.
    standoff : float
        The follower's standoff: hits farther apart are two surfaces.
    width : float
        Openings at least this wide are not reported (the follower passes them).
    reach : float
        How far from the robot (or a centre) the opening's middle may lie.
    centres : ndarray, optional
        Shape (k, 2): further points, relative to the robot.

    Returns
    -------
    (float, Point or None)
        The width of the narrowest such opening and its middle in world
        coordinates; ``(inf, None)`` when there is none.
    """
    hit = np.flatnonzero(obs.ranges < obs.max_range)
    m = hit.size
    if m < 2:
        return math.inf, None
    n = len(obs.ranges)
    r = obs.ranges[hit]
    px, py = r * np.cos(obs.angles[hit]), r * np.sin(obs.angles[hit])
    opening = _openings(hit, r, px, py, n, standoff)
    pts = np.zeros((1, 2)) if centres is None else np.vstack([np.zeros((1, 2)), centres])
    # ray index of every hit, unrolled so that "the next quarter turn" is a plain range
    ray = np.concatenate([hit - n, hit, hit + n])
    ax = np.concatenate([px, px, px])
    ay = np.concatenate([py, py, py])
    quarter = n // 4
    best, at = math.inf, None
    for i in np.flatnonzero(opening):
        ri, rj = hit[i], hit[(i + 1) % m] + (n if i + 1 == m else 0)
        # the throat: from each edge to the nearest hit across the opening, within a quarter turn
        after = (ray > ri) & (ray <= ri + quarter)
        before = (ray < rj) & (ray >= rj - quarter)
        j2 = (i + 1) % m
        throat = _throat((px[i], py[i]), ax[after], ay[after], (px[j2], py[j2]),
                         ax[before], ay[before])
        if throat is None:
            continue
        w_i, ends = throat
        if w_i >= min(width, best):
            continue
        mx, my = 0.5 * (ends[0][0] + ends[1][0]), 0.5 * (ends[0][1] + ends[1][1])
        if np.hypot(pts[:, 0] - mx, pts[:, 1] - my).min() > reach:
            continue
        best, at = w_i, (mx, my)
    if at is None:
        return math.inf, None
    x, y = obs.position
    return best, (x + float(at[0]), y + float(at[1]))


def _openings(hit: np.ndarray, r: np.ndarray, px: np.ndarray, py: np.ndarray, n: int,
              standoff: float) -> np.ndarray:
    """opening[i]: between hit i and the next hit (in ring order) the seen surface is open.

    Either rays between them see nothing, or they are neighbouring rays whose
    hits lie farther apart than both the follower's join distance and the
    breakpoint of a surface seen at up to 80 degrees of incidence; and the
    robot sees the opening as less than half a turn wide.
    """
    qx, qy = np.roll(px, -1), np.roll(py, -1)
    adjacent = (np.roll(hit, -1) - hit) % n == 1
    w = np.hypot(qx - px, qy - py)
    dtheta = 2.0 * math.pi / n
    near_r = np.minimum(r, np.roll(r, -1))
    breakpoint = near_r * math.sin(dtheta) / math.sin(max(BREAK - dtheta, 0.5 * dtheta))
    opening = ~adjacent | (w > np.maximum(standoff, breakpoint))
    return opening & (px * qy - py * qx > 0)             # less than half a turn wide


def _throat(edge1: tuple[float, float], x1: np.ndarray, y1: np.ndarray,
            edge2: tuple[float, float], x2: np.ndarray, y2: np.ndarray
            ) -> tuple[float, tuple[tuple[float, float], tuple[float, float]]] | None:
    """The opening's width and end points: the nearer of the two edges' nearest hits across.

    ``x1, y1`` are the hits within a quarter turn after the first edge,
    ``x2, y2`` those within a quarter turn before the second (None: neither
    edge has any).
    """
    d1 = np.hypot(x1 - edge1[0], y1 - edge1[1])
    d2 = np.hypot(x2 - edge2[0], y2 - edge2[1])
    if d1.size and (not d2.size or d1.min() <= d2.min()):
        k = int(np.argmin(d1))
        return float(d1[k]), (edge1, (x1[k], y1[k]))
    if d2.size:
        k = int(np.argmin(d2))
        return float(d2[k]), (edge2, (x2[k], y2[k]))
    return None


def loop_problem(follower: Follower) -> str | None:
    """Why the follower's closed loop proves nothing (None: it is a proof).

    The loop is a proof when the follower came beside sensed obstacle surface
    (a blocked neighbour) and from then on never stood where all eight
    neighbours were free, when the closed loop passes the point where it first
    came beside the obstacle (the hit point of the source's rule), and when
    no opening narrower than the follower's passable width lay beside its way
    (:func:`narrow_gap`).
    """
    if follower.closed_at is None:
        return "boundary following is stuck: no free ray"
    if follower.contact is None:
        return "the follower closed a loop through free space, never beside an obstacle"
    if follower.drift:
        return (f"the loop runs through free space ({follower.drift} moves with no obstacle "
                "beside the robot)")
    first = follower.path[follower.contact]
    if first not in follower.path[follower.closed_at:]:
        return "the closed loop does not pass the hit point"
    if follower.narrowest < math.inf and follower.narrow_at is not None:   # set together
        x, y = follower.narrow_at
        return (f"the loop closed a passage {follower.narrowest:.3f} m wide at ({x:.2f}, {y:.2f}), "
                f"narrower than the follower can pass at standoff {follower.standoff:.3g} m")
    return None


class _Host(Protocol):
    """What :class:`AdaptiveStandoff` needs of the planner it is mixed into."""

    standoff: float
    _configured_standoff: float

    def mark(self, kind: str, obs: Observation, note: str = "") -> None: ...

    def set_standoff(self, standoff: float) -> None: ...

    def restart(self, obs: Observation) -> None: ...

    def standoff_floor(self) -> float: ...

    def lower_standoff(self, obs: Observation, why: str,
                       width: float = math.inf) -> Action | None: ...


class AdaptiveStandoff:
    """A planner whose standoff can fall during a run (mixed into the Bug planners).

    The planner keeps its configured standoff in ``_configured_standoff``;
    :meth:`lower_standoff` halves the working one (or sets it to a third of
    the narrowest passage found, if that is less), down to the configured one
    over :data:`FLOOR_DIVISOR`.  The planner's ``restart`` starts its
    algorithm afresh from the robot's position, as if that were the start.
    """

    def standoff_floor(self: _Host) -> float:
        return self._configured_standoff / FLOOR_DIVISOR

    def lower_standoff(self: _Host, obs: Observation, why: str,
                       width: float = math.inf) -> Action | None:
        """Lower the standoff and restart (None: act again), or give up at the least one."""
        floor = self.standoff_floor()
        if self.standoff <= floor * (1.0 + 1e-9):
            return Action.give_up(f"{why}; the standoff is at its least, {floor:.3g} m")
        new = max(floor, min(0.5 * self.standoff, width / 3.0))
        self.mark("standoff", obs, f"{why}: standoff {self.standoff:.3g} -> {new:.3g} m")
        self.set_standoff(new)
        self.restart(obs)
        return None

    def loop_verdict(self: _Host, obs: Observation, follower: Follower,
                     verdict: str) -> Action | None:
        """The source's rule fired on ``follower``'s loop: ``unreachable`` only if it is a proof.

        Otherwise the standoff falls and the planner restarts from here
        (None: the caller acts again), or, at the least standoff, it gives up.
        """
        problem = loop_problem(follower)
        if problem is None:
            return Action.declare_unreachable(verdict)
        return self.lower_standoff(obs, f"{verdict.split(':')[0]} without proof: {problem}",
                                   follower.narrowest)

    def follow_stuck(self: _Host, obs: Observation) -> Action | None:
        """The follower has no free neighbour: a smaller standoff, or ``gave_up``."""
        return self.lower_standoff(obs, "boundary following is stuck: no free ray")
