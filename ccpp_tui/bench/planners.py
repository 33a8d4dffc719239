"""The planner targets ``ccpp-tui bench --planners DIR...`` measures.

On every map, each planner of the registry plans from the map's start with
the same robot model (:func:`ccpp_tui.planner.compare.compare_map`), and the drive
planner and the paper's planner are timed against each other, interleaved,
``runs`` times each.  The targets (issue "Planner choice", the time target
as issue "Planning at compiled speed" set it once every planner was compiled):

* the drive planner covers every reachable cell;
* its drive time is below every other complete planner's on every map, and
  the geometric mean of its drive time over the best of the others is at
  most :data:`GEOMEAN_TARGET`;
* it plans within :data:`TIME_TARGET` times the paper's planner's time per
  covered cell on the same map.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from ccpp_tui.bench.measure import machine_info
from ccpp_tui.bench.suite import BenchMap
from ccpp_tui.planner.compare import Comparison, compare_map
from ccpp_tui.planner.metrics import RobotModel
from ccpp_tui.planner.registry import DEFAULT_PLANNER, create, planner_names

#: the planner the targets are about
SUBJECT = "drive"

#: its drive time over the best other complete planner's, geometric mean over the maps
GEOMEAN_TARGET = 0.95

#: its planning time per covered cell over the (compiled) paper's planner's
TIME_TARGET = 3.0


@dataclass(frozen=True)
class MapTargets:
    """The targets on one map."""

    map: str
    rows: list[Comparison]
    #: the drive planner's drive time over the best other complete planner's
    drive_ratio: float
    #: the best other complete planner
    best_peer: str
    #: median seconds per covered cell of the drive planner and the paper's
    subject_us_per_cell: float
    paper_us_per_cell: float

    @property
    def complete(self) -> bool:
        return next(row for row in self.rows if row.planner == SUBJECT).complete

    @property
    def time_ratio(self) -> float:
        return self.subject_us_per_cell / self.paper_us_per_cell

    def to_dict(self) -> dict[str, Any]:
        return {
            "map": self.map,
            "drive_ratio": self.drive_ratio,
            "best_peer": self.best_peer,
            "complete": self.complete,
            "subject_us_per_cell": self.subject_us_per_cell,
            "paper_us_per_cell": self.paper_us_per_cell,
            "time_ratio": self.time_ratio,
            "planners": [row.to_dict() for row in self.rows],
        }


@dataclass
class PlannerTargets:
    runs: int
    maps: list[MapTargets]
    machine: dict[str, Any] = field(default_factory=machine_info)

    @property
    def geometric_mean(self) -> float:
        return math.exp(statistics.fmean(math.log(row.drive_ratio) for row in self.maps))

    @property
    def time_ratio_median(self) -> float:
        return statistics.median(row.time_ratio for row in self.maps)

    @property
    def met(self) -> dict[str, bool]:
        """Each target: met or not."""
        return {
            "covers every reachable cell": all(row.complete for row in self.maps),
            "below every other complete planner on every map": all(
                row.drive_ratio < 1 for row in self.maps
            ),
            f"geometric mean at most {GEOMEAN_TARGET}": self.geometric_mean <= GEOMEAN_TARGET,
            f"within {TIME_TARGET:g}x the paper's time per cell on every map": all(
                row.time_ratio <= TIME_TARGET for row in self.maps
            ),
        }

    def to_dict(self) -> dict[str, Any]:
        return {
            "runs": self.runs,
            "machine": self.machine,
            "geometric_mean": self.geometric_mean,
            "time_ratio_median": self.time_ratio_median,
            "targets": self.met,
            "maps": [row.to_dict() for row in self.maps],
        }


def _plan_seconds(name: str, bench_map: BenchMap, robot: RobotModel) -> float:
    """Seconds for one plan of ``bench_map`` to the end, set-up included."""
    began = time.perf_counter()
    create(name, bench_map.grid, robot=robot).run()
    return time.perf_counter() - began


def measure_map_targets(bench_map: BenchMap, runs: int, robot: RobotModel) -> MapTargets:
    """Compare every planner on ``bench_map`` and time the drive planner against the paper's."""
    rows = compare_map(bench_map.name, bench_map.grid, planner_names(), robot=robot)
    subject = next(row for row in rows if row.planner == SUBJECT)
    peers = [row for row in rows if row.planner != SUBJECT and row.complete]
    best = min(peers, key=lambda row: row.stats.drive_seconds)
    subject_seconds: list[float] = []
    paper_seconds: list[float] = []
    for _ in range(runs):
        # Interleaved, so that a busy spell on the machine slows both alike.
        subject_seconds.append(_plan_seconds(SUBJECT, bench_map, robot))
        paper_seconds.append(_plan_seconds(DEFAULT_PLANNER, bench_map, robot))
    cells = max(1, subject.stats.reachable)
    return MapTargets(
        map=bench_map.name,
        rows=rows,
        drive_ratio=subject.stats.drive_seconds / best.stats.drive_seconds,
        best_peer=best.planner,
        subject_us_per_cell=statistics.median(subject_seconds) / cells * 1e6,
        paper_us_per_cell=statistics.median(paper_seconds) / cells * 1e6,
    )


def measure_planner_targets(
    maps: Sequence[BenchMap],
    runs: int,
    robot: RobotModel | None = None,
    progress: Callable[[str], None] = lambda _: None,
    measured: Callable[[MapTargets], None] = lambda _: None,
) -> PlannerTargets:
    """Every planner on each of ``maps``; ``measured(row)`` gets each map's row as it comes."""
    robot = robot or RobotModel()
    targets = PlannerTargets(runs, [])
    for bench_map in maps:
        progress(f"planners on {bench_map.name}")
        targets.maps.append(measure_map_targets(bench_map, runs, robot))
        measured(targets.maps[-1])
    return targets
