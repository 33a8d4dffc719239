"""Coverage planners, their plans, metrics and robot model (no UI here).

* :mod:`.ccpp`: the paper's C-cost planner (:class:`CoveragePlanner`).
* :mod:`.plan`: what every planner returns (:class:`Plan`, :class:`Move`, :class:`MoveKind`).
* :mod:`.metrics`: :class:`PlanStats` and the :class:`RobotModel` that gives drive time.
* :mod:`.reference`: a slow, obviously correct planner the tests check the fast one against.
"""

from ccpp_tui.planner.ccpp import (
    DEFAULT_ORDER,
    CoveragePlanner,
    check_order,
    initial_costs,
    plan_coverage,
)
from ccpp_tui.planner.metrics import PlanStats, RobotModel, count_turns
from ccpp_tui.planner.plan import Move, MoveKind, Plan, PlannerState, path_arrays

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
    "path_arrays",
    "plan_coverage",
]
