"""``ccpp-tui plan MAP --robots K`` as a user runs it: the JSON, the starts, the exports, errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import MAPS_DIR, REPO

ROOM = str(MAPS_DIR / "room.txt")


def ccpp(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "ccpp_tui", *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=120,
    )


def test_fleet_json_has_robots_and_the_fleet() -> None:
    result = ccpp("plan", ROOM, "--robots", "3", "--start", "1,2", "--planner", "ccost", "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert list(data) == ["map", "order", "robots", "unreachable", "fleet"]
    assert [robot["robot"] for robot in data["robots"]] == [1, 2, 3]
    assert data["robots"][0]["start"] == [1, 2]
    # The starts not given are chosen, and said on stderr (stdout is the JSON alone).
    assert "robot 2 at 38,18, robot 3 at 38,1" in result.stderr
    for robot in data["robots"]:
        assert set(robot) == {"robot", "start", "path", "kinds", "waits", "stats"}
        assert robot["path"][0] == robot["start"]
        assert len(robot["kinds"]) == len(robot["path"])
        assert set(robot["stats"]) == {
            "moves", "covered", "territory", "revisits", "turns", "backtracks",
            "wait_seconds", "drive_seconds",
        }  # fmt: skip
    fleet = data["fleet"]
    assert fleet["robots"] == 3 and fleet["planner"] == "ccost"
    assert fleet["coverage"] == 1.0 and fleet["covered"] == fleet["reachable"] == 608
    assert fleet["makespan_seconds"] == max(r["stats"]["drive_seconds"] for r in data["robots"])
    assert fleet["lower_bound_seconds"] == -(-(608 - 3) // 3) * 0.25 / 0.2
    # Territories by row, run-length encoded: each row's runs add up to the width.
    rows = fleet["territories"]
    assert len(rows) == 20 and all(sum(n for _, n in row) == 40 for row in rows)
    counts = {number: 0 for number in range(4)}
    for row in rows:
        for number, run in row:
            counts[number] += run
    assert [counts[n] for n in (1, 2, 3)] == [r["stats"]["territory"] for r in data["robots"]]


def test_one_robot_prints_the_json_it_always_did() -> None:
    alone = ccpp("plan", ROOM, "--json")
    one = ccpp("plan", ROOM, "--json", "--robots", "1")
    assert alone.returncode == one.returncode == 0
    first, second = json.loads(alone.stdout), json.loads(one.stdout)
    first["stats"].pop("seconds")
    second["stats"].pop("seconds")
    assert first == second
    assert set(first) == {"map", "start", "order", "path", "kinds", "unreachable", "stats"}


def test_a_fleet_plans_with_drive_unless_told() -> None:
    result = ccpp("plan", ROOM, "--robots", "2", "--json")
    assert json.loads(result.stdout)["fleet"]["planner"] == "drive"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--start", "1,2", "--start", "1,2"], "--start: found (1, 2) for robots 1 and 2"),
        (["--start", "1,2", "--start", "0,0"], "found start (0, 0) on an obstacle"),
        (["--start", "1,2", "--start", "1,2", "--start", "3,3", "--start", "4,4"], "4 starts"),
    ],
)
def test_starts_that_cannot_be_a_fleet_s_are_one_line_errors(args: list[str], message: str) -> None:
    result = ccpp("plan", ROOM, "--robots", "3", *args)
    assert result.returncode == 2
    assert message in result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr


def test_a_start_walled_off_is_a_one_line_error(tmp_path: Path) -> None:
    walled = tmp_path / "two.txt"
    walled.write_text("...#...\n...#...\n")
    result = ccpp("plan", str(walled), "--robots", "2", "--start", "0,0", "--start", "6,0")
    assert result.returncode == 2
    assert "(6, 0) for robot 2, walled off from robot 1's start (0, 0)" in result.stderr
    assert result.stderr.count("\n") == 1
    many = ccpp("plan", str(walled), "--robots", "7")
    assert many.returncode == 2
    assert "7 robots for the 6 cells reachable" in many.stderr


@pytest.mark.parametrize("count", ["0", "65", "two"])
def test_robot_counts_out_of_range(count: str) -> None:
    result = ccpp("plan", ROOM, "--robots", count)
    assert result.returncode == 2
    assert "--robots" in result.stderr and "from 1 to 64" in result.stderr


def test_fleet_exports_one_file_a_robot(tmp_path: Path) -> None:
    out = tmp_path / "room"
    result = ccpp(
        "plan", ROOM, "--robots", "2", "--planner", "ccost",
        "--csv", f"{out}.csv", "--waypoints", f"{out}.waypoints.csv",
        "--ros-path", f"{out}.yaml", "--arduino-header", f"{out}.h",
        "--geojson", f"{out}.geojson", "--png", f"{out}.png", "--json",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    for number, robot in enumerate(data["robots"], start=1):
        rows = (tmp_path / f"room-r{number}.csv").read_text().splitlines()
        last = robot["path"][-1]
        assert rows[-1].startswith(f"{robot['stats']['moves']},{last[0]},{last[1]},")
        assert (tmp_path / f"room.waypoints-r{number}.csv").read_text().count("\n") == len(
            robot["path"]
        ) + 1
        assert (tmp_path / f"room-r{number}.yaml").stat().st_size > 0
        assert (tmp_path / f"room-r{number}.h").stat().st_size > 0
    collection = json.loads((tmp_path / "room.geojson").read_text())
    features = collection["features"]
    assert [(f["properties"]["name"], f["properties"]["robot"]) for f in features] == [
        ("path", 1), ("territory", 1), ("path", 2), ("territory", 2),
    ]  # fmt: skip
    assert len(features[0]["geometry"]["coordinates"]) == len(data["robots"][0]["path"])
    assert (tmp_path / "room.png").read_bytes().startswith(b"\x89PNG")


def test_per_robot_exports_cannot_go_to_standard_output() -> None:
    result = ccpp("plan", ROOM, "--robots", "2", "--csv", "-")
    assert result.returncode == 2
    assert "--csv: found standard output for 2 robots" in result.stderr


def test_firmware_writes_one_follower_sketch_a_robot(tmp_path: Path) -> None:
    result = ccpp("firmware", ROOM, str(tmp_path), "--robots", "2", "--planner", "ccost")
    assert result.returncode == 0, result.stderr
    plan = json.loads(ccpp("plan", ROOM, "--robots", "2", "--planner", "ccost", "--json").stdout)
    for number, robot in enumerate(plan["robots"], start=1):
        header = (tmp_path / f"r{number}" / "ccpp_follower" / "path.h").read_text()
        assert f"#define CCPP_STEPS {len(robot['path'])}UL" in header
        assert (tmp_path / f"r{number}" / "ccpp_follower" / "ccpp_follower.ino").exists()
        assert f"{tmp_path}/r{number}/ccpp_follower" in result.stdout


def test_the_stream_sketch_is_one_build_for_the_fleet(tmp_path: Path) -> None:
    result = ccpp("firmware", ROOM, str(tmp_path), "--robots", "3", "--stream")
    assert result.returncode == 0, result.stderr
    assert sorted(path.name for path in tmp_path.iterdir()) == ["ccpp_stream"]
    assert "one sketch for all 3 robots" in result.stdout


def test_compare_ranks_planners_by_makespan() -> None:
    result = ccpp("compare", ROOM, "--robots", "2", "--planners", "ccost,boustrophedon", "--json")
    assert result.returncode == 0, result.stderr
    rows = {row["planner"]: row for row in json.loads(result.stdout)}
    for planner in ("ccost", "boustrophedon"):
        fleet = json.loads(
            ccpp("plan", ROOM, "--robots", "2", "--planner", planner, "--json").stdout
        )["fleet"]
        assert rows[planner]["drive_seconds"] == fleet["makespan_seconds"]
        assert rows[planner]["coverage"] == 1.0
    best = min(rows.values(), key=lambda row: row["drive_seconds"])
    assert "drive_seconds" in best["best"]


def test_compare_with_more_robots_than_cells_is_a_one_line_error(tmp_path: Path) -> None:
    small = tmp_path / "small.txt"
    small.write_text("...\n")
    result = ccpp("compare", str(small), "--robots", "4")
    assert result.returncode == 2
    assert "--robots: found 4 robots for the 3 cells" in result.stderr
