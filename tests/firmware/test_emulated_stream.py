"""The streaming sketch (protocol 2) on an emulated Mega 2560, fed by ``ccpp-tui monitor``.

``world.py`` runs the sketch in the UART harness and plays its surroundings:
obstacles the map does not show press the bump pin when the robot drives into
them, and ``--reset-after`` resets the AVR mid-run.  The monitor is the real
one (``monitor --exec``), so the host side is the product's own feeder.
"""

from __future__ import annotations

import shlex
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from ccpp_tui.maps.load import load_map
from ccpp_tui.robot.checked import frame, unframe
from tests.firmware.helpers import Firmware, Robot, monitor_exec
from tests.helpers import MAPS_DIR
from tests.robot.helpers import reachable

#: 10 ms a cell, the Mega's pin 2 as the bumper, halt once the host has heard DONE.
STREAM_FLAGS = (
    "-DCCPP_DRIVE_MS=10",
    "-DCCPP_TURN_MS=1",
    "-DCCPP_BUMP_PIN=2",
    "-DCCPP_HALT_WHEN_FINISHED",
)
HIDDEN = [(5, 3), (10, 6)]
WORLD = Path(__file__).with_name("world.py")


@pytest.fixture
def stream_firmware(build_stream_firmware: Callable[..., Firmware]) -> Firmware:
    return build_stream_firmware("room.txt", *STREAM_FLAGS)


def world_feed(harness: Path, firmware: Firmware, *options: str) -> str:
    obstacles = [arg for cell in HIDDEN for arg in ("--obstacle", f"{cell[0]},{cell[1]}")]
    words = [sys.executable, str(WORLD), str(harness), str(firmware.elf), *obstacles, *options]
    return shlex.join(words)


def robot_lines(lines: list[str], kind: str) -> list[list[str]]:
    bodies = (unframe(line) for line in lines)
    return [body.split(",") for body in bodies if body is not None and body.startswith(kind + ",")]


def test_the_streaming_sketch_fits_the_mega_with_room_to_spare(stream_firmware: Firmware) -> None:
    assert stream_firmware.flash_bytes < 16 * 1024
    assert stream_firmware.ram_bytes < 2 * 1024  # of 8 KiB: the rest is stack and motor code


def test_two_unknown_obstacles_are_driven_around_without_a_rebuild(
    stream_firmware: Firmware, uart_harness: Path, tmp_path: Path
) -> None:
    run = monitor_exec("room.txt", world_feed(uart_harness, stream_firmware), tmp_path / "r.jsonl")
    summary = run.summary
    assert run.status == 0, summary
    grid = load_map(MAPS_DIR / "room.txt")
    expected = reachable(grid, stream_firmware.plan.start, HIDDEN)
    assert summary["done"] is True and summary["protocol"] == 2
    assert summary["obstacles"] == [list(cell) for cell in HIDDEN]
    assert summary["covered"] == len(expected) and summary["coverage"] == 1.0
    assert summary["replans"] == 2 and summary["corrupt"] == 0 and summary["lost"] == 0
    # The robot said where it bumped, and drove on: POS lines follow each OBS.
    obstacles = [(int(f[3]), int(f[4])) for f in robot_lines(run.lines, "OBS")]
    assert obstacles[:1] == [HIDDEN[0]] and HIDDEN[1] in obstacles
    positions = [(int(f[3]), int(f[4])) for f in robot_lines(run.lines, "POS")]
    assert set(positions) | {stream_firmware.plan.start} == expected
    assert not set(HIDDEN) & set(positions)


def test_a_reset_mid_run_resumes_and_still_covers_everything_once(
    stream_firmware: Firmware, uart_harness: Path, tmp_path: Path
) -> None:
    feed = world_feed(uart_harness, stream_firmware, "--reset-after", "300")
    run = monitor_exec("room.txt", feed, tmp_path / "r.jsonl")
    summary = run.summary
    assert run.status == 0, summary
    grid = load_map(MAPS_DIR / "room.txt")
    assert summary["done"] is True
    assert summary["covered"] == len(reachable(grid, stream_firmware.plan.start, HIDDEN))
    assert len(robot_lines(run.lines, "READY")) == 2  # booted, then reset
    # After the reset it said where it was (its cell survives a reset) and went on from there.
    here = robot_lines(run.lines, "HERE")
    assert any(len(fields) == 8 and fields[4] == "300" for fields in here)
    # Every step was driven once: the steps of its POS lines count up with no repeat.
    steps = [int(f[2]) for f in robot_lines(run.lines, "POS")]
    assert steps == list(range(1, len(steps) + 1))


@pytest.mark.parametrize("step", [1, 40, 200])
def test_a_reset_before_any_obstacle_leaves_the_bumper_released(
    stream_firmware: Firmware, uart_harness: Path, tmp_path: Path, step: int
) -> None:
    # The harness once put back after a reset only the pins it had set; the bump pin, never
    # pressed yet, came back low, and the sketch found obstacles on every side.
    feed = world_feed(uart_harness, stream_firmware, "--reset-after", str(step))
    run = monitor_exec("room.txt", feed, tmp_path / "r.jsonl", timeout=60)
    summary = run.summary
    assert run.status == 0, summary
    grid = load_map(MAPS_DIR / "room.txt")
    assert summary["done"] is True and summary["sensor_faults"] == 0
    assert summary["obstacles"] == [list(cell) for cell in HIDDEN]
    assert summary["covered"] == len(reachable(grid, stream_firmware.plan.start, HIDDEN))
    assert len(robot_lines(run.lines, "READY")) == 2  # booted, then reset
    obstacles = [(int(f[3]), int(f[4])) for f in robot_lines(run.lines, "OBS")]
    assert set(obstacles) == set(HIDDEN)  # no cell it never bumped into


def test_the_sketch_takes_checked_lines_ignores_corrupt_ones_and_keeps_the_commands(
    stream_firmware: Firmware, uart_harness: Path
) -> None:
    robot = Robot(uart_harness, stream_firmware.elf)
    try:
        robot.wait_for(lambda lines: any(line.startswith("$HERE,1,") for line in lines))
        assert unframe(robot.lines[-2]) == "READY,0,2,256"
        assert unframe(robot.lines[-1]) == "HERE,1,256"  # a power-on: it does not know

        robot.send(frame("AT,1,0,1,2,-"))
        robot.wait_for(lambda lines: any(acks(lines, 1)))
        assert acks(robot.lines, 1)[0][3:] == ["0", "0", "0"]  # no route, step 0, no moves

        window = frame("MOVES,2,1,0,0,EEEE")
        corrupt = window.replace("EEEE", "EEEW")  # the check no longer fits
        robot.send(corrupt)
        robot.drain(0.3)
        assert not acks(robot.lines, 2) and not robot_lines(robot.lines, "POS")
        robot.send(window)
        robot.send(window)  # a duplicate: acknowledged, ignored
        robot.wait_for(lambda lines: len(acks(lines, 2)) == 2)
        robot.wait_for(lambda lines: len(robot_lines(lines, "POS")) == 4)
        assert all(fields[-1] == "4" for fields in acks(robot.lines, 2))  # moves up to step 4
        cells = [(int(f[3]), int(f[4])) for f in robot_lines(robot.lines, "POS")]
        assert cells == [(2, 2), (3, 2), (4, 2), (5, 2)]
        robot.wait_for(lambda lines: bool(robot_lines(lines, "WAIT")))  # out of moves: it waits

        robot.send("pause")  # plain, as typed in a serial monitor
        robot.send(frame("MOVES,3,1,4,1,NNN"))
        robot.wait_for(lambda lines: bool(robot_lines(lines, "PAUSED")))
        robot.drain(0.3)
        assert len(robot_lines(robot.lines, "POS")) == 4  # paused: held
        robot.send(frame("RESUME,4"))
        robot.wait_for(lambda lines: bool(robot_lines(lines, "DONE")))
        assert [int(f[2]) for f in robot_lines(robot.lines, "POS")] == list(range(1, 8))
        robot.send(frame("DONE,5"))  # heard: the run is over, the CPU halts
        assert robot.close() == 0
    finally:
        if robot.process.poll() is None:
            robot.process.kill()
            robot.process.wait()


def acks(lines: list[str], hseq: int) -> list[list[str]]:
    return [fields for fields in robot_lines(lines, "ACK") if fields[2] == str(hseq)]
