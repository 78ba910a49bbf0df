"""Planners: one module per algorithm, all behind :class:`~nspmr.planners.base.Planner`.

A planner sees observations only; it never imports or holds the world
(``tests/test_architecture.py`` enforces this).  The registry
(:mod:`.registry`) holds the built-in planners, those of installed plugins
(entry-point group ``nspmr.planners``) and those given to
:func:`register_planner`; :class:`PlannerConfig` is a planner with its
options, written ``NAME:KEY=VALUE:...``.
"""

from __future__ import annotations

from .base import Action, Event, Planner
from .bug1 import Bug1
from .bug2 import Bug2
from .distbug import DistBug
from .dstar_lite import DStarLite
from .field_dstar import FieldDStar
from .fuzzy import Fuzzy
from .nspmr import NSPMR
from .nspmr_m import NSPMRM
from .options import MAX_RAYS, OptionSpec, option
from .pointbug import PointBug
from .registry import (ENTRY_POINT_GROUP, PLANNERS, PlannerConfig, get_planner, load_plugins,
                       make_planner, planner_version, register_planner)
from .tangentbug import TangentBug
from .visbug import VisBug

from . import registry as _registry

_registry._register_builtin(NSPMR, NSPMRM, Bug1, Bug2, TangentBug, DistBug, VisBug, PointBug,
                            Fuzzy, DStarLite, FieldDStar)
# the planners of installed plugins (entry-point group "nspmr.planners"); last, so that a
# plugin may import anything from nspmr.planners
load_plugins()

__all__ = ["Action", "Event", "Planner", "PLANNERS", "PlannerConfig", "make_planner",
           "register_planner", "get_planner", "load_plugins", "planner_version", "option",
           "OptionSpec", "MAX_RAYS", "ENTRY_POINT_GROUP", "NSPMR", "NSPMRM", "Bug1", "Bug2",
           "TangentBug", "DistBug", "VisBug", "PointBug", "Fuzzy", "DStarLite",
           "FieldDStar"]
