"""NSPMR: Near-shortest path for Mobile Robot, faithful to the paper.

Source: Hoc Thai Nguyen and Hai Xuan Le, "Path planning and Obstacle
avoidance approaches for Mobile robot", sec. 4.1, Eqs. 2-4, Table 1,
Figs. 5 and 9, priority moving rules I-III.

The robot lives on a square lattice of pitch delta/2 anchored at the start
(Table 1: every move changes x and/or y by delta/2, Fig. 5).  Each step it
reads 8 Boolean sensors I1..I8 (Eq. 3), one per lattice direction, and takes
the valid direction closest to the bearing of the goal (Eqs. 2 and 4),
subject to the three priority moving rules.

Where the paper is silent or inconsistent, this module decides as follows
(each decision is tested in ``tests/planners/test_nspmr.py``):

* Angles.  Table 1 lists compass bearings (0 = north, clockwise) but Eq. 2 is
  a mathematical angle and the worked example of Fig. 6 moves "270 deg" to
  (x, y - delta/2), i.e. south.  We use mathematical angles throughout:
  direction k points at k * 45 deg from +x, counter-clockwise, so I1 looks
  east as the text says.  Table 1's bearing b is our angle 90 deg - b.
* Eq. 3 in two tiers.  A direction is *open* when its ray is free for
  min(d, distance to the goal): Eq. 3, with the paper's exception for a goal
  nearer than the first obstacle.  It is *passable* when the lattice step
  itself is free.  The robot chooses among open directions first and among
  passable ones only when none is open; rules I-III apply to both.  Read
  literally (``literal_eq3=True``), Eq. 3 blocks every direction in any room
  narrower than 2d, which contradicts Table 6 (longer range, shorter path).
  Every move must be passable, whatever d: when d is shorter than the step
  the sensor is cast at least one diagonal step far, so "the step decides".
* Ties in Eq. 4 (two directions equally far from the goal bearing) go to the
  counter-clockwise one.  This reproduces the paper's choice at C1 in Table 4,
  where the robot at (5.3, 5.3) with the goal at 45 deg turns north, not east.
* Rule I forbids exactly the reversal of the previous move.
* Rule II is keyed on integer lattice coordinates: from each lattice point
  each of the 8 directions is used at most once.
* Rule III: when no direction is left, the robot steps back along its own
  trajectory (a stack of the points it moved forward through), marks the
  point it leaves dead and never moves forward into a dead point again.
* Exhaustion: when rule III would step back past the start, every lattice
  move reachable from the start has been tried and the answer is
  ``unreachable`` (:meth:`Action.declare_unreachable`).  Rules II and III make
  the motion a depth-first search of the lattice, so in a bounded world this
  verdict is exact on the lattice.  With rule III disabled (an ablation), a
  robot with no valid direction left stops without having searched
  everything: that proves nothing, and the answer is ``gave_up``.
* The goal is usually off the lattice: when it lies within one diagonal step
  and the ray towards it is free, the robot moves straight onto it.

Changing worlds (both off by default, so the planner above is the paper's,
which says NSPMR works "in static and dynamic environments" but never how its
memory ages).  ``forget_after`` = T seconds: when the search is exhausted the
robot waits T, forgets every rule II and III mark and searches again from
where it stands (a dead point may have opened), giving up after ``retries``
searches (``gave_up``: there, an exhausted search proves nothing about later);
something in its way back (rule III) makes it wait T/10 and look again.
Blocked directions are never remembered, so one is tried again once free.
``caution`` = c metres: with an obstacle nearer than c, the robot waits one
step's time and senses again; rays whose readings shrank meanwhile (something
closing in), and their neighbours, are left out of that move.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from nspmr.core.observation import Observation, Point, SensorConfig
from nspmr.planners.options import option

from ..base import Action, Planner
from ..lattice import ANGLES, DI, DJ  # direction k: offset (DI[k], DJ[k]) at k * 45 deg

_EPS = 1e-9
_TWO_PI = 2.0 * math.pi


def opposite(k: int) -> int:
    return (k + 4) % 8


def direction_between(a: tuple[int, int], b: tuple[int, int]) -> int:
    """The lattice direction from point a to its neighbour b."""
    return DI_DJ_TO_K[(b[0] - a[0], b[1] - a[1])]


DI_DJ_TO_K = {(DI[k], DJ[k]): k for k in range(8)}


@dataclass(frozen=True)
class NSPMRTwin:
    """What the compiled twin of NSPMR's run (:mod:`nspmr.kernels.nspmr_run`) needs."""

    pitch: float
    sensor_range: float
    lengths: tuple[float, ...]     # the 8 move lengths, axis and diagonal
    angles: tuple[float, ...]      # the 8 lattice directions (Table 1)
    rule_i: bool
    rule_ii: bool
    rule_iii: bool
    literal_eq3: bool


@dataclass
class NSPMR(Planner):
    """The paper's planner; see the module docstring for every decision."""

    name = "nspmr"
    reference = "Nguyen & Le, NSPMR, sec. 4.1 (Eqs. 2-4, Table 1, rules I-III)"

    rule_i: bool = option(True, doc="rule I: prefer the goal direction (Eq. 4)")
    rule_ii: bool = option(True, doc="rule II: mark lattice points left behind")
    rule_iii: bool = option(True, doc="rule III: mark dead ends")
    literal_eq3: bool = option(False, doc="Eq. 3 as printed")
    #: changing worlds (not in the paper, off by default): seconds after which an
    #: exhausted search forgets its rule II and III marks and starts again
    forget_after: float | None = option(None, kind="float", low=0.0, low_open=True,
                                        doc="seconds; none: never forget")
    retries: int = option(10, low=0, high=10**12, doc="searches after forgetting")
    #: changing worlds (off by default): within this distance of an obstacle, look
    #: twice (wait one step's time) before moving, and avoid rays that shrank
    caution: float | None = option(None, kind="float", low=0.0, low_open=True,
                                   doc="m; none: no caution")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.rays not in (None, 8):
            self.refuse("rays", f"nspmr uses exactly the 8 lattice rays I1..I8 (Table 1), "
                        f"not {self.rays}")
        self.pitch = self.step / 2.0  # Table 1: moves of delta/2
        self._len = tuple(self.pitch * (math.sqrt(2.0) if k % 2 else 1.0) for k in range(8))

    def sensor(self) -> SensorConfig:
        # 8 rays I1..I8 along the lattice directions (Table 1); never shorter
        # than a diagonal step, so that every move is checked by its own ray
        reach = self._len[1] * (1.0 + 1e-6)
        return SensorConfig(rays=8, range=max(float(self.sensor_range), reach))

    def compiled_twin(self) -> NSPMRTwin | None:
        """The compiled twin's parameters; None with ``forget_after`` or ``caution`` set."""
        if type(self) is not NSPMR or self.forget_after is not None or self.caution is not None:
            return None                         # a subclass may decide otherwise
        return NSPMRTwin(float(self.pitch), float(self.sensor_range), self._len, tuple(ANGLES),
                         bool(self.rule_i), bool(self.rule_ii), bool(self.rule_iii),
                         bool(self.literal_eq3))

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        self.start = (float(start[0]), float(start[1]))
        self.goal = (float(goal[0]), float(goal[1]))
        self.node = (0, 0)                      # lattice coordinates of the robot
        self.prev_dir: int | None = None        # direction of the last move (rule I)
        self.used: dict[tuple[int, int], int] = {}   # rule II: bitmask of used directions
        self.dead: set[tuple[int, int]] = set()      # rule III: dead points
        self.trail: list[tuple[int, int]] = [(0, 0)]  # own trajectory, for stepping back
        self.counts = {"open_moves": 0, "passable_moves": 0, "step_backs": 0}
        self.searches = 1                       # with forget_after: searches begun
        self.waiting_until: float | None = None
        self.look: tuple | None = None          # with caution: (node, time, ranges)
        self.tick = 1e-3                        # a step's duration, learnt from the clock
        self.last_time = 0.0

    def point(self, node: tuple[int, int]) -> Point:
        """World coordinates of a lattice point (no drift: always from the start)."""
        return (self.start[0] + self.pitch * node[0], self.start[1] + self.pitch * node[1])

    def stats(self) -> dict:
        return {**self.counts, "dead_points": len(self.dead),
                "lattice_points_visited": len(self.used) + 1}

    def choose(self, obs: Observation, avoid: int = 0) -> int | None:
        """Eq. 4 over the valid directions, after rules I-III; None if none is left.

        ``avoid`` is a bitmask of directions to leave out this once (caution).
        """
        ranges = obs.ranges
        dist = obs.goal_distance
        theta_d = obs.goal_bearing                       # Eq. 2
        need = min(self.sensor_range, dist)              # Eq. 3, goal nearer than obstacle
        i, j = self.node
        used = self.used.get(self.node, 0)
        best = None
        best_key = None
        for k in range(8):
            if self.rule_i and self.prev_dir is not None and k == opposite(self.prev_dir):
                continue                                 # rule I: no reversal
            if self.rule_ii and used >> k & 1:
                continue                                 # rule II: used from here before
            if self.rule_iii and (i + DI[k], j + DJ[k]) in self.dead:
                continue                                 # rule III: never re-enter a dead point
            if avoid >> k & 1:
                continue                                 # caution: something is closing in
            r = float(ranges[k])
            if r <= self._len[k] + _EPS:
                continue                                 # the step itself is blocked
            is_open = r >= need                          # Eq. 3
            if self.literal_eq3 and not is_open:
                continue
            diff = (ANGLES[k] - theta_d) % _TWO_PI
            ccw = diff <= math.pi + _EPS                 # tie-break: counter-clockwise first
            dev = min(diff, _TWO_PI - diff)              # |theta_i - theta_d| of Eq. 4
            key = (0 if is_open else 1, round(dev, 9), 0 if ccw else 1)
            if best_key is None or key < best_key:
                best, best_key = k, key
        return best

    def act(self, obs: Observation) -> Action:
        dist = obs.goal_distance
        if obs.time > self.last_time:
            self.tick = obs.time - self.last_time
        self.last_time = obs.time
        avoid = 0
        if self.caution is not None:
            look = self._look_twice(obs, self.caution)
            if isinstance(look, Action):
                return look
            avoid = look
        if dist <= self._len[1] + _EPS and obs.goal_range > dist + _EPS and not avoid:
            return Action.move_to(self.goal)             # last step onto the goal
        k = self.choose(obs, avoid)
        if k is not None:
            if self.rule_ii:
                self.used[self.node] = self.used.get(self.node, 0) | (1 << k)
            if float(obs.ranges[k]) >= min(self.sensor_range, dist):
                self.counts["open_moves"] += 1
            else:
                self.counts["passable_moves"] += 1
            self.node = (self.node[0] + DI[k], self.node[1] + DJ[k])
            self.prev_dir = k
            self.trail.append(self.node)
            return Action.move_to(self.point(self.node))
        if not self.rule_iii:
            return Action.give_up("no valid direction left (rule III disabled)")
        # rule III: step back along the own trajectory and mark this point dead
        if len(self.trail) <= 1:
            return self._exhausted(obs)
        back = self.trail[-2]
        k_back = direction_between(self.node, back)
        if self.forget_after is not None and float(obs.ranges[k_back]) <= self._len[k_back] + _EPS:
            # a changing world: something moved into the way back; let it pass
            return Action.stay(self.forget_after / 10.0)
        self.dead.add(self.node)
        self.trail.pop()
        self.prev_dir = k_back
        self.node = back
        self.counts["step_backs"] += 1
        return Action.move_to(self.point(back))

    def _look_twice(self, obs: Observation, caution: float) -> Action | int:
        """Caution (``caution`` metres) in a changing world: a wait, or the directions to
        avoid now."""
        ranges = obs.ranges
        if float(ranges.min()) >= caution:
            self.look = None
            return 0
        if self.look is None or self.look[0] != self.node:
            self.look = (self.node, obs.time, ranges.copy())
            return Action.stay(self.tick)                # look twice before moving
        _, _, before = self.look
        self.look = None
        shrank = ranges < before - 1e-9                  # something moved closer
        avoid = 0
        for k in range(8):
            if shrank[k]:
                avoid |= (1 << k) | (1 << ((k + 1) % 8)) | (1 << ((k - 1) % 8))
        if avoid == 0xFF:
            # closing in from everywhere: move along the freest ray that did not shrink
            # the most, rather than wait to be hit
            avoid = 0xFF & ~(1 << int((ranges - before).argmax()))
        return avoid

    def _exhausted(self, obs: Observation) -> Action:
        """Rule III would step back past the start."""
        reason = ("rule III would step back past the start: every lattice direction "
                  "reachable from the start has been tried")
        if self.forget_after is None:
            return Action.declare_unreachable(reason)
        # a changing world: wait, forget the marks, and search again from here
        if self.searches > self.retries:
            return Action.give_up(f"{reason}, in {self.searches} searches "
                                  f"{self.forget_after:g} s apart")
        if self.waiting_until is None:
            self.waiting_until = obs.time + self.forget_after
        if obs.time < self.waiting_until - 1e-12:
            return Action.stay(self.waiting_until - obs.time)
        self.waiting_until = None
        self.searches += 1
        self.used.clear()
        self.dead.clear()
        self.trail = [self.node]
        self.prev_dir = None
        self.mark("forget", obs, f"search {self.searches}")
        return self.act(obs)
