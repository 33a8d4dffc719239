"""``ccpp-tui plan`` as a user runs it: a real process, its stdout, stderr and exit status."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from ccpp_tui.bench.suite import random_obstacles
from ccpp_tui.maps.load import save_map
from ccpp_tui.planner.ccost import plan_coverage
from tests.cli.helpers import ccpp
from tests.helpers import MAPS_DIR

STATS_KEYS = {
    "moves", "covered", "reachable", "unreachable", "coverage", "revisits",
    "turns", "backtracks", "seconds", "drive_seconds",
}  # fmt: skip


def test_plan_json_is_one_object_with_the_contract() -> None:
    result = ccpp("plan", str(MAPS_DIR / "paper-fig11.txt"), "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert set(data) == {"map", "start", "order", "path", "kinds", "unreachable", "stats"}
    assert data["map"] == {"width": 5, "height": 5}
    assert data["start"] == [0, 0]
    assert data["order"] == "NSEW"
    assert data["path"][:3] == [[0, 0], [0, 1], [0, 2]]
    assert len(data["kinds"]) == len(data["path"]) == 23
    assert data["kinds"][0] == "start" and "backtrack" in data["kinds"]
    assert set(data["stats"]) == STATS_KEYS
    assert data["stats"]["moves"] == 22 and data["stats"]["revisits"] == 1


def test_plan_start_and_order_options() -> None:
    fig11 = str(MAPS_DIR / "paper-fig11.txt")
    result = ccpp("plan", fig11, "--json", "--start", "4,4", "--order", "wens")
    data = json.loads(result.stdout)
    assert data["start"] == [4, 4] and data["order"] == "WENS"
    assert data["path"][0] == [4, 4]
    assert data["stats"]["covered"] == 22


def test_plan_summary_table() -> None:
    result = ccpp("plan", str(MAPS_DIR / "room.txt"))
    assert result.returncode == 0
    for word in ("moves", "coverage", "100.0%", "backtracks", "drive time"):
        assert word in result.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--start", "9,9"], "start (9, 9) outside the map"),
        (["--start", "2,2"], "start (2, 2) on an obstacle"),
    ],
)
def test_bad_start_is_one_line_and_exit_2(args: list[str], message: str) -> None:
    result = ccpp("plan", str(MAPS_DIR / "paper-fig11.txt"), *args)
    assert result.returncode == 2
    assert message in result.stderr
    assert result.stderr.count("\n") == 1
    assert result.stdout == ""


def test_bad_map_files_are_one_line_and_exit_2(tmp_path: Path) -> None:
    cases = {
        "ragged.txt": b"...\n..\n",
        "junk.txt": b"\x7fELF\x02\x01\x01\x00\x00",
        "empty.txt": b"",
        "twostarts.txt": b"S.\n.S\n",
        "header.map": b"type octile\nheight 3\nwidth 2\nmap\n..\n..\n",
    }
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
    for path in [*sorted(tmp_path.iterdir()), tmp_path / "missing.txt", tmp_path]:
        result = ccpp("plan", str(path))
        assert result.returncode == 2, path
        assert "Traceback" not in result.stderr
        line = result.stderr.strip()
        assert "\n" not in line
        assert line.startswith(f"ccpp-tui: {path}")
        assert "found" in line and "expected" in line


def test_bad_option_values_exit_2() -> None:
    result = ccpp("plan", str(MAPS_DIR / "paper-fig11.txt"), "--order", "NNSE")
    assert result.returncode == 2
    assert "permutation of NSEW" in result.stderr
    result = ccpp("plan", str(MAPS_DIR / "paper-fig11.txt"), "--speed", "0")
    assert result.returncode == 2


def test_plan_json_is_the_plan_dumped_byte_for_byte(tmp_path: Path) -> None:
    # The command streams the text in chunks; it must be json.dumps of
    # to_json(), with only the planning time its own.
    grid = random_obstacles(120, 90, 0.25, seed=4)
    path = tmp_path / "cluttered.txt"
    save_map(grid, path)
    result = ccpp("plan", str(path), "--json", "--order", "ESWN")
    assert result.returncode == 0, result.stderr
    seconds = json.loads(result.stdout)["stats"]["seconds"]
    plan = plan_coverage(grid, order="ESWN")
    plan = dataclasses.replace(plan, stats=dataclasses.replace(plan.stats, seconds=seconds))
    assert plan.unreachable and plan.stats.backtracks > 100
    assert result.stdout == json.dumps(plan.to_json(), separators=(",", ":")) + "\n"
