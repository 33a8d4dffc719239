"""Planners side by side as fleets: the numbers behind ``ccpp-tui compare --robots K``.

Each planner covers the territories of K robots from the same starts (chosen
by :func:`~ccpp_tui.fleet.choose_starts`, robot 1 on the map's start), and
the planners are ranked as :mod:`ccpp_tui.planner.compare` ranks single
robots, with the fleet's numbers in the places of one robot's: the drive
time is the makespan, moves, turns and revisits are the fleet's totals, and
coverage is the fleet's.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence

from ccpp_tui.fleet.plan import FleetPlan
from ccpp_tui.fleet.planning import plan_fleet
from ccpp_tui.fleet.territories import choose_starts
from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner.compare import Comparison, rank
from ccpp_tui.planner.metrics import PlanStats, RobotModel
from ccpp_tui.planner.registry import planner_info, planner_names


def fleet_stats(fleet: FleetPlan) -> PlanStats:
    """A fleet's numbers as one robot's: the makespan as the drive time, totals for the rest."""
    robots = [robot.plan.stats for robot in fleet.robots]
    return PlanStats(
        moves=sum(stats.moves for stats in robots),
        covered=fleet.covered,
        reachable=fleet.reachable,
        unreachable=len(fleet.unreachable),
        coverage=fleet.coverage,
        revisits=sum(stats.revisits for stats in robots),
        turns=sum(stats.turns for stats in robots),
        backtracks=sum(stats.backtracks for stats in robots),
        seconds=fleet.seconds,
        drive_seconds=fleet.makespan_seconds,
    )


def compare_fleets(
    maps: Iterable[tuple[str, Grid]],
    robots: int,
    planners: Sequence[str] | None = None,
    robot: RobotModel | None = None,
    progress: Callable[[str], None] | None = None,
    cancelled: Callable[[], bool] | None = None,
) -> list[Comparison]:
    """Each map planned for ``robots`` robots by each planner, ranked by makespan.

    ``cancelled()`` is asked before each planner's fleet, and True ends the
    comparison with the rows so far.
    """
    chosen = list(planners or planner_names())
    for planner in chosen:
        planner_info(planner)
    rows: list[Comparison] = []
    for name, grid in maps:
        first = grid.effective_start
        assert first is not None  # a loaded map has a free cell
        starts = choose_starts(grid, first, robots)
        results = []
        for planner in chosen:
            if cancelled is not None and cancelled():
                return rows
            results.append((planner, fleet_stats(plan_fleet(grid, starts, planner, robot=robot))))
        rows += rank(name, results)
        if progress is not None:
            progress(name)
    return rows
