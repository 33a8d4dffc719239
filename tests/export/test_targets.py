"""The one export table: every format by option and by name, written and checked one way."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from ccpp_tui.commands import plan as plan_command
from ccpp_tui.errors import InputError
from ccpp_tui.export import FORMATS, PlanExport, check_targets, format_for_name, write_export
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner import RobotModel, plan_with
from tests.helpers import MAPS_DIR


def test_every_format_has_its_own_option_and_endings() -> None:
    options = [fmt.option for fmt in FORMATS]
    endings = [ending for fmt in FORMATS for ending in fmt.endings]
    assert len(set(options)) == len(options) and len(set(endings)) == len(endings)
    for fmt in FORMATS:
        for ending in fmt.endings:
            assert format_for_name(Path(f"room{ending}")) is fmt
            assert format_for_name(Path(f"ROOM{ending.upper()}")) is fmt
    # The longest ending wins: waypoints, not the paper's CSV.
    assert format_for_name(Path("room.waypoints.csv")).name == "waypoints"
    for name in ("room.txt", ".csv", "room"):
        with pytest.raises(ValueError, match="expected a name ending in"):
            format_for_name(Path(name))


def test_plan_offers_every_format_as_an_option() -> None:
    parser = argparse.ArgumentParser()
    plan_command.add_arguments(parser)
    args = vars(parser.parse_args(["room.txt"]))
    for fmt in FORMATS:
        assert fmt.name in args


def test_every_format_writes_its_file(tmp_path: Path) -> None:
    grid = load_map(MAPS_DIR / "paper-fig11.txt")
    plan = plan_with("ccost", grid)
    export = PlanExport(plan, grid, RobotModel(), source="paper-fig11.txt")
    for fmt in FORMATS:
        target = tmp_path / f"fig11{fmt.endings[0]}"
        assert write_export(fmt, export, target) is None
        assert target.stat().st_size > 0, fmt.name


def test_targets_are_checked_once_for_every_caller(tmp_path: Path) -> None:
    map_file = tmp_path / "room.txt"
    map_file.write_text((MAPS_DIR / "room.txt").read_text())
    with pytest.raises(InputError, match="the map being planned"):
        check_targets([("--csv", str(map_file))], [map_file])
    with pytest.raises(InputError, match="the same file as --csv"):
        check_targets([("--csv", str(tmp_path / "a")), ("--png", str(tmp_path / "a"))], [])
    with pytest.raises(InputError, match="on standard output too"):
        check_targets([("--csv", "-")], [], json_on_stdout=True)
    check_targets([("--csv", "/dev/null"), ("--png", "/dev/null")], [map_file])
