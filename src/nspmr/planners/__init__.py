"""Planners by family, one module per algorithm, all behind :class:`~nspmr.planners.base.Planner`.

* :mod:`.bug`: boundary following (:mod:`.bug.boundary`) and the six Bug planners;
* :mod:`.search`: the incremental search core, D* Lite and Field D*;
* :mod:`.nspmr`: the paper's planner, faithful; :mod:`.nspmr_m`: NSPMR with memory;
* :mod:`.fuzzy`: the 24-rule fuzzy avoider;
* shared: :mod:`.base` (the interface), :mod:`.options`, :mod:`.registry`, :mod:`.lattice`.

A planner sees observations only; it never imports or holds the world
(``tests/architecture/test_architecture.py`` enforces this).  The registry
(:mod:`.registry`) holds the built-in planners, those of installed plugins
(entry-point group ``nspmr.planners``) and those given to
:func:`register_planner`; :class:`PlannerConfig` is a planner with its
options, written ``NAME:KEY=VALUE:...``.
"""

from __future__ import annotations

from . import registry as _registry
from .base import Action, Event, Planner
from .bug import Bug1, Bug2, DistBug, PointBug, TangentBug, VisBug
from .fuzzy import Fuzzy
from .nspmr import NSPMR
from .nspmr_m import NSPMRM
from .options import MAX_RAYS, OptionSpec, option
from .registry import (
                       ENTRY_POINT_GROUP,
                       PLANNERS,
                       PlannerConfig,
                       get_planner,
                       load_plugins,
                       make_planner,
                       planner_version,
                       register_planner,
)
from .search import DStarLite, FieldDStar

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
