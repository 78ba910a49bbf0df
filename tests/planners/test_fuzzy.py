"""The fuzzy obstacle avoider (approach [19] of the paper): memberships, rules, motion, watchdogs."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from helpers import assert_collision_free
from nspmr.core.observation import Observation, SensorConfig
from nspmr.evaluation.optimum import shortest_path
from nspmr.planners.fuzzy import (
    RULES,
    STEER,
    Fuzzy,
    defuzzify,
    distance_terms,
    goal_terms,
    rule_strengths,
    steer,
    trapezoid,
    triangle,
)
from nspmr.scenarios.generate import random_polygons, walled_goal

RAYS = 72
ANGLES = SensorConfig(RAYS, 1.0).angles()
DEG = math.pi / 180.0


def fuzzy_for(scen, **options):
    return Fuzzy(step=scen.robot.step, sensor_range=scen.sensor_range, **options)


def observe(ranges, position=(0.0, 0.0), goal=(10.0, 0.0), goal_range=None, step=0):
    """A hand-made observation of the 72-ray ring with range 1 m."""
    ranges = np.asarray(ranges, dtype=float)
    if goal_range is None:
        bearing = math.atan2(goal[1] - position[1], goal[0] - position[0]) % (2 * math.pi)
        goal_range = float(ranges[int(round(bearing / (5 * DEG))) % RAYS])
    return Observation(position=position, goal=goal, angles=ANGLES, ranges=ranges,
                       max_range=1.0, goal_range=goal_range, time=0.0, step=step)


def ring(default=1.0, **sectors):
    """72 readings; ``sectors`` maps 'lo_hi' (degrees, inclusive, may wrap) to a reading."""
    r = np.full(RAYS, default)
    for key, value in sectors.items():
        lo, hi = (float(v.replace("m", "-")) for v in key.split("_"))
        for i, a in enumerate(ANGLES / DEG):
            rel = (a - lo) % 360.0
            if rel <= (hi - lo) % 360.0 + 1e-9:
                r[i] = value
    return r


def planner(heading=0.0, **options):
    p = Fuzzy(step=0.2, sensor_range=1.0, **options)
    p.reset((0.0, 0.0), (10.0, 0.0))
    p.heading = heading
    return p


def move_angle(obs, action):
    x, y = action.target
    return math.degrees(math.atan2(y - obs.position[1], x - obs.position[0])) % 360.0


# ---- step 1: membership functions ----------------------------------------------------------

def test_triangle_and_trapezoid_by_hand():
    assert triangle(0.0, -1.0, 0.0, 1.0) == 1.0
    assert triangle(0.5, -1.0, 0.0, 1.0) == 0.5
    assert triangle(-0.25, -1.0, 0.0, 1.0) == 0.75
    assert triangle(1.0, -1.0, 0.0, 1.0) == 0.0
    assert triangle(-3.0, -1.0, 0.0, 1.0) == 0.0
    assert trapezoid(1.5, 0.0, 1.0, 2.0, 4.0) == 1.0
    assert trapezoid(3.0, 0.0, 1.0, 2.0, 4.0) == 0.5
    assert trapezoid(0.25, 0.0, 1.0, 2.0, 4.0) == 0.25
    # shoulders
    assert trapezoid(-1e9, -math.inf, -math.inf, 0.3, 0.8) == 1.0
    assert trapezoid(1e9, 0.0, 1.0, math.inf, math.inf) == 1.0


def test_distance_terms_are_the_documented_trapezoids():
    assert distance_terms(0.0, 0.3, 0.8) == {"near": 1.0, "far": 0.0}
    assert distance_terms(0.3, 0.3, 0.8) == {"near": 1.0, "far": 0.0}
    assert distance_terms(0.55, 0.3, 0.8)["near"] == pytest.approx(0.5)
    assert distance_terms(0.8, 0.3, 0.8) == {"near": 0.0, "far": 1.0}
    assert distance_terms(1.0, 0.3, 0.8) == {"near": 0.0, "far": 1.0}   # nothing seen: far


def test_goal_terms_are_the_documented_shapes():
    assert goal_terms(0.0) == {"right": 0.0, "ahead": 1.0, "left": 0.0}
    assert goal_terms(math.pi / 8)["left"] == pytest.approx(0.5)
    assert goal_terms(math.pi / 8)["ahead"] == pytest.approx(0.5)
    assert goal_terms(-math.pi / 2) == {"right": 1.0, "ahead": 0.0, "left": 0.0}
    assert goal_terms(math.pi) == {"right": 0.0, "ahead": 0.0, "left": 1.0}


@given(st.floats(0.0, 5.0), st.floats(-math.pi, math.pi))
def test_every_input_partitions_unity(d, phi):
    assert sum(distance_terms(d, 0.3, 0.8).values()) == pytest.approx(1.0)
    assert sum(goal_terms(phi).values()) == pytest.approx(1.0)
    assert all(0.0 <= m <= 1.0 for m in goal_terms(phi).values())


def test_far_is_capped_at_the_sensor_range():
    p = Fuzzy(step=0.2, sensor_range=0.5)
    assert (p.d_near, p.d_far) == (0.25, 0.5)
    p = Fuzzy(step=0.2, sensor_range=5.0)
    assert (p.d_near, p.d_far) == (0.3, 0.8)


# ---- step 2: the rule base -----------------------------------------------------------------

def test_the_rule_base_has_24_rules_covering_every_combination_once():
    assert len(RULES) == 24
    keys = [r[:4] for r in RULES]
    combos = set(itertools.product(("near", "far"), ("near", "far"), ("near", "far"),
                                   ("left", "ahead", "right")))
    assert len(set(keys)) == 24 and set(keys) == combos
    assert {r[4] for r in RULES} <= set(STEER)


def test_the_rules_are_mirror_symmetric_except_the_goal_ahead_tie_break():
    table = {r[:4]: r[4] for r in RULES}
    mirror_goal = {"left": "right", "right": "left", "ahead": "ahead"}
    mirror_steer = {"BR": "BL", "TR": "TL", "Z": "Z", "TL": "TR", "BL": "BR"}
    for (f, lt, r, g), out in table.items():
        if g == "ahead":
            continue
        assert table[(f, r, lt, mirror_goal[g])] == mirror_steer[out]
    # decision: with the goal straight ahead and both ways open, turn left
    assert table[("near", "far", "far", "ahead")] == "TL"
    assert table[("near", "near", "near", "ahead")] == "BL"


def test_a_single_full_rule_defuzzifies_to_its_term_centre():
    for i, rule in enumerate(RULES):
        w = [0.0] * 24
        w[i] = 1.0
        assert defuzzify(w) == pytest.approx(STEER[rule[4]][1], abs=1e-9)


def test_min_for_and():
    # front 0.55 m is near 0.5 / far 0.5; goal 22.5 deg is ahead 0.5 / left 0.5
    w = rule_strengths(0.55, 1.0, 1.0, math.pi / 8, 0.3, 0.8)
    assert w[0] == pytest.approx(0.5)                 # rule 1: far,far,far,left
    assert w[13] == pytest.approx(0.5)                # rule 14: near,far,far,ahead
    assert w[3] == 0.0                                # rule 4 needs the left near
    assert sum(1 for x in w if x > 0) == 4


@pytest.mark.parametrize("front, left, right, phi, expected, rule", [
    (1.0, 1.0, 1.0, 0.0, 0.0, "2: nothing near, goal ahead: keep straight"),
    (1.0, 1.0, 1.0, 90 * DEG, 45.0, "1: nothing near, goal left: turn left"),
    (1.0, 1.0, 1.0, -90 * DEG, -45.0, "3: nothing near, goal right: turn right"),
    (1.0, 0.1, 1.0, 60 * DEG, 0.0, "4: obstacle left, goal left: do not turn into it"),
    (1.0, 1.0, 0.1, -60 * DEG, 0.0, "9: obstacle right, goal right: mirror"),
    (1.0, 0.1, 0.1, 60 * DEG, 0.0, "10: corridor: keep straight"),
    (0.1, 1.0, 1.0, 0.0, 45.0, "14: blocked ahead, goal ahead: turn left"),
    (0.1, 1.0, 1.0, -60 * DEG, -45.0, "15: blocked ahead, goal right: turn right"),
    (0.1, 0.1, 1.0, 60 * DEG, -45.0, "16: blocked ahead and left: turn right"),
    (0.1, 1.0, 0.1, -60 * DEG, 45.0, "21: blocked ahead and right: turn left"),
    (0.1, 0.1, 0.1, 0.0, 90.0, "23: blocked all round: turn back left"),
    (0.1, 0.1, 0.1, -60 * DEG, -90.0, "24: blocked all round, goal right: turn back right"),
])
def test_rules_on_crisp_inputs(front, left, right, phi, expected, rule):
    assert steer(front, left, right, phi, 0.3, 0.8) == pytest.approx(expected, abs=1e-9), rule


@given(st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.floats(-math.pi, math.pi))
def test_the_command_stays_within_the_output_terms(front, left, right, phi):
    s = steer(front, left, right, phi, 0.3, 0.8)
    assert -90.0 <= s <= 90.0


# ---- steps 1-4 on hand-made observations -----------------------------------------------------

def test_free_ring_goal_ahead_moves_one_step_at_the_goal():
    obs = observe(ring())
    a = planner().act(obs)
    assert a.target == pytest.approx((0.2, 0.0))


def test_free_ring_goal_to_the_left_turns_left_by_45_degrees():
    obs = observe(ring(), goal=(0.0, 10.0))
    p = planner(heading=0.0)                            # facing east, the goal is north
    a = p.act(obs)
    assert move_angle(obs, a) == pytest.approx(45.0)
    assert p.heading == pytest.approx(45 * DEG)         # the heading follows the ray taken


def test_wall_ahead_turns_left_when_the_goal_is_ahead():
    obs = observe(ring(m30_30=0.15))                     # rule 14
    a = planner().act(obs)
    assert move_angle(obs, a) == pytest.approx(45.0)


def test_wall_ahead_and_left_turns_right():
    obs = observe(ring(m30_90=0.15))                     # rule 17
    a = planner().act(obs)
    assert move_angle(obs, a) == pytest.approx(315.0)


def test_obstacle_on_the_left_keeps_the_heading_even_with_the_goal_left():
    obs = observe(ring(**{"35_90": 0.15}), goal=(5.0, 8.66))   # goal at 60 deg: rule 4
    a = planner(heading=0.0).act(obs)
    assert move_angle(obs, a) == pytest.approx(0.0)


def test_blocked_all_round_turns_back_and_falls_back_to_the_freest_nearby_ray():
    # rule 23 commands +90 deg, but that ray reads 0.15 m: the freest ray within 90 deg of
    # the command nearest to it is the one at 95 deg
    obs = observe(ring(m90_90=0.15))
    p = planner()
    a = p.act(obs)
    assert move_angle(obs, a) == pytest.approx(95.0)
    assert math.dist(a.target, obs.position) == pytest.approx(0.2)
    assert p.counts["fallback_moves"] == 1


def test_a_short_ray_gives_a_shortened_move_short_of_its_reading():
    # the freest ray anywhere reads 0.25 m: move 0.25 - margin along it
    r = np.full(RAYS, 0.12)
    r[20] = 0.25                                         # 100 deg
    obs = observe(r, goal_range=0.12)
    a = planner().act(obs)
    assert move_angle(obs, a) == pytest.approx(100.0)
    assert math.dist(a.target, obs.position) == pytest.approx(0.15)


def test_no_ray_free_for_a_quarter_step_is_stuck():
    obs = observe(np.full(RAYS, 0.12))
    a = planner().act(obs)
    assert a.gave_up and "stuck" in a.reason


@settings(max_examples=60)
@given(st.lists(st.floats(0.01, 1.0), min_size=RAYS, max_size=RAYS),
       st.floats(0.0, 2 * math.pi), st.floats(0.0, 2 * math.pi))
def test_every_move_runs_along_a_ray_short_of_its_reading_minus_the_margin(ranges, heading, gb):
    goal = (10 * math.cos(gb), 10 * math.sin(gb))
    obs = observe(ranges, goal=goal)
    p = Fuzzy(step=0.2, sensor_range=1.0)
    p.reset((0.0, 0.0), goal)
    p.heading = heading
    a = p.act(obs)
    if a.gave_up:
        assert "stuck" in a.reason
        assert max(ranges) - p.margin < 0.25 * p.step
        return
    length = math.dist(a.target, obs.position)
    k = int(round(move_angle(obs, a) / 5.0)) % RAYS
    assert move_angle(obs, a) == pytest.approx(k * 5.0, abs=1e-6)
    assert 0.25 * p.step - 1e-12 <= length <= p.step + 1e-12
    assert length <= ranges[k] - p.margin + 1e-12


def test_docking_goes_straight_at_a_goal_in_sight_despite_the_wall_beyond_it():
    # the goal is 0.5 m ahead, a wall 0.1 m beyond it fills the front cone
    obs = observe(ring(m30_30=0.6), goal=(0.5, 0.0), goal_range=0.6)
    a = planner().act(obs)
    assert a.target == pytest.approx((0.2, 0.0))
    obs = observe(ring(m30_30=0.3), goal=(0.15, 0.0), goal_range=0.3)
    assert planner().act(obs).target == (0.15, 0.0)


# ---- step 5: the watchdogs -----------------------------------------------------------------

def test_the_loop_watchdog_fires_when_one_state_is_entered_too_often():
    p = planner(revisits=5)
    free = ring()
    for i in range(20):
        pos = (0.25, 0.25) if i % 2 == 0 else (0.75, 0.25)   # two cells, heading east
        a = p.act(observe(free, position=pos, goal=(100.0, 0.25), step=i))
        p.heading = 0.0
        if a.gave_up:
            break
    assert a.gave_up
    assert "fuzzy controller looping: no completeness guarantee" in a.reason
    assert i == 10                                       # the 6th entry into cell (0, 0)
    assert p.events[-1].kind == "loop"


def test_staying_in_one_state_is_not_a_loop():
    p = planner(revisits=2)
    for i in range(10):   # straight on inside one cell with one heading: a single entry
        a = p.act(observe(ring(), position=(0.1 + 0.03 * i, 0.1), goal=(100.0, 0.1), step=i))
        assert not a.gave_up


def test_the_progress_watchdog_fires_after_patience_steps_without_progress():
    p = planner(patience=10)
    for i in range(30):          # moving away from the goal through new cells
        a = p.act(observe(ring(), position=(-0.6 * i, 0.0), step=i))
        if a.gave_up:
            break
    assert a.gave_up and "no progress" in a.reason and "no completeness guarantee" in a.reason
    assert i == 11


def test_options_are_checked():
    with pytest.raises(ValueError):
        Fuzzy(near=0.9, far=0.8)
    with pytest.raises(ValueError):
        Fuzzy(margin=0.0)
    with pytest.raises(ValueError):
        Fuzzy(front_cone=100.0, side_cone=90.0)
    with pytest.raises(ValueError):
        Fuzzy(revisits=0)


def test_the_ring_is_72_rays_with_the_scenarios_range():
    assert Fuzzy(sensor_range=1.0).sensor() == SensorConfig(72, 1.0)
    assert Fuzzy(sensor_range=2.5, rays=36).sensor() == SensorConfig(36, 2.5)


# ---- whole runs ----------------------------------------------------------------------------

def test_paper1_is_reached_without_collision_and_no_longer_than_approach_19():
    scen = nspmr.load_scenario("paper-1")
    r = nspmr.simulate(scen, fuzzy_for(scen))
    assert r.status is nspmr.Status.REACHED, r.message
    assert_collision_free(scen, r)
    assert r.sensor == SensorConfig(72, 1.0)
    # between the true optimum and the paper's 45.6 m for [19] (plus 10 %)
    assert shortest_path(scen).length <= r.path_length <= 1.1 * 45.6


# measured outcomes on the built-in worlds (see the module docstring and the report):
# the controller is reactive, so it is trapped by every basin that faces the goal
BUILTIN_OUTCOMES = {
    "paper-1": "reached",
    "triangles": "reached",
    "spiral": "reached",
    "u-cup": "gave_up",
    "cup-row": "gave_up",
    "maze": "gave_up",
    "walled-goal": "gave_up",
}


@pytest.mark.parametrize("name", sorted(BUILTIN_OUTCOMES))
def test_builtin_worlds_end_cleanly_without_collision(name):
    scen = nspmr.load_scenario(name)
    r = nspmr.simulate(scen, fuzzy_for(scen))
    assert r.status.value == BUILTIN_OUTCOMES[name], r.message
    assert_collision_free(scen, r)
    if r.status is nspmr.Status.GAVE_UP:        # the loop watch: a heuristic, not a verdict
        assert "fuzzy controller looping: no completeness guarantee" in r.message
        assert r.steps < 2000 < r.max_steps          # the watchdog, never the step limit


@pytest.mark.parametrize("size", [2.5, 4.0, 6.5])
def test_on_a_walled_goal_the_stalled_controller_gives_up(size):
    # the world is unreachable, but the loop watch proves nothing: gave_up, not unreachable
    scen = walled_goal(size=size)
    r = nspmr.simulate(scen, fuzzy_for(scen))
    assert r.status is nspmr.Status.GAVE_UP
    assert "no completeness guarantee" in r.message
    assert_collision_free(scen, r)


def test_without_the_watchdog_the_cup_would_run_into_the_step_limit():
    # the loop the watchdog reports is real: switched off, the robot never gets out
    scen = nspmr.load_scenario("u-cup")
    r = nspmr.simulate(scen, fuzzy_for(scen, revisits=10**9, patience=10**9), max_steps=5000)
    assert r.status is nspmr.Status.STEP_LIMIT
    assert_collision_free(scen, r)


@pytest.mark.parametrize("seed", range(1, 6))
def test_seeded_clutter_is_crossed(seed):
    scen = random_polygons(25, seed=seed, density=0.12)
    r = nspmr.simulate(scen, fuzzy_for(scen))
    assert r.status is nspmr.Status.REACHED, r.message
    assert_collision_free(scen, r)


@settings(max_examples=15)
@given(st.integers(8, 30), st.floats(0.04, 0.16), st.integers(0, 10_000))
def test_random_clutter_always_ends_cleanly_and_never_collides(n, density, seed):
    scen = random_polygons(n, density=density, seed=seed)
    r = nspmr.simulate(scen, fuzzy_for(scen))
    assert r.status in (nspmr.Status.REACHED, nspmr.Status.GAVE_UP), r.message
    if r.status is nspmr.Status.GAVE_UP:
        assert "no completeness guarantee" in r.message or "stuck" in r.message
    assert_collision_free(scen, r)
