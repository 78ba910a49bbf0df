"""The readers of a scenario file's keys: a value read back from its export is the same."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nspmr.core.errors import ScenarioError
from nspmr.scenarios import fields
from nspmr.world.dynamic import MovingObstacle

BOX = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))
BOUNDS = ((-10.0, -10.0), (10.0, 10.0))
speeds = st.floats(-5.0, 5.0, allow_nan=False).filter(lambda v: abs(v) > 0.01)


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(["drift", "bounce", "period", "waypoints"]), speeds, speeds,
       st.floats(0.5, 20.0))
def test_a_mover_reads_back_from_its_entry(kind, vx, vy, period):
    m = {"drift": MovingObstacle(BOX, velocity=(vx, vy)),
         "bounce": MovingObstacle(BOX, velocity=(vx, vy), bounce=True, bounds=BOUNDS),
         "period": MovingObstacle(BOX, velocity=(vx, vy), period=period),
         "waypoints": MovingObstacle(BOX, waypoints=((0.0, 0.0), (vx, vy)), speed=period),
         }[kind]
    again = fields.movers([fields.mover_dict(m)], "w.yaml", BOUNDS, robot_speed=10.0)
    assert again == (m,)
    assert again[0].offset(3.7) == pytest.approx(m.offset(3.7))


@pytest.mark.parametrize("value, problem", [
    (3, "must be [[xmin, ymin], [xmax, ymax]]"),
    ([[0, 0]], "must be [[xmin, ymin], [xmax, ymax]]"),
    ([[1, 0], [0, 1]], "needs xmin < xmax and ymin < ymax"),
    ([[0, 0], "x"], "expected a point [x, y]"),
])
def test_bounds_name_their_key(value, problem):
    with pytest.raises(ScenarioError) as e:
        fields.bounds(value, "w.yaml")
    assert str(e.value).startswith("w.yaml: bounds") and problem in str(e.value)


def test_a_step_below_the_fraction_of_the_world_is_refused():
    fields.check_step(1e-3, (0.0, 0.0, 100.0, 10.0), "w.yaml", "robot.step")
    with pytest.raises(ScenarioError, match=r"robot.step: 1e-05 m is below"):
        fields.check_step(1e-5, (0.0, 0.0, 100.0, 10.0), "w.yaml", "robot.step")
