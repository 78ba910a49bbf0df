"""nspmr-m among moving things: the guard (faces that are new or moved) and the second look.

In a static world without noise nothing here changes a run but the guard's
avoidance of faces first seen beside the robot; see docs/nspmr-m.md for the
measurements behind each rule.
"""

from __future__ import annotations

import math

import numpy as np

from nspmr import kernels
from nspmr.core.errors import PlannerError
from nspmr.core.observation import Observation, Point

from ..base import Action
from .memory import ANGLES, LEN, TOL, Memory

#: a face: (n_x, n_y, c), the line n . x = c in world coordinates
Face = tuple[float, float, float]
#: a scan's faces: a list of them (the readable form) or a float array of rows (n_x, n_y, c),
#: the compiled guard's (:mod:`nspmr.kernels.nspmr_m_memory`); both iterate as faces
Faces = list[Face] | np.ndarray
_ANGLES = np.array(ANGLES, dtype=float)
_LEN = np.array(LEN, dtype=float)


class Movers:
    """The moving-obstacle part of :class:`~nspmr.planners.nspmr_m.NSPMRM` (a mixin: it
    uses the planner's attributes declared below)."""

    pitch: float
    guard: float
    caution: float
    tick: float
    node: int | None
    memory: Memory
    counts: dict[str, int]
    faces: Faces
    fresh_faces: Faces
    look: tuple[int | None, np.ndarray] | None
    #: whether ``tight_moves`` runs its compiled twin (the planner's reset: not when
    #: ``NSPMR_REFERENCE=1``); read once per run, not per scan
    compiled_guard: bool = False

    def at(self) -> int:
        """The robot's lattice point (it is not in flight)."""
        if self.node is None:
            raise PlannerError("nspmr-m: asked for its lattice point in flight")
        return self.node

    def tight_moves(self, ranges: list[float], max_range: float, position: Point) -> int:
        """The guard: a bit mask of the lattice moves that would end near a face that moves.

        Two neighbouring lattice rays j, j + 1 that both meet something close
        together (no farther apart than 1.1 times the shorter reading: one flat
        face, not a gap between two obstacles) give a face: the line through
        the two points, extended past them (where the rays do not look).  A
        static flat face is the same line in world coordinates from one scan to
        the next; a face that is not (new, or moved) may be a moving obstacle,
        which 8 rays cannot otherwise tell from a wall.  A move that ends within
        ``guard`` pitches of such a face, and no farther from it than the robot
        is now, is *tight*.  Decisions, measured (docs/nspmr-m.md): without the
        "same line" test the guard also detoured along static walls (5 of the 22
        polygon suite worlds 1-11 % longer); with it, static runs are unchanged.
        With ``compiled_guard`` its compiled twin does the work
        (:func:`nspmr.kernels.nspmr_m_memory.guard`, identical results).
        """
        if self.compiled_guard:
            before = self.faces
            if not isinstance(before, np.ndarray):
                before = np.array(before, dtype=float).reshape(-1, 3)
            mask, self.faces, self.fresh_faces = kernels.load("nspmr_m_memory").guard(
                np.asarray(ranges, dtype=float), float(max_range), float(position[0]),
                float(position[1]), float(self.pitch), float(self.guard), before, _ANGLES, _LEN)
            return int(mask)
        faces = self.new_faces(ranges, max_range, position)
        if not faces:
            return 0                                      # nothing new or moved: no move tight
        tight = 0
        pitch = self.pitch
        for k in range(8):
            dx = LEN[k] * pitch * math.cos(ANGLES[k])
            dy = LEN[k] * pitch * math.sin(ANGLES[k])
            if self.near_face(faces, position, (position[0] + dx, position[1] + dy)):
                tight |= 1 << k
        return tight

    def new_faces(self, ranges: list[float], max_range: float,
                  position: Point) -> Faces:
        """The faces of this scan that are not a line of the last scan: (n_x, n_y, c) with
        n . x = c in world coordinates; the scan's faces are kept for the next call."""
        px, py = position
        pts: list[tuple[float, float] | None] = [None] * 8
        for j in range(8):
            r = ranges[j]
            if r < max_range:
                ang = ANGLES[j]
                pts[j] = (px + r * math.cos(ang), py + r * math.sin(ang))
        before = self.faces
        now: list[Face] = []
        new: list[Face] = []
        tol = 0.05 * self.pitch
        for j in range(8):
            a, b = pts[j], pts[(j + 1) % 8]
            if a is None or b is None:
                continue
            ex, ey = b[0] - a[0], b[1] - a[1]
            norm = math.hypot(ex, ey)
            if norm < 1e-12 or norm > 1.1 * min(ranges[j], ranges[(j + 1) % 8]):
                continue                  # too far apart to be one flat face: a gap between
            nx, ny = -ey / norm, ex / norm
            face = (nx, ny, nx * a[0] + ny * a[1])
            now.append(face)
            if not any(nx * mx + ny * my > 0.999 and abs(face[2] - mc) < tol
                       for mx, my, mc in before):
                new.append(face)                          # not the same line as last scan
        self.faces, self.fresh_faces = now, new
        return new

    def near_face(self, faces: Faces, here: Point, there: Point) -> bool:
        """Whether a move from ``here`` ends within the guard of one of ``faces``, on the
        robot's side of it and no farther from it than the robot is now."""
        g = self.guard * self.pitch
        for nx, ny, c in faces:
            d0 = c - (nx * here[0] + ny * here[1])
            d = c - (nx * there[0] + ny * there[1])
            if (d > 0) == (d0 > 0) and abs(d) < g and abs(d) <= abs(d0) + 1e-9:
                return True
        return False

    def look_twice(self, obs: Observation, first: bool = False) -> Action | int:
        """Wait or detour among moving things: the directions to avoid now, or a wait.

        Whenever something is nearer than ``caution`` the robot waits one
        step's time and looks again; the lattice directions within 45 deg of a
        ray whose reading shrank meanwhile (something closing in) are avoided
        for this move (a detour).  When every direction is avoided it waits
        again (let it pass).  ``first``: nothing has been seen to move yet (the
        first look, ``first_look``): then there is always a second look, even
        within a lattice step, so that in a static world, where the second
        scan is the first, the move is the one it would have been.
        """
        r = obs.ranges
        if float(r.min()) >= self.caution:
            self.look = None
            return 0
        if not first and float(r.min()) < self.pitch:
            # within a lattice step: no time to look twice; leave out the lattice
            # directions next to the rays that read it (all within 45 deg; if that leaves
            # no free move, only the nearest to each), and move
            self.look = None
            every = len(r) // 8
            broad = narrow = 0
            for idx in range(len(r)):
                if r[idx] < self.pitch:
                    k = idx // every
                    for d in (-1, 0, 1, 2 if idx % every else 1):
                        broad |= 1 << ((k + d) % 8)
                    narrow |= 1 << (round(idx / every) % 8)
            for avoid in (broad, narrow):
                if any(not avoid >> k & 1 and
                       float(r[k * every]) > LEN[k] * self.pitch * (1.0 + TOL) for k in range(8)):
                    return avoid
        if self.look is None or self.look[0] != self.node:
            self.look = (self.node, r.copy())
            self.counts["looks"] += 1
            return Action.stay(self.tick)
        before = self.look[1]
        self.look = None
        avoid = 0
        every = len(r) // 8
        for idx in range(len(r)):
            if r[idx] < before[idx] - 1e-9:
                k = idx // every                        # the lattice ray at or before it
                for d in (-1, 0, 1, 2 if idx % every else 1):
                    avoid |= 1 << ((k + d) % 8)
        if avoid == 0xFF:
            self.counts["waits"] += 1
            return Action.stay(self.tick)                # closing in from all round: wait
        return avoid

    def near_mover(self, obs: Observation) -> bool:
        """Things move and something is within ``caution``: no long flight legs now."""
        return self.memory.moved and float(obs.ranges.min()) < self.caution
