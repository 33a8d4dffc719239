"""PAUSE, RESUME and STOP sent to the follower sketch on an emulated Mega 2560.

simavr's command-line runner cannot send the firmware anything, so these tests
run the same emulator through ``uart_harness.c`` (libsimavr), which wires UART0
to standard input and output: the host's commands reach the firmware's real
receiver, byte by byte, as over USB.
"""

from __future__ import annotations

import queue
import subprocess
import threading
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from tests.firmware.helpers import Firmware

#: 20 ms a cell, so the room's 645 steps take seconds and the commands arrive mid-path.
COMMAND_TEST_FLAGS = (
    "-DCCPP_DRIVE_MS=20",
    "-DCCPP_TURN_MS=1",
    "-DCCPP_START_DELAY_MS=0",
    "-DCCPP_HALT_WHEN_FINISHED",
)
WAIT = 20.0


class Robot:
    """The emulated robot: lines it printed so far, and a way to send it commands."""

    def __init__(self, harness: Path, elf: Path) -> None:
        self.process = subprocess.Popen(
            [str(harness), str(elf)], stdin=subprocess.PIPE, stdout=subprocess.PIPE
        )
        self.lines: list[str] = []
        self._arrived: queue.Queue[str | None] = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        assert self.process.stdout is not None
        for raw in self.process.stdout:
            self._arrived.put(raw.decode("ascii", errors="replace").rstrip("\r\n"))
        self._arrived.put(None)

    def wait_for(self, done: Callable[[list[str]], bool], timeout: float = WAIT) -> None:
        deadline = time.monotonic() + timeout
        while not done(self.lines):
            line = self._arrived.get(timeout=max(0.0, deadline - time.monotonic()))
            if line is None:
                raise AssertionError(f"the firmware ended early: {self.lines[-5:]}")
            self.lines.append(line)

    def drain(self, seconds: float) -> None:
        """Collect whatever arrives in the next ``seconds``."""
        deadline = time.monotonic() + seconds
        while (left := deadline - time.monotonic()) > 0:
            try:
                line = self._arrived.get(timeout=left)
            except queue.Empty:
                return
            if line is None:
                return
            self.lines.append(line)

    def send(self, text: str) -> None:
        assert self.process.stdin is not None
        self.process.stdin.write(text.encode() + b"\n")
        self.process.stdin.flush()

    def positions(self) -> list[tuple[int, int]]:
        return [
            (int(x), int(y))
            for line in self.lines
            if line.startswith("POS,")
            for x, y in [line[4:].split(",")]
        ]

    def close(self) -> int:
        try:
            return self.process.wait(timeout=WAIT)
        finally:
            if self.process.poll() is None:
                self.process.kill()
                self.process.wait()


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
