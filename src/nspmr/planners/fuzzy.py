"""A fuzzy-logic obstacle avoider, in the manner of approach [19] of the NSPMR paper.

Source: Xi Li and Byung-Jae Choi, "Design of obstacle avoidance system for
mobile robot using fuzzy logic systems", International Journal of Smart Home
7(3), 2013; as cited in sec. 2 and Table 5 of the NSPMR paper (Nguyen & Le),
which says only that [19] uses ultrasonic range sensors and "a fuzzy logic
system with 24 control rules" to avoid obstacles in unknown worlds, that the
paper's scenario 1 (``paper-1``) is the workspace of [19], and that [19]
travels 45.6 m there.  We could not find the text of [19] itself (its
membership functions, its numbers or its rule table), so everything below
that the NSPMR paper does not state is our own design, chosen once from the
robot's size and sensor range and not tuned to any world.

The controller, one step at a time:

1. Inputs (fuzzification).  The robot keeps its own heading theta (the
   sensor ring is fixed in the world frame; the heading starts at the goal
   bearing).  Relative to theta it reads four crisp inputs:

   * ``front``: the shortest reading in the cone |a - theta| <= 30 deg,
   * ``left``:  the shortest reading in 30 deg < a - theta <= 90 deg,
   * ``right``: the shortest reading in -90 deg <= a - theta < -30 deg,
   * ``goal angle`` phi: the goal bearing minus theta, in (-180, 180] deg
     (math convention: positive is to the left).

   Each distance has two terms, ``near`` (trapezoid: 1 up to ``near`` metres,
   falling linearly to 0 at ``far`` metres) and ``far`` (its complement), so
   that a reading of the full range, "nothing seen", is fully far.  The goal
   angle has three: ``right`` (1 at phi <= -45 deg, falling to 0 at 0),
   ``ahead`` (triangle -45, 0, 45 deg) and ``left`` (mirror of right).  Each
   input's terms sum to 1.

2. Rule base (inference).  The 24 rules of :data:`RULES` cover every
   combination 2 x 2 x 2 x 3 of the terms: 8 obstacle situations times 3 goal
   directions.  A rule's strength is the minimum of its four memberships
   (min for AND).

3. Output (implication, aggregation, defuzzification).  The steering command
   (the change of heading) has five triangular terms, :data:`STEER` (big
   right -90, turn right -45, zero, turn left +45, big left +90 deg).  Each
   rule clips its output term at its strength (min implication), the clipped
   terms are joined by max, and the command is the centroid of that union,
   computed on a 1-degree grid of the output universe [-135, 135] deg.

4. Motion.  The commanded heading is theta + steer.  The robot moves along
   the ray of its ring nearest the commanded heading, a full step if that
   ray reads at least a step plus ``margin``.  Otherwise it takes the freest
   ray within 90 deg of the command (ties: the one nearest the command),
   and failing that the freest ray of the whole ring, moving
   min(step, reading - margin), at least a quarter of a step.  Every move
   runs along one of the robot's rays and is shorter than its reading, so it
   is collision-free by construction.  The heading becomes the direction of
   the ray actually taken.

5. Termination.  A fuzzy controller is reactive and has no completeness
   guarantee: in a cup it can circle forever.  So the planner watches itself:

   * Looping: it keeps a coarse grid of its own positions (cells of
     ``cell`` metres) and 8 heading bins of 45 deg.  Each time it *enters*
     a (cell, heading bin) state, i.e. the state differs from the previous
     step's, that state's count goes up; when one state has been entered
     more than ``revisits`` times, the planner gives up (status ``gave_up``,
     "fuzzy controller looping: no completeness guarantee"): the watch is a
     heuristic and proves nothing about the goal.  In a bounded
     world the states are finite, so this alone ends every run.
   * No progress: when the best distance to the goal so far has not improved
     by a cell for ``patience`` steps, it gives up too (``gave_up``); this
     ends runs that wander off in an unbounded world.
   * Stuck: when no ray of the ring allows a quarter step, ``gave_up``.

   None of the three is a verdict: this planner never answers ``unreachable``.

   Together they bound every run, bounded world or not: the best distance
   can improve by a cell at most d0 / ``cell`` times (d0 the start's distance
   to the goal), and each improvement must come within ``patience`` steps,
   so no run is longer than (d0 / ``cell`` + 1) * (``patience`` + 1) steps.
   ``step_limit`` is never the way this planner stops, as long as the
   simulator's limit is above that bound; in practice the loop watchdog
   fires within a few hundred steps of the robot being trapped.

Decisions where the source is unknown (each is tested in
``tests/planners/test_fuzzy.py``):

* The cones (front +-30 deg, sides 30-90 deg), the distance terms
  (``near`` = 0.3 m, ``far`` = 0.8 m, i.e. 1.5 and 4 robot lengths of the
  paper's 0.2 m robot, within its 1 m range; ``far`` is capped at the sensor
  range and ``near`` at half of ``far``), the goal-angle terms (+-45 deg) and
  the steering terms (+-45 and +-90 deg) are ours.
* The rule table is ours, built from the usual obstacle-avoidance reasoning:
  with nothing near, steer towards the goal; with an obstacle on one side,
  never turn into it (keep straight, i.e. follow it, unless the goal is on
  the other side); with the front blocked, turn to the free side, towards
  the goal when both sides are free, and *left* when the goal is straight
  ahead (a fixed tie-break); with all three blocked, turn back (big turn to
  the goal's side, left when it is straight ahead).
* Mamdani inference with centroid defuzzification (not the weighted average).
* The heading starts at the goal bearing.
* Docking: within ``far`` of the goal with the goal ray free, the robot moves
  straight at the goal (obstacles beyond the goal do not matter); within a
  step, it moves onto it.  The rule base is not consulted then.
* The loop and progress watchdogs of step 5 (cell 0.5 m, 5 entries,
  patience 1500 steps) are ours: [19] as described has none.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nspmr.core.observation import Observation, Point, SensorConfig
from nspmr.planners.options import MAX_RAYS, option

from .base import Action, Planner

_TWO_PI = 2.0 * math.pi
_EPS = 1e-9


# ---- step 1: membership functions -------------------------------------------------------

def triangle(x: float, a: float, b: float, c: float) -> float:
    """Triangular membership: 0 at a and c, 1 at b, linear in between (a <= b <= c)."""
    return trapezoid(x, a, b, b, c)


def trapezoid(x: float, a: float, b: float, c: float, d: float) -> float:
    """Trapezoidal membership: 0 up to a, rising to 1 at b, 1 up to c, falling to 0 at d.

    ``a = b = -inf`` gives a left shoulder (1 for every x <= c), ``c = d = inf``
    a right shoulder.
    """
    if x < b:
        if x <= a:
            return 0.0
        return (x - a) / (b - a)
    if x > c:
        if x >= d:
            return 0.0
        return (d - x) / (d - c)
    return 1.0


def distance_terms(d: float, near: float, far: float) -> dict[str, float]:
    """The two terms of a distance input: ``near`` and ``far`` (they sum to 1)."""
    mu_near = trapezoid(d, -math.inf, -math.inf, near, far)
    return {"near": mu_near, "far": 1.0 - mu_near}


GOAL_SPREAD = math.radians(45.0)   # where "goal left/right" becomes fully true


def goal_terms(phi: float) -> dict[str, float]:
    """The three terms of the goal angle phi (radians, left positive): right, ahead, left."""
    s = GOAL_SPREAD
    return {"right": trapezoid(phi, -math.inf, -math.inf, -s, 0.0),
            "ahead": triangle(phi, -s, 0.0, s),
            "left": trapezoid(phi, 0.0, s, math.inf, math.inf)}


# ---- step 3: the output terms (steering command, degrees, left positive) -----------------

STEER: dict[str, tuple[float, float, float]] = {
    "BR": (-135.0, -90.0, -45.0),   # big right: turn back
    "TR": (-90.0, -45.0, 0.0),      # turn right
    "Z": (-45.0, 0.0, 45.0),        # keep the heading
    "TL": (0.0, 45.0, 90.0),        # turn left
    "BL": (45.0, 90.0, 135.0),      # big left: turn back
}
UNIVERSE = np.arange(-135.0, 135.0 + 0.5, 1.0)   # the output universe, 1-degree grid


# ---- step 2: the rule base ---------------------------------------------------------------

RULES: tuple[tuple[str, str, str, str, str], ...] = (
    #  front   left    right   goal      steer        situation
    ("far",  "far",  "far",  "left",  "TL"),   # 1   nothing near: steer for the goal
    ("far",  "far",  "far",  "ahead", "Z"),    # 2
    ("far",  "far",  "far",  "right", "TR"),   # 3
    ("far",  "near", "far",  "left",  "Z"),    # 4   obstacle on the left: do not turn into it
    ("far",  "near", "far",  "ahead", "Z"),    # 5
    ("far",  "near", "far",  "right", "TR"),   # 6
    ("far",  "far",  "near", "left",  "TL"),   # 7   obstacle on the right: mirror of 4-6
    ("far",  "far",  "near", "ahead", "Z"),    # 8
    ("far",  "far",  "near", "right", "Z"),    # 9
    ("far",  "near", "near", "left",  "Z"),    # 10  corridor: keep straight
    ("far",  "near", "near", "ahead", "Z"),    # 11
    ("far",  "near", "near", "right", "Z"),    # 12
    ("near", "far",  "far",  "left",  "TL"),   # 13  blocked ahead only: turn to the goal's side
    ("near", "far",  "far",  "ahead", "TL"),   # 14    (left when the goal is straight ahead)
    ("near", "far",  "far",  "right", "TR"),   # 15
    ("near", "near", "far",  "left",  "TR"),   # 16  blocked ahead and left: turn right
    ("near", "near", "far",  "ahead", "TR"),   # 17
    ("near", "near", "far",  "right", "TR"),   # 18
    ("near", "far",  "near", "left",  "TL"),   # 19  blocked ahead and right: turn left
    ("near", "far",  "near", "ahead", "TL"),   # 20
    ("near", "far",  "near", "right", "TL"),   # 21
    ("near", "near", "near", "left",  "BL"),   # 22  blocked all round: turn back
    ("near", "near", "near", "ahead", "BL"),   # 23
    ("near", "near", "near", "right", "BR"),   # 24
)


def wrap(a: float) -> float:
    """An angle in (-pi, pi]."""
    a = math.fmod(a, _TWO_PI)
    if a <= -math.pi:
        a += _TWO_PI
    elif a > math.pi:
        a -= _TWO_PI
    return a


def rule_strengths(front: float, left: float, right: float, phi: float,
                   near: float, far: float) -> list[float]:
    """Step 2: the firing strength of each rule of :data:`RULES` (min for AND)."""
    mu = {"front": distance_terms(front, near, far), "left": distance_terms(left, near, far),
          "right": distance_terms(right, near, far), "goal": goal_terms(phi)}
    return [min(mu["front"][f], mu["left"][lt], mu["right"][r], mu["goal"][g])
            for f, lt, r, g, _ in RULES]


def defuzzify(strengths: list[float]) -> float:
    """Step 3: clip each rule's output term at its strength, join by max, take the centroid.

    Returns the steering command in degrees (left positive).
    """
    union = np.zeros_like(UNIVERSE)
    for w, rule in zip(strengths, RULES):
        if w <= 0.0:
            continue
        a, b, c = STEER[rule[4]]
        shape = np.clip(np.minimum((UNIVERSE - a) / (b - a), (c - UNIVERSE) / (c - b)), 0.0, 1.0)
        union = np.maximum(union, np.minimum(shape, w))
    total = float(union.sum())
    if total <= 0.0:
        return 0.0   # cannot happen: every input's terms sum to 1, so some rule fires
    return float((UNIVERSE * union).sum() / total)


def steer(front: float, left: float, right: float, phi: float, near: float, far: float) -> float:
    """Steps 2-3: the steering command (degrees, left positive) for crisp inputs."""
    return defuzzify(rule_strengths(front, left, right, phi, near, far))


@dataclass
class Fuzzy(Planner):
    """A 24-rule Mamdani controller with self-watching termination; see the module docstring."""

    name = "fuzzy"
    reference = "Li & Choi 2013, fuzzy obstacle avoidance (24 rules), approach [19] of the paper"

    #: each of the five cones needs a ray: at least a ray every 45 degrees
    rays: int | None = option(None, kind="int", low=8, high=MAX_RAYS,
                              doc="ring size (at least 8); none: 72")
    near: float = option(0.3, low=0.0, low_open=True,
                         doc="an obstacle nearer than this is fully 'near' (m)")
    far: float = option(0.8, low=0.0, low_open=True,
                        doc="... farther than this fully 'far' (m; capped at the range)")
    front_cone: float = option(30.0, low=0.0, low_open=True, high=180.0,
                               doc="half-width of the front cone (deg)")
    side_cone: float = option(90.0, low=0.0, low_open=True, high=180.0,
                              doc="outer edge of the left and right cones (deg)")
    margin: float = option(0.1, low=0.0, low_open=True,
                           doc="every move stops this short of its ray's reading (m)")
    cell: float = option(0.5, low=0.0, low_open=True,
                         doc="loop watchdog: cell of the coarse position grid (m)")
    revisits: int = option(5, low=1, high=10**12,
                           doc="loop watchdog: entries allowed into one (cell, heading bin)")
    patience: int = option(1500, low=1, high=10**12,
                           doc="progress watchdog: steps allowed without getting a cell nearer")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.near >= self.far:
            self.refuse("near", f"must be less than far ({self.far}), got {self.near}")
        if not self.front_cone < self.side_cone:
            self.refuse("front_cone", f"must be less than side_cone ({self.side_cone}), "
                        f"got {self.front_cone}")
        # step 1: "far" cannot be beyond what the sensor can see
        self.d_far = min(float(self.far), float(self.sensor_range))
        self.d_near = min(float(self.near), 0.5 * self.d_far)

    def sensor(self) -> SensorConfig:
        # a dense ring (5 degrees) with the scenario's range
        return SensorConfig(rays=self.rays or 72, range=float(self.sensor_range))

    def reset(self, start: Point, goal: Point) -> None:
        super().reset(start, goal)
        self.heading = math.atan2(goal[1] - start[1], goal[0] - start[0])  # decision: face the goal
        self.visits: dict[tuple[int, int, int], int] = {}
        self.last_state: tuple[int, int, int] | None = None
        self.best = math.hypot(goal[0] - start[0], goal[1] - start[1])
        self.best_step = 0
        self.counts = {"rule_moves": 0, "fallback_moves": 0, "docking_moves": 0}

    def stats(self) -> dict:
        return {**self.counts, "states_visited": len(self.visits)}

    # ---- step 1: crisp inputs -------------------------------------------------------------
    def inputs(self, obs: Observation) -> tuple[float, float, float, float]:
        """front, left and right distances (minimum over each cone) and the goal angle."""
        rel = (obs.angles - self.heading + math.pi) % _TWO_PI - math.pi   # in [-pi, pi)
        fc, sc = math.radians(self.front_cone), math.radians(self.side_cone)
        tol = 1e-9
        front_mask = np.abs(rel) <= fc + tol
        left_mask = (rel > fc + tol) & (rel <= sc + tol)
        right_mask = (rel < -fc - tol) & (rel >= -sc - tol)

        def nearest(mask: np.ndarray) -> float:
            return float(obs.ranges[mask].min()) if mask.any() else float(obs.max_range)

        phi = wrap(obs.goal_bearing - self.heading)
        return nearest(front_mask), nearest(left_mask), nearest(right_mask), phi

    def command(self, obs: Observation) -> float:
        """Steps 1-3: the commanded heading (radians)."""
        front, left, right, phi = self.inputs(obs)
        return self.heading + math.radians(steer(front, left, right, phi, self.d_near, self.d_far))

    # ---- step 4: motion along a ray --------------------------------------------------------
    def choose_ray(self, obs: Observation, heading: float) -> tuple[int, float] | None:
        """The ray to move along and the move's length, or None if no ray allows a quarter step."""
        n = len(obs.angles)
        spacing = _TWO_PI / n
        k = int(round((heading % _TWO_PI) / spacing)) % n
        usable = obs.ranges - self.margin
        if usable[k] >= self.step:
            return k, self.step                          # the ray nearest the command
        for half in (n // 4, n // 2):                    # the freest ray within 90 deg, then anywhere
            offsets = sorted(range(-half, half + 1), key=abs)
            best = max(offsets, key=lambda o: (usable[(k + o) % n], -abs(o)))
            j = (k + best) % n
            if usable[j] >= 0.25 * self.step:
                return j, min(self.step, float(usable[j]))
        return None

    def act(self, obs: Observation) -> Action:
        x, y = obs.position
        d = obs.goal_distance
        # step 5: the watchdogs
        if d < self.best - self.cell:
            self.best, self.best_step = d, obs.step
        elif obs.step - self.best_step > self.patience:
            self.mark("loop", obs, "no progress")
            return Action.give_up(f"fuzzy controller making no progress towards the goal for "
                                  f"{self.patience} steps: no completeness guarantee")
        state = (math.floor(x / self.cell), math.floor(y / self.cell),
                 int(round((self.heading % _TWO_PI) / (math.pi / 4))) % 8)
        if state != self.last_state:
            self.visits[state] = self.visits.get(state, 0) + 1
            self.last_state = state
            if self.visits[state] > self.revisits:
                self.mark("loop", obs, f"cell {state[:2]}, heading bin {state[2]}")
                return Action.give_up(
                    f"fuzzy controller looping: no completeness guarantee (entered cell "
                    f"{state[:2]} with heading bin {state[2]} {self.visits[state]} times)")
        # docking (decision): the goal is near and the way to it is seen to be free
        if d <= self.d_far and obs.goal_range > d + _EPS:
            self.counts["docking_moves"] += 1
            self.heading = obs.goal_bearing
            gx, gy = obs.goal
            if d <= self.step:
                return Action.move_to((gx, gy))
            return Action.move_to((x + self.step * (gx - x) / d, y + self.step * (gy - y) / d))
        # steps 1-3: the fuzzy steering command
        wanted = self.command(obs)
        # step 4: move along the ray nearest the command, or the freest nearby one
        choice = self.choose_ray(obs, wanted)
        if choice is None:
            return Action.give_up("fuzzy controller stuck: no ray is free for a quarter step")
        k, length = choice
        a = float(obs.angles[k])
        n = len(obs.angles)
        if k == int(round((wanted % _TWO_PI) / (_TWO_PI / n))) % n:
            self.counts["rule_moves"] += 1
        else:
            self.counts["fallback_moves"] += 1
        self.heading = a
        return Action.move_to((x + length * math.cos(a), y + length * math.sin(a)))
