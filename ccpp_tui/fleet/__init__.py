"""Fleets: K robots over one map for the least makespan (no UI here).

* :mod:`.territories`: the reachable cells divided into K connected territories.
* :mod:`.schedule`: the fleet's clock, and the waits that keep robots apart.
* :mod:`.plan`: what the fleet planner returns (:class:`FleetPlan`, :class:`RobotPlan`).
* :mod:`.planning`: :func:`plan_fleet`, dividing, planning each territory, evening them out.
"""

from ccpp_tui.fleet.plan import FleetPlan, RobotPlan
from ccpp_tui.fleet.planning import (
    FLEET_PLANNER,
    MAX_ROBOTS,
    FleetCancelled,
    check_starts,
    plan_fleet,
)
from ccpp_tui.fleet.schedule import Clock, Deadlock, plan_waits
from ccpp_tui.fleet.territories import choose_starts, divide, reachable

__all__ = [
    "FLEET_PLANNER",
    "MAX_ROBOTS",
    "Clock",
    "Deadlock",
    "FleetCancelled",
    "FleetPlan",
    "RobotPlan",
    "check_starts",
    "choose_starts",
    "divide",
    "plan_fleet",
    "plan_waits",
    "reachable",
]
