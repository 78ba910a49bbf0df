"""Scenario files, built-ins and the round trip through YAML."""

import pytest
import yaml

import nspmr
from nspmr.scenarios.catalogue import BUILTIN
from nspmr.scenarios.spec import ScenarioError, parse_scenario, scenario_from_dict


def test_paper1_is_table3_with_the_typo_fixed():
    s = nspmr.load_scenario("paper-1")
    assert s.start == (0.0, 0.0) and s.goal == (25.0, 25.0)
    assert s.obstacles[2][1] == (20.2, 12.0)        # Table 3 prints "(20,2, 12)"
    assert s.sensor_range == 1.0 and s.robot.speed == 10.0
    assert s.bounds is None


@pytest.mark.parametrize("name", list(BUILTIN))
def test_every_builtin_round_trips_through_yaml(name):
    s = nspmr.load_scenario(name)
    again = parse_scenario(yaml.safe_dump(s.to_dict()), source=f"{name}.yaml")
    assert again.obstacles == s.obstacles
    assert (again.start, again.goal, again.bounds) == (s.start, s.goal, s.bounds)
    assert again.robot == s.robot and again.sensor_range == s.sensor_range


def test_defaults_and_closed_rings():
    s = scenario_from_dict({"start": [0, 0], "goal": [5, 0],
                            "obstacles": [[[1, 1], [2, 1], [2, 2], [1, 1]]]})
    assert s.obstacles[0] == ((1.0, 1.0), (2.0, 1.0), (2.0, 2.0))   # repeated vertex dropped
    assert s.robot.step == 0.2 and s.robot.speed == 10.0
    assert s.sensor_range == 1.0 and s.sensor_rays is None


def test_overrides_are_validated():
    s = nspmr.load_scenario("paper-1")
    assert s.with_overrides(step=0.5, sensor_range=3.0).robot.step == 0.5
    with pytest.raises(ScenarioError, match="step"):
        s.with_overrides(step=0.0)
    with pytest.raises(ScenarioError, match="sensor range"):
        s.with_overrides(sensor_range=float("inf"))


def test_errors_name_the_source_and_key():
    with pytest.raises(ScenarioError) as e:
        scenario_from_dict({"start": [0, 0], "goal": [5, 0], "obstacles": [[[0, 1]]]}, "w.yaml")
    assert str(e.value).startswith("w.yaml: obstacles[0]: ")
    assert e.value.key == "obstacles[0]"


def test_default_max_steps_grows_with_the_world():
    small = nspmr.default_max_steps(nspmr.load_scenario("u-cup"))
    big = nspmr.default_max_steps(nspmr.load_scenario("paper-1"))
    assert 10_000 < small < big
