"""The shared options: one meaning per flag name, and the one input error."""

from __future__ import annotations

from pathlib import Path

import pytest

from ccpp_tui.cli import build_app_parser, build_command_parser, main
from tests.helpers import MAPS_DIR


def test_the_replay_speed_has_its_own_name_and_monitor_keeps_the_old_one(
    capsys: pytest.CaptureFixture[str],
) -> None:
    parser, _ = build_command_parser("monitor")
    args = parser.parse_args(["m.txt", "--replay", "r.jsonl", "--replay-speed", "8"])
    assert args.replay_speed == 8 and capsys.readouterr().err == ""
    args = parser.parse_args(["m.txt", "--replay", "r.jsonl", "--speed", "4"])
    assert args.replay_speed == 4
    assert "--speed is deprecated here, use --replay-speed" in capsys.readouterr().err
    # The app takes only the new name; plan's --speed is the robot's speed in m/s.
    with pytest.raises(SystemExit):
        build_app_parser().parse_args(["m.txt", "--speed", "4"])
    plan_parser, _ = build_command_parser("plan")
    assert plan_parser.parse_args(["m.txt", "--speed", "0.5"]).speed == 0.5


def test_help_lists_every_command_with_its_line(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert "commands:\n  plan " in out
    for name in ("plan", "firmware", "bench", "monitor", "simulate", "ports"):
        assert f"\n  {name} " in out


def test_a_bad_option_value_is_one_line_naming_the_option_and_its_range(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(SystemExit) as stopped:
        main(["plan", str(MAPS_DIR / "room.txt"), "--cell-size", "-1"])
    assert stopped.value.code == 2
    assert capsys.readouterr().err == (
        "ccpp-tui plan: argument --cell-size: expected a number from 0.001 to 100, got '-1'"
        " (see ccpp-tui plan --help)\n"
    )


def test_a_robots_file_keeps_its_formats_whole_ending() -> None:
    from ccpp_tui.export import FORMATS, format_for_name
    from ccpp_tui.export.targets import robot_file

    waypoints = next(fmt for fmt in FORMATS if fmt.name == "waypoints")
    name = robot_file("out/room.waypoints.csv", 2, waypoints)
    assert name == "out/room-r2.waypoints.csv"
    assert format_for_name(Path(name)) is waypoints
    assert robot_file("room.csv", 3) == "room-r3.csv"
    assert robot_file("/dev/null", 1) == "/dev/null"
