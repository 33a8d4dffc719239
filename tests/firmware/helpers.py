"""Building the follower sketch with arduino-mk for an Arduino Mega 2560, and running it.

The tests that need the AVR tool chain or simavr skip, saying what is missing,
when Debian's ``gcc-avr avr-libc arduino-core-avr arduino-mk simavr`` are not
installed (``.ci/run`` installs them).
"""

from __future__ import annotations

import json
import queue
import re
import shlex
import shutil
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest

from ccpp_tui.export import write_sketch_folder, write_stream_sketch_folder
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner import Plan, RobotModel
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.robot.recording import iter_recording
from tests.helpers import MAPS_DIR

ARDUINO_DIR = Path("/usr/share/arduino")
APT_PACKAGES = "gcc-avr avr-libc arduino-core-avr arduino-mk simavr libsimavr-dev gcc"

#: Build-time settings that make an emulated run take seconds: the default
#: motor hooks wait 2 ms a cell and 1 ms a turn, the sketch starts at once
#: and halts the CPU when it finishes, which ends simavr.
EMULATOR_FLAGS = (
    "-DCCPP_DRIVE_MS=2",
    "-DCCPP_TURN_MS=1",
    "-DCCPP_START_DELAY_MS=0",
    "-DCCPP_HALT_WHEN_FINISHED",
)


def missing_tools(*, emulator: bool) -> list[str]:
    missing = [tool for tool in ("make", "avr-gcc", "avr-size") if shutil.which(tool) is None]
    if not (ARDUINO_DIR / "Arduino.mk").is_file():
        missing.append(str(ARDUINO_DIR / "Arduino.mk") + " (arduino-mk)")
    if not (ARDUINO_DIR / "hardware" / "arduino" / "avr" / "cores").is_dir():
        missing.append("the Arduino AVR core (arduino-core-avr)")
    if emulator and shutil.which("simavr") is None:
        missing.append("simavr")
    return missing


def require_tools(*, emulator: bool) -> None:
    missing = missing_tools(emulator=emulator)
    if missing:
        pytest.skip(f"needs {', '.join(missing)}: apt-get install {APT_PACKAGES} (as .ci/run does)")


@dataclass(frozen=True)
class Firmware:
    """A built sketch: its plan, ELF image, flash and RAM use and how long the build took."""

    plan: Plan
    elf: Path
    flash_bytes: int
    build_seconds: float
    #: statically allocated RAM: .data, .bss and .noinit
    ram_bytes: int = 0


def plan_for(map_name: str) -> Plan:
    path = Path(map_name)
    return plan_coverage(load_map(path if path.is_absolute() else MAPS_DIR / map_name))


def build_sketch(root: Path, map_name: str, flags: tuple[str, ...]) -> Firmware:
    plan = plan_for(map_name)
    folder, _ = write_sketch_folder(plan, root, map_name, RobotModel())
    return make_sketch(folder, root / "build", plan, flags)


def build_stream_sketch(root: Path, map_name: str, flags: tuple[str, ...]) -> Firmware:
    """The protocol-2 sketch as ``ccpp-tui firmware MAP OUTDIR --stream`` writes it, built."""
    plan = plan_for(map_name)
    folder, _ = write_stream_sketch_folder(plan_size(plan), root, map_name, RobotModel())
    return make_sketch(folder, root / "build", plan, flags)


def plan_size(plan: Plan) -> tuple[int, int]:
    return plan.width, plan.height


def make_sketch(folder: Path, objdir: Path, plan: Plan, flags: tuple[str, ...]) -> Firmware:
    began = time.perf_counter()
    result = subprocess.run(
        ["make", "-C", str(folder), f"OBJDIR={objdir}", "CCPP_FLAGS=" + " ".join(flags)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    seconds = time.perf_counter() - began
    if result.returncode != 0:
        pytest.fail(f"arduino-mk build failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}")
    (elf,) = objdir.glob("*.elf")
    size = subprocess.run(
        ["avr-size", "--format=berkeley", str(elf)], capture_output=True, text=True, check=True
    ).stdout
    text, data = (int(n) for n in re.split(r"\s+", size.splitlines()[1].strip())[:2])
    sections = subprocess.run(
        ["avr-size", "-A", str(elf)], capture_output=True, text=True, check=True
    ).stdout
    ram = sum(
        int(row.split()[1])
        for row in sections.splitlines()
        if row.split()[:1] in ([".data"], [".bss"], [".noinit"])
    )
    return Firmware(plan, elf, text + data, seconds, ram)


@dataclass(frozen=True)
class MonitoredRun:
    """An emulated run watched by ``ccpp-tui monitor --no-ui``: its summary and every line."""

    status: int
    summary: dict[str, object]
    lines: list[str]
    seconds: float


def monitor_in_simavr(map_name: str, elf: Path, record: Path, timeout: float = 120) -> MonitoredRun:
    """Run ``elf`` in simavr through ``ccpp-tui monitor MAP --exec ... --until-done --json``."""
    require_tools(emulator=True)
    simavr = f"simavr -m atmega2560 -f 16000000 {shlex.quote(str(elf))}"
    return monitor_exec(map_name, simavr, record, timeout)


def monitor_exec(map_name: str, feed: str, record: Path, timeout: float = 120) -> MonitoredRun:
    """``ccpp-tui monitor MAP --exec FEED --no-ui --until-done --json --record RECORD``."""
    path = Path(map_name)
    command = [
        sys.executable,
        "-m",
        "ccpp_tui",
        "monitor",
        str(path if path.is_absolute() else MAPS_DIR / map_name),
        "--exec",
        feed,
        "--no-ui",
        "--until-done",
        "--json",
        "--record",
        str(record),
    ]
    began = time.perf_counter()
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        # SIGTERM: the monitor ends the emulator it runs, as it does on ctrl+C.
        process.terminate()
        out, err = process.communicate()
        pytest.fail(f"the monitor did not finish in {timeout} s:\n{err[-3000:]}")
    seconds = time.perf_counter() - began
    try:
        summary = json.loads(out.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        pytest.fail(f"no JSON summary from the monitor:\n{out}\n{err}")
    lines = [entry.line for entry in iter_recording(record)]
    return MonitoredRun(process.returncode, summary, lines, seconds)


HARNESS_SOURCE = Path(__file__).with_name("uart_harness.c")
SIMAVR_HEADERS = Path("/usr/include/simavr")


#: Seconds a firmware test waits for the emulated board before it fails.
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
