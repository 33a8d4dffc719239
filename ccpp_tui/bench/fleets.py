"""The fleet targets ``ccpp-tui bench --fleet DIR...`` measures.

On every map, for each robot count K, the fleet planner plans K robots from
starts chosen by the rule of :func:`~ccpp_tui.fleet.choose_starts` (robot 1
on the map's start), and one ``drive`` robot covers the map from that first
start.  The targets (issue "A fleet, part 1"):

* every reachable cell covered;
* the *fleet efficiency*, makespan x K over the one robot's drive time, at
  most :data:`GEOMEAN_TARGET` as a geometric mean over maps and K, and never
  above :data:`WORST_TARGET`;
* on a 1000x1000 map with 10 % random obstacles (:func:`measure_big_map`),
  dividing and planning for 8 robots within :data:`TIME_TARGET` times
  planning it for one robot with the same planner.

The makespan over the lower bound (:attr:`FleetPlan.lower_bound_seconds`)
is given beside each efficiency.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from ccpp_tui.bench.measure import machine_info
from ccpp_tui.bench.suite import BenchMap, random_obstacles
from ccpp_tui.fleet import FLEET_PLANNER, choose_starts, plan_fleet
from ccpp_tui.planner.metrics import RobotModel
from ccpp_tui.planner.registry import plan_with

#: the robot counts measured unless told otherwise
ROBOT_COUNTS = (2, 3, 4, 8)

#: the fleet efficiency's geometric mean over maps and robot counts, at most
GEOMEAN_TARGET = 1.15

#: the fleet efficiency on any one map and robot count, at most
WORST_TARGET = 1.4

#: planning 8 robots over planning one, on the 1000x1000 map, at most
TIME_TARGET = 3.0

#: the one robot whose drive time the fleet's is measured against
REFERENCE_PLANNER = "drive"


@dataclass(frozen=True)
class FleetRow:
    """One map and robot count."""

    map: str
    robots: int
    cells: int
    one_robot_seconds: float
    makespan_seconds: float
    lower_bound_seconds: float
    coverage: float
    planning_seconds: float

    @property
    def efficiency(self) -> float:
        """Makespan x K over one robot's drive time: 1 is a perfect speed-up."""
        return self.makespan_seconds * self.robots / self.one_robot_seconds

    @property
    def over_bound(self) -> float:
        return self.makespan_seconds / self.lower_bound_seconds

    def to_dict(self) -> dict[str, Any]:
        return asdict(self) | {"efficiency": self.efficiency, "over_bound": self.over_bound}


@dataclass(frozen=True)
class BigMap:
    """Planning a large map for one robot and for a fleet with the same planner."""

    side: int
    robots: int
    one_robot_seconds: float
    fleet_seconds: float

    @property
    def ratio(self) -> float:
        return self.fleet_seconds / self.one_robot_seconds


@dataclass
class FleetTargets:
    """Every row, the big map's timing (``None`` when not measured), and the targets."""

    planner: str
    rows: list[FleetRow]
    big: BigMap | None
    machine: dict[str, Any] = field(default_factory=machine_info)

    @property
    def geometric_mean(self) -> float:
        logs = [math.log(row.efficiency) for row in self.rows]
        return math.exp(sum(logs) / len(logs)) if logs else math.nan

    @property
    def worst(self) -> float:
        return max((row.efficiency for row in self.rows), default=math.nan)

    @property
    def met(self) -> dict[str, bool]:
        targets = {
            "every reachable cell covered": all(row.coverage == 1.0 for row in self.rows),
            f"fleet efficiency at most {GEOMEAN_TARGET} as a geometric mean": (
                self.geometric_mean <= GEOMEAN_TARGET
            ),
            f"fleet efficiency never above {WORST_TARGET}": self.worst <= WORST_TARGET,
        }
        if self.big is not None:
            targets[
                f"{self.big.robots} robots on {self.big.side}x{self.big.side} within"
                f" {TIME_TARGET:g}x one robot's planning time"
            ] = self.big.ratio <= TIME_TARGET
        return targets

    def to_dict(self) -> dict[str, Any]:
        return {
            "planner": self.planner,
            "machine": self.machine,
            "rows": [row.to_dict() for row in self.rows],
            "geometric_mean_efficiency": self.geometric_mean,
            "worst_efficiency": self.worst,
            "big_map": None if self.big is None else asdict(self.big) | {"ratio": self.big.ratio},
            "met": self.met,
        }


def measure_fleets(
    maps: Sequence[BenchMap],
    counts: Sequence[int] = ROBOT_COUNTS,
    planner: str = FLEET_PLANNER,
    robot: RobotModel | None = None,
    progress: Callable[[str], None] = lambda _: None,
) -> list[FleetRow]:
    """A :class:`FleetRow` for each map and each count it has room for (K at most its cells)."""
    robot = robot or RobotModel()
    rows = []
    for bench_map in maps:
        grid = bench_map.grid
        first = grid.effective_start
        assert first is not None  # a map has a free cell
        progress(f"{bench_map.name}: one robot")
        one = plan_with(REFERENCE_PLANNER, grid, first, robot=robot)
        for count in counts:
            if count > one.stats.reachable:
                continue
            progress(f"{bench_map.name}: {count} robots")
            starts = choose_starts(grid, first, count)
            fleet = plan_fleet(grid, starts, planner, robot=robot)
            rows.append(
                FleetRow(
                    map=bench_map.name,
                    robots=count,
                    cells=fleet.reachable,
                    one_robot_seconds=one.stats.drive_seconds,
                    makespan_seconds=fleet.makespan_seconds,
                    lower_bound_seconds=fleet.lower_bound_seconds,
                    coverage=fleet.coverage,
                    planning_seconds=fleet.seconds,
                )
            )
    return rows


def measure_big_map(
    planner: str = FLEET_PLANNER, side: int = 1000, robots: int = 8, seed: int = 1
) -> BigMap:
    """Plan a ``side`` x ``side`` map with 10 % random obstacles for one robot, then ``robots``."""
    grid = random_obstacles(side, side, 0.1, seed)
    first = grid.effective_start
    assert first is not None
    began = time.perf_counter()
    plan_with(planner, grid, first)
    one = time.perf_counter() - began
    began = time.perf_counter()
    plan_fleet(grid, choose_starts(grid, first, robots), planner)
    return BigMap(side, robots, one, time.perf_counter() - began)
