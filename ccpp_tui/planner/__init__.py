"""Coverage planners, their plans, metrics and robot model (no UI here).

Plan with any planner by name: ``plan_with("drive", grid)`` runs one to the end,
``create(name, grid)`` gives one to step (the app's Plan mode); ``planner_names()``
lists them.  Every planner has the :class:`Planner` interface and returns the
same :class:`Plan`.

* :mod:`.base`: the :class:`Planner` interface and the paper's vocabulary
  (direction order, initial C-cost, the packed cell entries).
* :mod:`.registry`: every planner by name.
* :mod:`.plan`: what every planner returns (:class:`Plan`, :class:`Move`, :class:`MoveKind`).
* :mod:`.metrics`: :class:`PlanStats` and the :class:`RobotModel` that gives drive time.
* One module per planner: :mod:`.ccost` (the paper's C-cost planner), :mod:`.drive`,
  :mod:`.boustrophedon`, :mod:`.wavefront`, :mod:`.spiral_stc`; :mod:`.stepping` replays
  the path of a planner that plans in one batch, over :mod:`.flat`'s padded map.
* :mod:`.reference`: a slow, obviously correct C-cost planner the tests check against.
* :mod:`.compare`: planners side by side on the same maps (``ccpp-tui compare``).
"""

from ccpp_tui.planner.base import DEFAULT_ORDER, Planner, check_order, initial_costs
from ccpp_tui.planner.metrics import PlanStats, RobotModel, count_turns
from ccpp_tui.planner.plan import Move, MoveKind, Plan, PlannerState, path_arrays
from ccpp_tui.planner.registry import (
    DEFAULT_PLANNER,
    PlannerInfo,
    create,
    plan_with,
    planner_info,
    planner_names,
)

__all__ = [
    "DEFAULT_ORDER",
    "DEFAULT_PLANNER",
    "Move",
    "MoveKind",
    "Plan",
    "PlanStats",
    "Planner",
    "PlannerInfo",
    "PlannerState",
    "RobotModel",
    "check_order",
    "count_turns",
    "create",
    "initial_costs",
    "path_arrays",
    "plan_with",
    "planner_info",
    "planner_names",
]
