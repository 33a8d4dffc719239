"""Planners side by side on the same maps: the numbers behind ``ccpp-tui compare``.

For each map, every chosen planner plans from the same start with the same
robot model, and each metric is also given as a ratio to the best value on
that map.  The best is taken over the planners that cover every reachable
cell: a planner that leaves cells uncovered drives less because it covers
less, so it is shown, with its coverage, but never sets the mark the others
are measured against.  Planning time too: a planner that gives up early
(spiral STC covers 3.6% of a maze) plans fast because it plans little.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner.base import DEFAULT_ORDER
from ccpp_tui.planner.metrics import PlanStats, RobotModel
from ccpp_tui.planner.registry import plan_with, planner_info, planner_names

#: the metrics that get a ratio to the best, with their PlanStats field
RATIO_METRICS = ("moves", "turns", "revisits", "drive_seconds", "seconds")


@dataclass(frozen=True)
class Comparison:
    """One planner on one map."""

    map: str
    planner: str
    stats: PlanStats
    #: metric -> value / best value on this map (None when the best is 0)
    ratios: dict[str, float | None] = field(default_factory=dict)
    #: metric names in which this planner is the best on this map
    best: frozenset[str] = frozenset()

    @property
    def complete(self) -> bool:
        return self.stats.covered == self.stats.reachable

    def to_dict(self) -> dict[str, object]:
        return {
            "map": self.map,
            "planner": self.planner,
            **asdict(self.stats),
            "ratios": dict(self.ratios),
            "best": sorted(self.best),
        }


def compare_map(
    name: str,
    grid: Grid,
    planners: Sequence[str],
    start: Cell | None = None,
    order: str = DEFAULT_ORDER,
    robot: RobotModel | None = None,
    cancelled: Callable[[], bool] = lambda: False,
) -> list[Comparison]:
    """Plan ``grid`` with each of ``planners`` and rank them (see the module).

    ``cancelled`` is asked before each planner: once it says True the
    comparison stops, with no rows.
    """
    robot = robot or RobotModel()
    results = []
    for planner in planners:
        if cancelled():
            return []
        results.append((planner, plan_with(planner, grid, start, order, robot).stats))
    return rank(name, results)


def rank(name: str, results: Sequence[tuple[str, PlanStats]]) -> list[Comparison]:
    """Ratios to the best and the best marks for one map's results."""
    complete = [stats for _, stats in results if stats.covered == stats.reachable]
    bests: dict[str, float] = {}
    for metric in RATIO_METRICS:
        if complete:
            bests[metric] = min(float(getattr(stats, metric)) for stats in complete)
    rows = []
    for planner, stats in results:
        is_complete = stats.covered == stats.reachable
        ratios: dict[str, float | None] = {}
        best: set[str] = set()
        for metric, low in bests.items():
            value = float(getattr(stats, metric))
            ratios[metric] = value / low if low > 0 else (1.0 if value == 0 else None)
            if value == low and is_complete:
                best.add(metric)
        rows.append(Comparison(name, planner, stats, ratios, frozenset(best)))
    return rows


def compare_maps(
    maps: Iterable[tuple[str, Grid]],
    planners: Sequence[str] | None = None,
    robot: RobotModel | None = None,
    progress: Callable[[str], None] | None = None,
) -> list[Comparison]:
    """:func:`compare_map` on each map from its own start; ``progress(name)`` after each."""
    chosen = list(planners or planner_names())
    for planner in chosen:
        planner_info(planner)
    rows: list[Comparison] = []
    for name, grid in maps:
        rows += compare_map(name, grid, chosen, robot=robot)
        if progress is not None:
            progress(name)
    return rows


def geometric_mean_ratio(rows: Sequence[Comparison], planner: str, metric: str) -> float | None:
    """The geometric mean over maps of ``planner``'s ``metric`` over the best of the *others*.

    The others are the complete planners other than ``planner``; maps where
    none of them is complete, or where their best is 0, are left out.
    """
    logs = []
    by_map: dict[str, list[Comparison]] = {}
    for row in rows:
        by_map.setdefault(row.map, []).append(row)
    for group in by_map.values():
        mine = [row for row in group if row.planner == planner]
        others = [
            float(getattr(row.stats, metric))
            for row in group
            if row.planner != planner and row.complete
        ]
        if mine and others and min(others) > 0:
            logs.append(math.log(float(getattr(mine[0].stats, metric)) / min(others)))
    return math.exp(sum(logs) / len(logs)) if logs else None
