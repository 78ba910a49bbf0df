"""The bottom layer: the types every other layer shares.

``Point``, ``SensorConfig`` and ``Observation`` (what a robot knows each step),
``Action`` and ``Event`` (what a planner answers and marks), ``Status`` (how a
run stopped) and the exception family for bad input.  Nothing here imports
any other part of the package, so planners can use it without reaching the
world.
"""

from nspmr.core.actions import Action, Event
from nspmr.core.errors import (
                               DatabaseError,
                               InputError,
                               NspmrError,
                               OptionError,
                               OutputError,
                               PlannerError,
                               ScenarioError,
)
from nspmr.core.observation import Observation, Point, SensorConfig
from nspmr.core.status import Status

__all__ = ["Action", "DatabaseError", "Event", "InputError", "NspmrError", "Observation",
           "OptionError", "OutputError", "PlannerError", "Point", "ScenarioError", "SensorConfig", "Status"]
