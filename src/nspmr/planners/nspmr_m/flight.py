"""nspmr-m's flights: Eq. 4 of NSPMR with the goal ray itself as a direction (any angle).

See :mod:`nspmr.planners.nspmr_m` for the design and the measured reason of each decision.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from nspmr.core.errors import PlannerError
from nspmr.core.observation import Observation, Point

from ..base import Action
from .memory import SQRT2, ij_of, node_of, octile
from .moving import Movers

#: a leg: ((x, y) of its end in lattice units, does it end on a row?, its length in pitches)
Leg = tuple[tuple[float, float], bool, float]

#: the guard in flight: legs no longer than this (lattice pitches), so that a mover coming
#: from the side has little time to arrive during one, and is looked at again at each stop
GUARDED_LEG = 3.0


class Flight(Movers):
    """The flight part of :class:`~nspmr.planners.nspmr_m.NSPMRM` (a mixin: it uses the
    planner's attributes declared below and its ``go`` and ``point``)."""

    start: Point
    goal_ij: tuple[float, float]
    flights: bool
    flight_memory: bool
    #: the changes not yet given to the search (the planner's ``pending``)
    pending: tuple[list[int], list[int], dict[int, bool], list[int]]
    no_flight: set[int]
    #: in flight: (origin node, stop (x, y), stop on a row?, end of the leg (x, y))
    flight: tuple[int, tuple[float, float], bool, tuple[float, float]] | None

    if TYPE_CHECKING:
        def go(self, n: int) -> Action: ...

        def point(self, n: int) -> Point: ...

    def flight_step(self, obs: Observation, x: float, y: float) -> Leg | None:
        """The next leg along the goal ray from lattice position (x, y), or None.

        Eq. 4 with theta_i = theta_d: the goal ray is one of the robot's own
        rays, so a move along it shorter than its reading is free by
        construction.  A leg ends where the ray last crosses a lattice row or
        column within its reading, so that from any stop one short move along
        a lattice ray of that point brings the robot back onto the lattice.
        """
        if obs.goal_range < obs.max_range:
            return None                                  # not open (Eq. 3): something ahead
        tmax = obs.goal_range / self.pitch * (1.0 - 1e-6)
        if self.memory.moved:                            # among movers: legs within caution
            tmax = min(tmax, self.caution / self.pitch)
        return self.crossing(x, y, tmax)

    def crossing(self, x: float, y: float, tmax: float) -> Leg | None:
        """The last crossing of a lattice row or column within ``tmax`` pitches along the
        goal ray from (x, y): ((x, y) of it, on a row?, its distance in pitches)."""
        gi, gj = self.goal_ij
        dx, dy = gi - x, gj - y
        dist = math.hypot(dx, dy)
        ux, uy = dx / dist, dy / dist
        best = None
        for on_row, pos, u in ((True, y, uy), (False, x, ux)):
            if abs(u) < 1e-9:
                continue
            m = math.floor(pos + tmax * u) if u > 0 else math.ceil(pos + tmax * u)
            t = (m - pos) / u
            if t > 1e-6 and (best is None or t > best[0]):
                best = (t, on_row, m)
        if best is None:
            return None
        t, on_row, m = best
        if on_row:
            return (x + t * ux, float(m)), True, t
        return (float(m), y + t * uy), False, t

    def guarded_leg(self, leg: Leg, x: float, y: float) -> Leg:
        """The guard in flight: the leg cut at the last crossing within GUARDED_LEG pitches
        (the rest is flown in further legs along the same line, so a static run's path is
        the same, in more steps); the whole leg when the guard is off."""
        if self.guard <= 0 or leg[2] <= GUARDED_LEG:
            return leg
        return self.crossing(x, y, GUARDED_LEG) or leg

    def start_flight(self, obs: Observation) -> Action | None:
        """Leave the lattice along the goal ray when that beats the staircase of Eq. 4."""
        n = self.at()
        ni, nj = ij_of(n)
        gi, gj = self.goal_ij
        phi = math.atan2(abs(gj - nj), abs(gi - ni))
        phi = min(phi, math.pi / 2 - phi)                # angle from the nearest axis
        phi = min(phi, math.pi / 4 - phi) if phi > math.pi / 8 else phi
        excess = math.cos(phi) + (SQRT2 - 1.0) * math.sin(phi) - 1.0   # octile / Euclid - 1
        if abs(phi) < 1e-12 or excess < 0.01:
            return None                                  # the lattice is as short here
        leg = self.flight_step(obs, ni, nj)
        if leg is None or leg[2] < 1.0:
            return None
        cut = self.guarded_leg(leg, ni, nj)
        if self.guard > 0 and self.near_face(self.fresh_faces, self.point(n),
                                             self.lattice_point(*cut[0])):
            return None                                  # the guard: a new face near its end
        self.no_flight.add(n)                             # one flight per lattice point
        self.flight = (n, cut[0], cut[1], leg[0])
        self.node = None
        self.counts["flight_legs"] += 1
        return Action.move_to(self.lattice_point(*cut[0]))

    def continue_flight(self, obs: Observation) -> Action:
        """At a flight stop: fly on while the goal ray is open, else back onto the lattice."""
        if self.flight is None:
            raise PlannerError("nspmr-m: a flight step with no flight")
        origin, (x, y), on_row, end = self.flight
        if self.flight_memory:
            self.record_stop(obs, x, y)
        ranges = obs.ranges[::len(obs.ranges) // 8].tolist()     # I1..I8
        if self.guard > 0:
            faces = self.new_faces(ranges, obs.max_range, obs.position)
            rest = math.hypot(end[0] - x, end[1] - y)
            if rest > 1e-6:
                # a stop inside a guarded leg: on along the same line unless things move
                # near, something entered the goal ray, or the next part would end near a
                # face that is new or moved (in a static world the goal ray reads what the
                # whole leg's did, less the way flown, so the flight goes on)
                if not self.near_mover(obs) and obs.goal_range > rest * self.pitch * (1 + 1e-6):
                    cut = self.crossing(x, y, min(GUARDED_LEG, rest * (1.0 + 1e-9)))
                    if cut is not None and not self.near_face(faces, obs.position,
                                                              self.lattice_point(*cut[0])):
                        self.flight = (origin, cut[0], cut[1], end)
                        self.counts["flight_legs"] += 1
                        return Action.move_to(self.lattice_point(*cut[0]))
            elif self.flights and not self.near_mover(obs):
                # the end of a leg: a new one, as without the guard, cut and checked
                leg = self.flight_step(obs, x, y)
                if leg is not None and leg[2] >= 1.0:
                    cut = self.guarded_leg(leg, x, y)
                    if not self.near_face(faces, obs.position, self.lattice_point(*cut[0])):
                        self.flight = (origin, cut[0], cut[1], leg[0])
                        self.counts["flight_legs"] += 1
                        return Action.move_to(self.lattice_point(*cut[0]))
        elif self.flights and not self.near_mover(obs):
            leg = self.flight_step(obs, x, y)
            if leg is not None and leg[2] >= 1.0:
                self.flight = (origin, leg[0], leg[1], leg[0])
                self.counts["flight_legs"] += 1
                return Action.move_to(self.lattice_point(*leg[0]))
        # back onto the lattice: along the row (E or W) or the column (N or S) of this stop
        self.flight = None
        gi, gj = self.goal_ij
        if on_row:
            j = round(y)
            options = [(math.floor(x), j, x - math.floor(x), 4), (math.ceil(x), j,
                                                                   math.ceil(x) - x, 0)]
        else:
            i = round(x)
            options = [(i, math.floor(y), y - math.floor(y), 6), (i, math.ceil(y),
                                                                  math.ceil(y) - y, 2)]
        options.sort(key=lambda o: o[2] + octile(gi - o[0], gj - o[1]))
        for oi, oj, off, k in options:
            if off < 1e-9 or ranges[k] > off * self.pitch * (1.0 + 1e-6) + 1e-9:
                self.counts["rejoins"] += 1
                return self.go(node_of(oi, oj))
        return self.go(origin)                            # retrace the flight: free by construction

    def record_stop(self, obs: Observation, x: float, y: float) -> None:
        """What the rays of a flight stop at lattice position (x, y) teach: the lattice cell
        each obstacle point falls in becomes suspect (the rule of a finer ring's rays off
        the lattice, ``NSPMRM.off_lattice_hits``), unless the point lies on a cell vertex."""
        p, mr, mem = self.pitch, obs.max_range, self.memory
        for a, r in zip(obs.angles.tolist(), obs.ranges.tolist()):
            if r >= mr:
                continue
            c, sn = math.cos(a), math.sin(a)
            px, py = x + r / p * c, y + r / p * sn            # the obstacle point
            if abs(px - math.floor(px) - 0.5) < 1e-6 and abs(py - math.floor(py) - 0.5) < 1e-6:
                continue                                   # on a cell vertex: any of 3 cells
            m = node_of(round(px + 1e-6 * c), round(py + 1e-6 * sn))   # past the face
            if mem.mark_suspect(m):
                self.pending[2][m] = True
                self.counts["stop_suspects"] += 1

    def lattice_point(self, x: float, y: float) -> Point:
        return (self.start[0] + self.pitch * x, self.start[1] + self.pitch * y)
