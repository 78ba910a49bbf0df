"""A fuzzy-logic obstacle avoider, in the manner of approach [19] of the NSPMR paper.

Source: Xi Li and Byung-Jae Choi, "Design of obstacle avoidance system for mobile robot
using fuzzy logic systems", International Journal of Smart Home 7(3), 2013, as cited in
sec. 2 and Table 5 of the NSPMR paper (Nguyen & Le): [19] uses ultrasonic range sensors
and "a fuzzy logic system with 24 control rules" in unknown worlds, its workspace is the
paper's scenario 1 (``paper-1``), where it travels 45.6 m.  We could not find the text of
[19] (its membership functions, numbers or rule table), so all the rest is our own
design, chosen once from the robot's size and sensor range and tuned to no world.

The controller, one step at a time:

1. Fuzzification.  The robot keeps its own heading theta (starting at the goal bearing;
   the ring is fixed in the world frame) and reads four crisp inputs relative to it: the
   shortest reading ``front`` (|a - theta| <= 30 deg), ``left`` (30 to 90 deg) and
   ``right`` (-90 to -30 deg), and the goal angle phi (goal bearing - theta, left
   positive).  A distance is ``near`` (1 up to ``near`` m, falling linearly to 0 at
   ``far`` m) or ``far`` (its complement: a full-range reading is fully far); phi is
   ``right`` (1 at <= -45 deg, 0 at 0), ``ahead`` (triangle -45, 0, 45) or ``left``.
   Each input's terms sum to 1.
2. Inference.  The 24 rules of :data:`RULES` cover the 2 x 2 x 2 x 3 combinations
   (8 obstacle situations x 3 goal directions); a rule's strength is the minimum of
   its four memberships.
3. Defuzzification.  The steering command has five triangular terms (:data:`STEER`:
   -90, -45, 0, +45, +90 deg); each rule clips its term at its strength (min
   implication), the clipped terms are joined by max, and the command is the centroid
   of the union on a 1-degree grid of [-135, 135] deg (Mamdani, not a weighted average).
4. Motion.  The robot moves along the ray nearest theta + steer, a full step if that
   ray reads at least a step plus ``margin``; otherwise along the freest ray within
   90 deg of the command (ties: nearest the command), failing that the freest ray of
   the ring, min(step, reading - margin), at least a quarter step.  Every move runs
   along a ray and is shorter than its reading: collision-free by construction.  The
   heading becomes the ray taken.  Docking: within ``far`` of the goal with the goal
   ray free the robot moves straight at the goal (onto it within a step), without the
   rules.
5. Termination.  A reactive controller has no completeness guarantee, so the planner
   watches itself and gives up (``gave_up``, never ``unreachable``: none is a verdict)
   when it *enters* one (cell of ``cell`` m, 45-deg heading bin) state more than
   ``revisits`` times (looping), when its best distance to the goal has not improved
   by a cell for ``patience`` steps (wandering), or when no ray allows a quarter step
   (stuck).  Together they bound every run: the best distance improves by a cell at
   most d0 / ``cell`` times, each within ``patience`` steps, so no run exceeds
   (d0 / ``cell`` + 1) (``patience`` + 1) steps.

Decisions where the source is unknown (each tested in ``tests/planners/test_fuzzy.py``):
the cones (front +-30 deg, sides 30-90 deg); ``near`` = 0.3 m and ``far`` = 0.8 m (1.5
and 4 lengths of the paper's 0.2 m robot, within its 1 m range; ``far`` capped at the
sensor range, ``near`` at half of ``far``); the goal terms (+-45 deg) and steering terms
(+-45, +-90 deg); the rule table, from the usual avoidance reasoning (with nothing near,
steer for the goal; never turn into an obstacle on one side, keep straight beside it
unless the goal is on the other side; with the front blocked, turn to the free side,
to the goal's side when both are free, *left* when the goal is straight ahead; with all
three blocked, turn back to the goal's side, left when it is ahead); the heading's start
at the goal bearing; docking; and the watchdogs (cell 0.5 m, 5 entries, patience 1500
steps), of which [19] as described has none.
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
