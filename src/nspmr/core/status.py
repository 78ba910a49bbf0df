"""How a run stopped: one status for each thing that can happen."""

from __future__ import annotations

from enum import Enum


class Status(str, Enum):
    """How a run stopped."""

    REACHED = "reached"          # within the goal tolerance
    UNREACHABLE = "unreachable"  # the planner's verdict, by the rule its source defines
    GAVE_UP = "gave_up"          # an incomplete planner stopped on a heuristic that proves nothing
    STEP_LIMIT = "step_limit"    # the safety bound on steps was hit
    TIMEOUT = "timeout"          # the wall-clock bound of the run was hit
    COLLISION = "collision"      # a move would have touched an obstacle
    INVALID_ACTION = "invalid_action"  # the planner asked for a move that is not a legal move
    ERROR = "error"              # the planner broke its own invariant or raised an exception
    LOST = "lost"                # with odometry noise: stopped where it wrongly believed the goal was

    def __str__(self) -> str:
        return self.value
