"""The Bug family: one module per planner, and what they share.

Shared: motion to goal with a bumper (:mod:`.motion`), boundary following
(:mod:`.boundary`), when a closed loop is a proof (:mod:`.loops`); TangentBug's
scan geometry is :mod:`.ltg`.  ``docs/planners/bug-family.md`` gives the
reasons for each planner's decisions at length.
"""

from .bug1 import Bug1
from .bug2 import Bug2
from .distbug import DistBug
from .pointbug import PointBug
from .tangentbug import TangentBug
from .visbug import VisBug

__all__ = ["Bug1", "Bug2", "DistBug", "PointBug", "TangentBug", "VisBug"]
