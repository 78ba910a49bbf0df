"""Planners: one module per algorithm, all behind :class:`~nspmr.planners.base.Planner`.

A planner sees observations only; it never imports or holds the world
(``tests/test_architecture.py`` enforces this).

The registry :data:`PLANNERS` maps each name to its class.  It knows the
names without importing anything, and imports a planner's module the first
time its class is asked for, so that ``nspmr --help`` does not load every
planner (and numpy) to print their names.  The classes themselves are
importable as usual (``from nspmr.planners import Bug2``).
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping

from .base import Action, Event, Planner

#: planner name -> (module, class), in the order ``nspmr list`` prints them
_WHERE: dict[str, tuple[str, str]] = {
    "nspmr": ("nspmr", "NSPMR"),
    "nspmr-m": ("nspmr_m", "NSPMRM"),
    "bug1": ("bug1", "Bug1"),
    "bug2": ("bug2", "Bug2"),
    "tangentbug": ("tangentbug", "TangentBug"),
    "distbug": ("distbug", "DistBug"),
    "visbug": ("visbug", "VisBug"),
    "pointbug": ("pointbug", "PointBug"),
    "fuzzy": ("fuzzy", "Fuzzy"),
    "dstar-lite": ("dstar_lite", "DStarLite"),
}
_CLASS_MODULE = {cls: mod for mod, cls in _WHERE.values()}


def _load_class(module: str, cls: str) -> type[Planner]:
    return getattr(importlib.import_module(f"{__name__}.{module}"), cls)


class _Registry(Mapping):
    """A read-only name -> planner class mapping that imports each class on first use."""

    def __getitem__(self, name: str) -> type[Planner]:
        module, cls = _WHERE[name]
        return _load_class(module, cls)

    def __iter__(self):
        return iter(_WHERE)

    def __len__(self) -> int:
        return len(_WHERE)

    def __contains__(self, name: object) -> bool:
        return name in _WHERE

    def __repr__(self) -> str:
        return f"PLANNERS({', '.join(_WHERE)})"


PLANNERS: Mapping[str, type[Planner]] = _Registry()


def make_planner(name: str, **options) -> Planner:
    """Build a registered planner by name; unknown options raise TypeError."""
    try:
        cls = PLANNERS[name]
    except KeyError:
        raise KeyError(f"unknown planner {name!r} (known: {', '.join(PLANNERS)})") from None
    return cls(**options)


def __getattr__(name: str):
    if name in _CLASS_MODULE:
        return _load_class(_CLASS_MODULE[name], name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["Action", "Event", "Planner", "PLANNERS", "make_planner", "NSPMR", "NSPMRM", "Bug1",
           "Bug2",
           "TangentBug", "DistBug", "VisBug", "PointBug", "Fuzzy", "DStarLite"]
