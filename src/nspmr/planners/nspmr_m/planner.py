"""The nspmr-m planner: NSPMR's greedy motion, goal-ray flights, and D* Lite over its memory.

See :mod:`nspmr.planners.nspmr_m` for the design and the measured reason of each decision.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nspmr.core.errors import OptionError, PlannerError
from nspmr.core.observation import Observation, Point, SensorConfig

from ..base import Action, Planner
from ..options import option
from ..search.twin import LatticeTwin, compiled, warm_up
from .flight import Flight
from .memory import ANGLES, AXIS, DIAG, DN, INF, LEN, SQRT2, TOL, Memory, ij_of, node_of, octile
from .search import Search

_TWO_PI = 2.0 * math.pi
#: what changed for the search: (blocked edges, cut goal links, {point: suspect?}, freed edges)
Changes = tuple[list[int], list[int], dict[int, bool], list[int]]
#: a plan step: (direction, -1 for the goal link; next local node; its cost to the goal)
Step = tuple[int, int, float]


@dataclass
class NSPMRM(Flight, Planner):
    """NSPMR with memory; see the module docstring for the design and every decision."""

    name = "nspmr-m"
    reference = ("ours: NSPMR (Nguyen & Le, Eqs. 2-4) with a memory of its own readings, "
                 "D* Lite (Koenig & Likhachev 2002) in traps, goal-ray flights and "
                 "line-of-sight shortcuts (Theta*, Nash et al. 2007)")

    greedy: bool | None = option(None, kind="bool",
                                 doc="NSPMR's greedy Eq. 4 until it would loop (false: plan at "
                                 "once; none: greedy with 8 rays, plan at once with more)")
    flights: bool = option(True, doc="Eq. 4 with the goal ray itself as a direction (any angle)")
    flight_memory: bool = option(True, doc="a flight stop's rays make the cells of their "
                                 "obstacle points suspect (as a finer ring's do)")
    any_angle: bool = option(True, doc="shortcuts through certified free space while planning")
    clearance: float = option(0.25, low=0.0,
                              doc="margin of a shortcut, in lattice pitches (delta / 2)")
    lookahead: float = option(3.0, low=0.0,
                              doc="how far along the plan a shortcut may reach, in sensor ranges")
    penalty: float = option(1000.0, low=0.0,
                            doc="extra cost (m) of moving into a suspect lattice point")
    side: bool = option(True, doc="a diagonal edge beside a suspect point pays its penalty "
                        "(D* Lite's no corner cutting, priced)")
    ties: str = option("distance", choices=("bearing", "distance"),
                       doc="among equal plan costs: bearing (Eq. 4) or distance (to the goal)")
    forget_after: float = option(2.0, low=0.0, low_open=True,
                                 doc="once things are seen to move: s until a blocked edge is "
                                 "forgotten")
    caution: float = option(0.3, low=0.0,
                            doc="once things are seen to move: look twice within this range (m)")
    first_look: bool = option(False, doc="look twice within caution also before anything "
                              "is seen to move (a static run's path is the same, with waits)")
    guard: float = option(0.45, low=0.0,
                          doc="prefer lattice moves that end at least this far (in lattice "
                          "pitches) from the faces two neighbouring rays see (0: off)")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.rays is not None and self.rays % 8:
            raise OptionError(self.name, "rays", f"needs a multiple of 8 rays (NSPMR's I1..I8 "
                              f"are among them), got {self.rays}")
        self.pitch = self.step / 2.0

    def sensor(self) -> SensorConfig:
        # NSPMR's ring (8 lattice rays, or a multiple), never shorter than a diagonal step
        reach = self.pitch * SQRT2 * (1.0 + 1e-6)
        return SensorConfig(rays=self.rays or 8, range=max(float(self.sensor_range), reach))

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        self.start = (float(start[0]), float(start[1]))
        self.goal = (float(goal[0]), float(goal[1]))
        p = self.pitch
        gi, gj = (self.goal[0] - self.start[0]) / p, (self.goal[1] - self.start[1]) / p
        self.goal_ij = (gi, gj)
        # the lattice points within one diagonal step of the goal, linked to it
        self.links: dict[int, float] = {}
        for i in range(math.floor(gi) - 1, math.floor(gi) + 3):
            for j in range(math.floor(gj) - 1, math.floor(gj) + 3):
                dd = math.hypot(i - gi, j - gj)
                if dd <= SQRT2 + 1e-9:
                    self.links[node_of(i, j)] = dd
        self.memory = Memory()
        self.node: int | None = 0            # lattice point of the robot; None in flight
        self.visited: set[int] = {0}
        self.blocked_links: set[int] = set()
        # decision, measured (see the package docstring): greedy with NSPMR's 8 rays, plan
        # from the first step with a finer ring
        greedy = self.greedy if self.greedy is not None else (self.rays or 8) == 8
        self.planning = not greedy
        self.search: Search | LatticeTwin | None = None
        # the compiled twin of the search core, unless NSPMR_REFERENCE=1 (then Search)
        self.twin = LatticeTwin if compiled() else None
        self.compiled_guard = self.twin is not None      # the guard's twin, by the same switch
        # the twin's off-lattice rays: (angles, cos, sin)
        self._trig: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        if self.twin is not None:
            warm_up()                                    # numba's loading: not planning time
        self.flight = None                   # see Flight.flight
        self.no_flight: set[int] = set()
        self.look = None                     # caution: (node, readings) of the first look
        self.tick = 1e-2                     # a step's duration (s), learnt from the clock
        self.last_time: float | None = None
        self.pending: Changes = ([], [], {}, [])   # changes not yet given to the search
        self.waited = 0.0                    # time waited for a closed way to reopen
        self.guarded: set[int] = set()       # lattice points where the guard chose a detour
        self.faces = []                      # the guard: the faces of the last scan (world)
        self.fresh_faces = []                # ... and those of them that were new or moved
        self.counts = {"greedy_moves": 0, "flight_legs": 0, "rejoins": 0, "plan_moves": 0,
                       "shortcut_moves": 0, "searches": 0, "replans": 0, "expansions": 0,
                       "looks": 0, "waits": 0, "forgotten": 0, "ray_suspects": 0,
                       "guarded_moves": 0, "flee_moves": 0, "stop_suspects": 0}

    def point(self, n: int) -> Point:
        i, j = ij_of(n)
        return (self.start[0] + self.pitch * i, self.start[1] + self.pitch * j)

    def stats(self) -> dict:
        exp = self.counts["expansions"] + (self.search.expansions if self.search else 0)
        return {**self.counts, "expansions": exp, "free_edges": len(self.memory.free),
                "blocked_edges": len(self.memory.blocked),
                "lattice_points_visited": len(self.visited)}

    # --- the step ---------------------------------------------------------------------------

    def act(self, obs: Observation) -> Action:
        if self.last_time is not None and obs.time > self.last_time:
            self.tick = obs.time - self.last_time        # the clock says how long a step takes
        self.last_time = obs.time
        dist = obs.goal_distance
        if obs.goal_range > dist + 1e-9:
            return Action.move_to(self.goal)             # the goal is in sight: go straight
        if self.node is None:
            return self.continue_flight(obs)
        n = self.node
        every = len(obs.ranges) // 8
        ranges = obs.ranges[::every].tolist()            # I1..I8: the lattice rays
        mem = self.memory
        new, suspects, freed = mem.record(n, ranges, obs.max_range, self.pitch, obs.time)
        if every > 1:
            self.off_lattice_hits(n, obs, every, suspects)
        if mem.moved:
            old = mem.forget(obs.time, self.forget_after)
            self.counts["forgotten"] += len(old)
            freed = freed + old
        new_links = []
        if n in self.links and n not in self.blocked_links:
            self.blocked_links.add(n)                    # within a step, yet not in sight
            new_links.append(n)
        # what changed since the search last heard (a wait may come between)
        pend = self.pending
        pend[0].extend(new)
        pend[1].extend(new_links)
        pend[2].update(suspects)
        pend[3].extend(freed)
        avoid = 0
        if mem.moved or self.first_look:
            look = self.look_twice(obs, first=not mem.moved)
            if isinstance(look, Action):
                return look
            avoid = look
        tight = self.tight_moves(ranges, obs.max_range, obs.position) if self.guard > 0 else 0
        if not self.planning:
            action = self.greedy_step(obs, ranges, avoid, tight)
            if action is not None:
                self.pending = ([], [], {}, [])
                return action
            self.planning = True
            self.search = None
        self.pending = ([], [], {}, [])
        return self.plan(obs, ranges, pend, avoid, tight)

    def off_lattice_hits(self, n: int, obs: Observation, every: int, suspects: dict) -> None:
        """A ring finer than 8: each other ray's obstacle point makes its lattice cell suspect."""
        i, j = ij_of(n)
        if self.twin is not None:
            # the same points from the compiled twin, then the same memory updates in order
            trig = self._trig
            if trig is None or trig[0] is not obs.angles:
                a = obs.angles.tolist()
                trig = self._trig = (obs.angles, np.array([math.cos(x) for x in a]),
                                     np.array([math.sin(x) for x in a]))
            points = self.twin.off_lattice(obs.ranges, trig[1], trig[2], every, obs.max_range,
                                           self.pitch, i, j)
            for m in points:
                if self.memory.mark_suspect(m):
                    suspects[m] = True
                    self.counts["ray_suspects"] += 1
            return
        mr, p = obs.max_range, self.pitch
        for idx, (a, r) in enumerate(zip(obs.angles.tolist(), obs.ranges.tolist())):
            if idx % every == 0 or r >= mr:
                continue
            c, sn = math.cos(a), math.sin(a)
            x, y = i + r / p * c, j + r / p * sn           # the obstacle point, lattice units
            if abs(x - math.floor(x) - 0.5) < 1e-6 and abs(y - math.floor(y) - 0.5) < 1e-6:
                continue                                 # on a cell vertex: any of 3 cells
            x, y = x + 1e-6 * c, y + 1e-6 * sn           # nudged past the face it met
            m = node_of(round(x), round(y))
            if self.memory.mark_suspect(m):
                suspects[m] = True
                self.counts["ray_suspects"] += 1

    # --- open space: NSPMR's Eqs. 2-4 -----------------------------------------------------

    def greedy_step(self, obs: Observation, ranges: list[float], avoid: int = 0,
                    tight: int = 0) -> Action | None:
        """One step of NSPMR's motion; None when it would loop or has no way (rules II, III)."""
        n = self.at()
        if self.flights and not avoid and n not in self.no_flight and \
                obs.goal_range >= obs.max_range and not self.near_mover(obs):
            action = self.start_flight(obs)
            if action is not None:
                return action
        k = self.eq4(obs, ranges, avoid)
        if k is not None and tight >> k & 1:
            # the guard: Eq. 4 over the moves that are not tight, when one is open or passable
            alt = self.eq4(obs, ranges, avoid | tight)
            if alt is not None and n + DN[alt] not in self.visited:
                self.counts["guarded_moves"] += 1
                k = alt
        if k is None:
            self.mark("plan", obs, "no valid direction (where rule III fires)")
            return None
        nxt = n + DN[k]
        if nxt in self.visited:
            self.mark("plan", obs, "the greedy step would close a loop (where rule II fires)")
            return None
        self.counts["greedy_moves"] += 1
        return self.go(nxt)

    def eq4(self, obs: Observation, ranges: list[float], avoid: int = 0) -> int | None:
        """Eq. 4 over the open directions (Eq. 3), else over the passable ones; ties CCW."""
        theta_d = obs.goal_bearing                       # Eq. 2
        need = min(self.sensor_range, obs.goal_distance)
        best, best_key = None, None
        for k in range(8):
            r = ranges[k]
            if r <= LEN[k] * self.pitch * (1.0 + TOL) or avoid >> k & 1:
                continue                                 # the step itself is blocked
            is_open = r >= need                          # Eq. 3
            diff = (ANGLES[k] - theta_d) % _TWO_PI
            dev = min(diff, _TWO_PI - diff)
            key = (0 if is_open else 1, round(dev, 9), 0 if diff <= math.pi + 1e-9 else 1)
            if best_key is None or key < best_key:
                best, best_key = k, key
        return best

    def go(self, n: int) -> Action:
        self.node = n
        self.visited.add(n)
        return Action.move_to(self.point(n))

    # --- traps: plan over the memory ---------------------------------------------------------

    def box_needed(self) -> tuple[int, int, int, int]:
        """The lattice box the search must cover: all that is known, with a free ring round it."""
        ri, rj = ij_of(self.at())
        gi, gj = self.goal_ij
        lo_i, lo_j = min(0, ri, math.floor(gi) - 1), min(0, rj, math.floor(gj) - 1)
        hi_i, hi_j = max(0, ri, math.floor(gi) + 2), max(0, rj, math.floor(gj) + 2)
        bx = self.memory.box
        if bx is not None:
            lo_i, lo_j = min(lo_i, bx[0]), min(lo_j, bx[1])
            hi_i, hi_j = max(hi_i, bx[2]), max(hi_j, bx[3])
        return lo_i, lo_j, hi_i, hi_j

    def searcher(self, obs: Observation, n: int, changes: Changes) -> Search | LatticeTwin:
        """D* Lite over the memory, updated with ``changes`` and consistent at node n: the
        current search, or a new one on a larger box when knowledge reached its ring."""
        need = self.box_needed()
        s = self.search
        if s is not None and (s.box[0] < need[0] and s.box[1] < need[1]
                              and need[2] < s.box[2] and need[3] < s.box[3]):
            s.advance(n)
            if any(changes):
                s.change(*changes)
                self.counts["replans"] += 1
            s.compute()                                   # little to do when nothing changed
            return s
        # (re)start D* Lite on a box with a margin: a ring that holds no known obstacle
        # changes neither connectivity nor octile lengths (project onto the box)
        reach = int(obs.max_range / self.pitch) + 2
        lo_i, lo_j, hi_i, hi_j = need
        grow = max(2 * reach, 16, (hi_i - lo_i) // 4, (hi_j - lo_j) // 4)
        box = (lo_i - grow, lo_j - grow, hi_i + grow, hi_j + grow)
        if s is not None:
            self.counts["expansions"] += s.expansions
        links = {m: (INF if m in self.blocked_links else c) for m, c in self.links.items()}
        s = self.search = (self.twin or Search)(self.memory, box, links, self.goal_ij, n,
                                                round(AXIS * self.penalty / self.pitch),
                                                self.side)
        self.counts["searches"] += 1
        return s

    def plan(self, obs: Observation, ranges: list[float], changes: Changes,
             avoid: int = 0, tight: int = 0) -> Action:
        """One step over the memory: update D* Lite with what changed, then follow it."""
        n = self.at()
        s = self.searcher(obs, n, changes)
        here = s.start
        if s.cost_to_goal(here) == INF and self.memory.corners:
            # the verdict rests on hard facts only: check it again without the corner rule
            self.memory.drop_corners()
            self.search = None
            self.mark("corners", obs, "no way with the corner rule: checked without it")
            return self.plan(obs, ranges, ([], [], {}, []), avoid, tight)
        if s.cost_to_goal(here) == INF:
            if self.memory.moved and self.waited < 3.0 * self.forget_after:
                # things move: what closed the way may leave; wait while the memory ages
                self.waited += self.forget_after / 4.0
                self.counts["waits"] += 1
                return Action.stay(self.forget_after / 4.0)
            return Action.declare_unreachable(
                "the free region known to be connected to the robot is closed and does not "
                "hold the goal")
        self.waited = 0.0
        if self.flights and not avoid and n not in self.no_flight and \
                obs.goal_range >= obs.max_range and not self.near_mover(obs):
            # the way is open again: nothing known lengthens the lattice path from here, and
            # the goal ray is open (Eq. 3), so fly as in open space; once per lattice point
            i, j = ij_of(n)
            gi, gj = self.goal_ij
            if s.cost_to_goal(here) <= AXIS * octile(gi - i, gj - j) + DIAG:
                action = self.start_flight(obs)
                if action is not None:
                    return action
        step = self.best_step(s, here, obs.goal_bearing, avoid if avoid else None)
        if step is None and avoid:
            # something closes in and no planned way is left open: step away from it, along
            # the free lattice ray with the longest reading (the plan knows nothing behind
            # the robot, whose g is not computed), rather than wait to be hit
            free = [k for k in range(8) if not avoid >> k & 1
                    and ranges[k] > LEN[k] * self.pitch * (1.0 + TOL)]
            if free:
                k = max(free, key=lambda kk: (ranges[kk], -kk))
                self.counts["flee_moves"] += 1
                return self.go(n + DN[k])
        if step is None:                                  # every way out is closing in: wait
            self.counts["waits"] += 1
            return Action.stay(self.tick)
        return self.plan_move(obs, ranges, s, step, avoid, tight)

    def plan_move(self, obs: Observation, ranges: list[float], s: Search | LatticeTwin,
                  step: Step, avoid: int, tight: int) -> Action:
        """The move of the plan's ``step`` from the robot's node: a detour of the guard, a
        certified shortcut, or the step itself."""
        n, here = self.at(), s.start
        k, nxt, cost = step
        if k >= 0 and tight >> k & 1 and n not in self.guarded:
            # the guard: a move that is not tight and costs at most one diagonal step more,
            # once per lattice point (so the cost to go still falls between detours)
            alt = self.best_step(s, here, obs.goal_bearing, avoid | tight)
            if alt is not None and alt[0] >= 0 and alt[2] <= cost + DIAG:
                self.guarded.add(n)
                self.counts["guarded_moves"] += 1
                k, nxt, cost = alt
        if k < 0:                                         # only the goal link is left
            if self.memory.moved:
                self.counts["waits"] += 1
                return Action.stay(self.tick)             # something stands at the goal
            return Action.give_up("the goal is within a step but out of sight")
        if ranges[k] <= LEN[k] * self.pitch * (1.0 + TOL):
            # never happens: the memory update above has blocked this edge
            raise PlannerError("nspmr-m planned a move its own ray reads blocked")
        if self.any_angle and not self.memory.moved:
            far = self.shortcut(s, here, k, nxt)
            if far is not None:
                self.counts["shortcut_moves"] += 1
                return self.go(far)
        self.counts["plan_moves"] += 1
        return self.go(s.global_of(nxt))

    def best_step(self, s: Search | LatticeTwin, here: int, theta_d: float,
                  exclude: int | None = None) -> Step | None:
        """argmin of c + g over the successors, ties to Eq. 4 (nearest the goal bearing).

        ``exclude``: None, or a bit mask of the lattice moves not allowed (the goal link
        then is not allowed either).  The compiled twin decides the same in one call.
        """
        if isinstance(s, LatticeTwin):
            return s.best_step(here, theta_d, self.ties == "distance", exclude)
        best: Step | None = None
        best_key = None
        for cost, k, t in s.successors(here):
            if cost == INF or (exclude is not None and (k < 0 or exclude >> k & 1)):
                continue
            if k < 0:
                key = (cost, 0.0, 0)
            elif self.ties == "distance":
                ti, tj = ij_of(s.global_of(t))
                key = (cost, round(math.hypot(ti - self.goal_ij[0], tj - self.goal_ij[1]), 9), k)
            else:
                diff = (ANGLES[k] - theta_d) % _TWO_PI
                dev = min(diff, _TWO_PI - diff)
                key = (cost, round(dev, 9), 0 if diff <= math.pi + 1e-9 else 1)
            if best_key is None or key < best_key:
                best, best_key = (k, t, cost), key
        return best

    def shortcut(self, s: Search | LatticeTwin, here: int, k: int, nxt: int) -> int | None:
        """The farthest point of the plan that a certified straight segment reaches.

        This is the line-of-sight test of Theta* (Nash et al. 2007) used as
        A*'s post-smoothing along the current plan: the segment must lie, with
        its clearance margin, in lattice squares that the memory's free ray
        segments close off (``Memory.square_certified``).
        """
        mem = self.memory
        i0, j0 = ij_of(s.global_of(here))
        margin = self.clearance
        if not mem.segment_certified((i0, j0), (i0, j0), margin):
            return None                                   # the robot's own squares first
        far_nodes = max(2, int(self.lookahead * self.sensor_range / self.pitch))
        gi, gj = self.goal_ij
        best = None
        cur, first, straight = nxt, k, True
        for _ in range(far_nodes):
            if cur == s.GOAL or cur in s.open:
                break                                     # only consistent points of the plan
            ci, cj = ij_of(s.global_of(cur))
            st = self.best_step(s, cur, math.atan2(gj - cj, gi - ci) % _TWO_PI)
            if st is None or st[0] < 0 or st[1] in s.open:
                break
            cur = st[1]
            straight = straight and st[0] == first
            if straight:
                continue                                  # still one lattice line
            ti, tj = ij_of(s.global_of(cur))
            if not mem.segment_certified((i0, j0), (ti, tj), margin):
                break
            best = cur
        return None if best is None else s.global_of(best)
