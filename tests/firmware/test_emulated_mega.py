"""The follower sketch on an emulated Mega 2560, watched by the headless monitor.

Each test exports a map, builds the sketch with arduino-mk for the Mega 2560,
and runs it in simavr through ``ccpp-tui monitor MAP --exec "simavr ..."
--no-ui --until-done --json --record FILE``: the monitor reads simavr's output
through the simavr decoder and the same protocol and coverage code as a serial
port.  The motor hooks are the shipped ones (they only wait), shortened at
build time to 2 ms a cell and 1 ms a turn.

The bump test closes a real bump switch: the libsimavr harness
(``uart_harness.c``) pulls the sketch's bump pin to ground part-way through the
run, and the firmware reads it with ``digitalRead`` as on the robot.
"""

from __future__ import annotations

import re
import shlex
import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest

from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import save_map
from ccpp_tui.robot.simavr import EMULATOR_PREFIX, UNDECODED_PREFIX
from tests.firmware.helpers import EMULATOR_FLAGS, Firmware, monitor_exec, monitor_in_simavr

#: A bump switch on pin 2, and 20 ms a cell so the switch closes part-way along the path.
BUMP_TEST_FLAGS = (
    "-DCCPP_DRIVE_MS=20",
    "-DCCPP_TURN_MS=1",
    "-DCCPP_START_DELAY_MS=0",
    "-DCCPP_HALT_WHEN_FINISHED",
    "-DCCPP_BUMP_PIN=2",
)


def positions(lines: list[str]) -> list[tuple[int, int]]:
    return [
        (int(m.group(1)), int(m.group(2)))
        for line in lines
        if (m := re.fullmatch(r"POS,(\d+),(\d+)", line))
    ]


def protocol_lines(lines: list[str]) -> list[str]:
    return [line for line in lines if re.match(r"(READY|POS|OBS|DONE)\b", line)]


@pytest.mark.parametrize("map_name", ["paper-fig11.txt", "room.txt"])
def test_emulated_run_covers_the_plan(
    build_firmware: Callable[..., Firmware], tmp_path: Path, map_name: str
) -> None:
    firmware = build_firmware(map_name, *EMULATOR_FLAGS)
    run = monitor_in_simavr(map_name, firmware.elf, tmp_path / "run.jsonl")
    plan = firmware.plan
    assert run.status == 0, run
    protocol = protocol_lines(run.lines)
    assert protocol[0] == "READY"
    assert protocol[-1] == "DONE"
    # The robot reported exactly the planned path, cell by cell, in order.
    assert positions(run.lines) == plan.path
    assert len(protocol) == len(plan.path) + 2
    covered = len(set(plan.path))
    assert run.summary == {
        "lines": len(run.lines),
        "malformed": 0,
        "positions": len(plan.path),
        "covered": covered,
        "planned": covered,
        "coverage": 1.0,
        "off_plan": 0,
        "obstacles": [],
        "cut_off": 0,
        "done": True,
    }
    # simavr's own banner came through as free text, not as robot messages, and the
    # decoder understood every line simavr printed.
    assert any(line.startswith(EMULATOR_PREFIX + "Loaded") for line in run.lines)
    assert not any(line.startswith(UNDECODED_PREFIX) for line in run.lines)


def test_a_pressed_bump_switch_reports_the_cell_ahead_and_stops(
    build_firmware: Callable[..., Firmware], uart_harness: Path, tmp_path: Path
) -> None:
    # The bump switch on digital pin 2 (port E, bit 4) closes 300 ms into the run, in
    # emulated time; simavr's command line cannot do that, the libsimavr harness can.
    firmware = build_firmware("room.txt", *BUMP_TEST_FLAGS)
    feed = f"{shlex.quote(str(uart_harness))} {shlex.quote(str(firmware.elf))} --press E4 300"
    run = monitor_exec("room.txt", feed, tmp_path / "bump.jsonl")
    path = firmware.plan.path
    reported = positions(run.lines)
    assert 0 < len(reported) < len(path)
    assert reported == path[: len(reported)]
    # The obstacle is the cell the robot was driving into when the switch closed.
    x, y = path[len(reported)]
    assert protocol_lines(run.lines)[-1] == f"OBS,{x},{y}"
    assert run.lines[-1] == "STOPPED"
    assert run.summary["obstacles"] == [[x, y]]
    assert run.summary["done"] is False
    assert run.summary["malformed"] == 0
    # The firmware halted without DONE, so the feed ended: --until-done fails.
    assert run.status == 1


def test_a_path_past_64_kib_of_flash(
    build_firmware: Callable[..., Firmware], tmp_path_factory: pytest.TempPathFactory
) -> None:
    # 250 x 250 cells: 62,500 steps, 125 KB of path.  Start 30 steps from the end, so
    # the emulator reads the far end of flash, with the bump pin's digitalRead in use.
    folder = tmp_path_factory.mktemp("bigmap")
    big = folder / "open-250.txt"
    save_map(Grid.blank(250, 250), big)
    flags = (*EMULATOR_FLAGS, "-DCCPP_BUMP_PIN=2", "-DCCPP_FIRST_STEP=62470")
    firmware = build_firmware(str(big), *flags)
    assert len(firmware.plan.path) == 62500
    assert firmware.flash_bytes > 125_000
    symbols = subprocess.run(
        ["avr-nm", str(firmware.elf)], capture_output=True, text=True, check=True
    ).stdout
    address = {
        name: int(value, 16)
        for value, _, name in (
            line.split() for line in symbols.splitlines() if line.count(" ") == 2
        )
    }
    # The Arduino core's PROGMEM pin tables stay where pgm_read_byte reaches them.
    assert address["digital_pin_to_port_PGM"] < 0x10000
    assert max(v for k, v in address.items() if "ccppPath" in k) > 0x10000
    run = monitor_in_simavr(str(big), firmware.elf, folder / "big.jsonl")
    assert positions(run.lines) == firmware.plan.path[62470:]
    assert protocol_lines(run.lines)[-1] == "DONE"
    assert run.summary["malformed"] == 0
    assert run.summary["done"] is True
