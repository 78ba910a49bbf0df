"""nspmr: local planners for mobile robots in unknown 2D worlds.

The package implements NSPMR (Nguyen & Le, "Path planning and Obstacle
avoidance approaches for Mobile robot") and its rivals behind one small
planner interface, a simulator, and tools to compare them.

Quick start::

    import nspmr
    scen = nspmr.load_scenario("paper-1")
    result = nspmr.simulate(scen, planner="nspmr")
    print(result.status, result.path_length)

The subpackages are the layers, data flowing one way: ``core`` (shared
types) < ``world`` < ``planners`` < ``sim`` < ``scenarios`` < ``api`` <
``viz`` < ``evaluation`` < ``cli``.
"""

from __future__ import annotations


from nspmr import _moved
from nspmr._version import __version__
from nspmr.api import default_max_steps, load_scenario, simulate
from nspmr.core import (Action, InputError, NspmrError, Observation, OptionError, PlannerError,
                        ScenarioError, SensorConfig, Status)
from nspmr.planners import PLANNERS, Planner, PlannerConfig, make_planner, register_planner
from nspmr.planners.registry import load_plugins as _load_plugins
from nspmr.scenarios.spec import Scenario
from nspmr.sim.result import Result
from nspmr.world.polygon import PolygonWorld

_moved.install()


def check_planner(cls, **kwargs):
    """Check that a planner class follows the planner contract; see
    :func:`nspmr.evaluation.conformance.check_planner`."""
    from nspmr.evaluation.conformance import check_planner as check

    return check(cls, **kwargs)


# the planners of installed plugins (entry-point group "nspmr.planners"); last, so that a
# plugin may import anything from nspmr
_load_plugins()

__all__ = [
    "__version__", "load_scenario", "simulate", "default_max_steps", "Scenario", "ScenarioError",
    "Result", "Status", "Observation", "SensorConfig", "Planner", "Action", "PLANNERS",
    "make_planner", "PolygonWorld", "NspmrError", "InputError", "OptionError", "PlannerError",
    "PlannerConfig", "register_planner", "check_planner",
]
