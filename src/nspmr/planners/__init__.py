"""Planners: one module per algorithm, all behind :class:`~nspmr.planners.base.Planner`.

A planner sees observations only; it never imports or holds the world
(``tests/test_architecture.py`` enforces this).
"""

from __future__ import annotations

from .base import Action, Event, Planner
from .bug1 import Bug1
from .bug2 import Bug2
from .distbug import DistBug
from .dstar_lite import DStarLite
from .fuzzy import Fuzzy
from .nspmr import NSPMR
from .nspmr_m import NSPMRM
from .pointbug import PointBug
from .tangentbug import TangentBug
from .visbug import VisBug

PLANNERS: dict[str, type[Planner]] = {
    cls.name: cls for cls in (NSPMR, NSPMRM, Bug1, Bug2, TangentBug, DistBug, VisBug, PointBug,
                              Fuzzy, DStarLite)}


def make_planner(name: str, **options) -> Planner:
    """Build a registered planner by name; unknown options raise TypeError."""
    try:
        cls = PLANNERS[name]
    except KeyError:
        raise KeyError(f"unknown planner {name!r} (known: {', '.join(PLANNERS)})") from None
    return cls(**options)


__all__ = ["Action", "Event", "Planner", "PLANNERS", "make_planner", "NSPMR", "NSPMRM", "Bug1",
           "Bug2",
           "TangentBug", "DistBug", "VisBug", "PointBug", "Fuzzy", "DStarLite"]
