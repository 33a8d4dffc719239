"""PAUSE, RESUME and STOP sent to the follower sketch on an emulated Mega 2560.

simavr's command-line runner cannot send the firmware anything, so these tests
run the same emulator through ``uart_harness.c`` (libsimavr), which wires UART0
to standard input and output: the host's commands reach the firmware's real
receiver, byte by byte, as over USB.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from tests.firmware.helpers import Firmware, Robot

#: 20 ms a cell, so the room's 645 steps take seconds and the commands arrive mid-path.
COMMAND_TEST_FLAGS = (
    "-DCCPP_DRIVE_MS=20",
    "-DCCPP_TURN_MS=1",
    "-DCCPP_START_DELAY_MS=0",
    "-DCCPP_HALT_WHEN_FINISHED",
)


def count(keyword: str) -> Callable[[list[str]], int]:
    return lambda lines: sum(line.startswith(keyword) for line in lines)


@pytest.fixture
def robot(build_firmware: Callable[..., Firmware], uart_harness: Path):
    firmware = build_firmware("room.txt", *COMMAND_TEST_FLAGS)
    emulated = Robot(uart_harness, firmware.elf)
    yield emulated, firmware.plan
    if emulated.process.poll() is None:
        emulated.process.kill()
        emulated.process.wait()


def test_pause_holds_the_robot_until_resume_and_stop_ends_the_run(robot) -> None:
    emulated, plan = robot
    positions = count("POS,")
    emulated.wait_for(lambda lines: positions(lines) >= 5)
    emulated.send("PAUSE")
    emulated.wait_for(lambda lines: "PAUSED" in lines)
    held = positions(emulated.lines)
    emulated.drain(0.5)  # about half a second of emulated time, 25 cells' worth
    assert positions(emulated.lines) == held
    assert "RESUMED" not in emulated.lines

    emulated.send("resume")  # any case
    emulated.wait_for(lambda lines: positions(lines) >= held + 5)
    emulated.send("  Stop ")  # and spaces around
    status = emulated.close()
    emulated.drain(0.1)

    assert status == 0  # the sketch halted the CPU
    lines = emulated.lines
    assert lines.index("PAUSED") < lines.index("RESUMED") < lines.index("STOPPED")
    assert lines[-1] == "STOPPED"
    assert "DONE" not in lines
    reported = emulated.positions()
    # Every POS came in path order, none was skipped, and the robot stopped part-way.
    assert reported == plan.path[: len(reported)]
    assert held + 5 <= len(reported) < len(plan.path)
    # Nothing moved between PAUSED and RESUMED.
    between = lines[lines.index("PAUSED") : lines.index("RESUMED")]
    assert not any(line.startswith("POS,") for line in between)


def test_unknown_commands_are_answered_and_ignored(robot) -> None:
    emulated, plan = robot
    emulated.wait_for(lambda lines: count("POS,")(lines) >= 2)
    emulated.send("JUMP")
    emulated.send("X" * 40)
    emulated.wait_for(lambda lines: "unknown command" in lines)
    emulated.send("STOP")
    assert emulated.close() == 0
    emulated.drain(0.1)
    assert "unknown command: JUMP" in emulated.lines
    reported = emulated.positions()
    assert reported == plan.path[: len(reported)]
    assert emulated.lines[-1] == "STOPPED"
