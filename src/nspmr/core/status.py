"""How a run stopped: one status for each thing that can happen."""

from __future__ import annotations

from enum import Enum


class Status(str, Enum):
    """How a run stopped."""

    REACHED = "reached"          # within the goal tolerance
    UNREACHABLE = "unreachable"  # the planner's verdict
    STEP_LIMIT = "step_limit"    # the safety bound on steps was hit
    COLLISION = "collision"      # a move would have touched an obstacle
    LOST = "lost"                # with odometry noise: stopped where it wrongly believed the goal was

    def __str__(self) -> str:
        return self.value
