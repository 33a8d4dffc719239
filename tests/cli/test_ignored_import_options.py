"""Occupancy-only options beside a text or MovingAI map: a warning line, the same exit status.

A user who runs one command line over many maps (``for m in maps/*; do
ccpp-tui plan "$m" --robot-radius 0.3; done``) hears once per map that the
options did nothing to it, and the loop goes on as it would without them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ccpp_tui.cli import build_app_parser, main
from tests.cli.helpers import TINY_MAP, tiny_recording
from tests.maps.helpers import write_map_yaml, write_pgm

#: The occupancy-only options, each away from its default.
IGNORED = ["--robot-radius", "0.3", "--unknown", "free", "--resolution", "0.05",
           "--occupied-thresh", "0.7", "--free-thresh", "0.2"]  # fmt: skip


def warning(map_name: str | Path) -> str:
    return (
        f"ccpp-tui: warning: {map_name}: --robot-radius 0.3, --resolution 0.05,"
        " --occupied-thresh 0.7, --free-thresh 0.2 and --unknown free are for occupancy maps"
        " (a ROS map YAML or an image) and are ignored for this text or MovingAI map\n"
    )


def command_lines(folder: Path) -> dict[str, list[str]]:
    """Each command that reads a map, as a short run on ``folder/tiny.txt``."""
    tiny = folder / "tiny.txt"
    tiny.write_text(TINY_MAP)
    (folder / "maps").mkdir()
    (folder / "maps" / "tiny.txt").write_text(TINY_MAP)
    recording = tiny_recording(folder / "run.jsonl")
    return {
        "plan": ["plan", str(tiny), "--json"],
        "compare": ["compare", str(tiny), "--planners", "ccost", "--json"],
        "bench": ["bench", "--maps", str(folder / "maps"), "--runs", "1", "--json"],
        "firmware": ["firmware", str(tiny), str(folder / "sketch")],
        "simulate": ["simulate", str(tiny), "--stdout", "--rate", "0", "--boot", "0"],
        "monitor": ["monitor", str(tiny), "--no-ui", "--replay", str(recording)],
    }


@pytest.mark.parametrize("command", ["plan", "compare", "bench", "firmware", "simulate", "monitor"])
def test_each_command_warns_once_and_keeps_its_exit_status(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str
) -> None:
    argv = command_lines(tmp_path)[command]
    plain_status = main(argv)
    plain = capsys.readouterr()
    status = main([*argv, *IGNORED])
    given = capsys.readouterr()
    assert status == plain_status == 0
    map_name = tmp_path / ("maps/tiny.txt" if command == "bench" else "tiny.txt")
    assert given.err == warning(map_name) + plain.err
    if command in ("plan", "compare"):  # the same result, but for the time planning took
        assert without_timing(json.loads(given.out)) == without_timing(json.loads(plain.out))


def without_timing(value: object) -> object:
    """A JSON value without its ``seconds`` entries (the planner's own run time)."""
    if isinstance(value, dict):
        return {key: without_timing(item) for key, item in value.items() if key != "seconds"}
    if isinstance(value, list):
        return [without_timing(item) for item in value]
    return value


def test_the_app_launch_warns_before_the_screen_opens(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from ccpp_tui.commands.launch import app_from

    tiny = tmp_path / "tiny.txt"
    tiny.write_text(TINY_MAP)
    app_from(build_app_parser().parse_args([str(tiny), *IGNORED]))
    assert capsys.readouterr().err == warning(tiny)


def test_a_movingai_map_is_warned_about_too(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "tiny.map"
    path.write_text("type octile\nheight 2\nwidth 3\nmap\n...\n.@.\n")
    assert main(["plan", str(path), "--robot-radius", "0.3", "--json"]) == 0
    assert capsys.readouterr().err == (
        f"ccpp-tui: warning: {path}: --robot-radius 0.3 is for occupancy maps"
        " (a ROS map YAML or an image) and is ignored for this text or MovingAI map\n"
    )


def test_options_at_their_defaults_and_occupancy_maps_say_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    tiny = tmp_path / "tiny.txt"
    tiny.write_text(TINY_MAP)
    # --unknown occupied is the default, and --cell-size is the robot model's too.
    assert main(["plan", str(tiny), "--unknown", "occupied", "--cell-size", "0.3", "--json"]) == 0
    assert capsys.readouterr().err == ""
    write_pgm(tmp_path / "room.pgm", np.full((20, 20), 254, dtype=np.uint8))
    yaml_path = write_map_yaml(tmp_path, "room.pgm")
    radius = ["--robot-radius", "0.05", "--unknown", "free", "--free-thresh", "0.2"]
    assert main(["plan", str(yaml_path), "--json", *radius]) == 0
    assert capsys.readouterr().err == ""


def test_a_refused_text_map_is_its_error_alone(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.txt"
    bad.write_text("..x..\n")
    assert main(["plan", str(bad), "--robot-radius", "0.3"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "warning" not in err
