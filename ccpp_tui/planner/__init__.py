"""The paper's C-cost coverage planner, its metrics and robot model (no UI here)."""

from ccpp_tui.planner.ccpp import (
    DEFAULT_ORDER,
    CoveragePlanner,
    Move,
    MoveKind,
    Plan,
    PlannerState,
    check_order,
    initial_costs,
    plan_coverage,
)
from ccpp_tui.planner.metrics import PlanStats, RobotModel, count_turns

__all__ = [
    "DEFAULT_ORDER",
    "CoveragePlanner",
    "Move",
    "MoveKind",
    "Plan",
    "PlanStats",
    "PlannerState",
    "RobotModel",
    "check_order",
    "count_turns",
    "initial_costs",
    "plan_coverage",
]
