"""``bench --fleet``: the fleet efficiency, the bound ratio and the targets, on small maps."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from ccpp_tui.bench.fleets import FleetTargets, measure_fleets
from ccpp_tui.bench.suite import folder_maps
from ccpp_tui.fleet import choose_starts, plan_fleet
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner.registry import plan_with
from tests.helpers import MAPS_DIR, REPO


def test_rows_are_the_fleet_s_numbers_over_one_robot_s(tmp_path: Path) -> None:
    (tmp_path / "fig11.txt").write_text((MAPS_DIR / "paper-fig11.txt").read_text())
    maps, _ = folder_maps(tmp_path)
    rows = measure_fleets(maps, (2, 30), "ccost")
    # 30 robots do not fit on 22 cells: that count is left out.
    assert [row.robots for row in rows] == [2]
    (row,) = rows
    grid = load_map(tmp_path / "fig11.txt")
    assert grid.effective_start is not None
    fleet = plan_fleet(grid, choose_starts(grid, grid.effective_start, 2), "ccost")
    one = plan_with("drive", grid, grid.effective_start)
    assert row.makespan_seconds == fleet.makespan_seconds
    assert row.efficiency == fleet.makespan_seconds * 2 / one.stats.drive_seconds
    assert row.over_bound == fleet.makespan_seconds / fleet.lower_bound_seconds
    targets = FleetTargets("ccost", rows, None)
    assert targets.worst == targets.geometric_mean == row.efficiency
    assert targets.met["every reachable cell covered"]


def test_bench_fleet_prints_the_targets(tmp_path: Path) -> None:
    (tmp_path / "room.txt").write_text((MAPS_DIR / "room.txt").read_text())
    result = subprocess.run(
        [sys.executable, "-m", "ccpp_tui", "bench", "--fleet", str(tmp_path), "--quick",
         "--fleet-robots", "2", "--planner", "ccost", "--json"],
        capture_output=True, text=True, cwd=REPO, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["big_map"] is None
    assert [(row["map"], row["robots"]) for row in report["rows"]] == [("room", 2)]
    assert report["met"]["every reachable cell covered"] is True
