"""The follower sketch on an emulated Mega 2560: built with arduino-mk, run in simavr.

The motor hooks are the shipped ones (they only wait), shortened at build time
to 2 ms a cell and 1 ms a turn.  The bump test sets CCPP_SIMULATED_BUMP_STEP,
which makes the sensor read "pressed" at one step: simavr's command-line runner
cannot drive a pin, so the sensor reading is simulated while everything after
it (the OBS report for the cell ahead, the stop) is the real firmware.
"""

from __future__ import annotations

import re
import subprocess
from collections.abc import Callable
from pathlib import Path

from ccpp_tui.grid import Grid
from ccpp_tui.maps import save_map

from .conftest import EMULATOR_FLAGS, Firmware, run_in_simavr


def positions(lines: list[str]) -> list[tuple[int, int]]:
    return [
        (int(m.group(1)), int(m.group(2)))
        for line in lines
        if (m := re.fullmatch(r"POS,(\d+),(\d+)", line))
    ]


def protocol_lines(lines: list[str]) -> list[str]:
    return [line for line in lines if re.match(r"(READY|POS|OBS|DONE)\b", line)]


def test_emulated_run_reports_the_plan(build_firmware: Callable[..., Firmware]) -> None:
    for map_name in ("paper-fig11.txt", "room.txt"):
        firmware = build_firmware(map_name, *EMULATOR_FLAGS)
        run = run_in_simavr(firmware.elf)
        protocol = protocol_lines(run.lines)
        assert protocol[0] == "READY"
        assert protocol[-1] == "DONE"
        assert positions(run.lines) == firmware.plan.path
        assert len(protocol) == len(firmware.plan.path) + 2
        assert any(line.startswith("simavr: Loaded") for line in run.lines)


def test_a_bump_reports_the_cell_ahead_and_stops(build_firmware: Callable[..., Firmware]) -> None:
    firmware = build_firmware("paper-fig11.txt", *EMULATOR_FLAGS, "-DCCPP_SIMULATED_BUMP_STEP=10")
    run = run_in_simavr(firmware.elf)
    path = firmware.plan.path
    assert positions(run.lines) == path[:10]
    x, y = path[10]
    assert protocol_lines(run.lines)[-1] == f"OBS,{x},{y}"
    assert "STOPPED" in run.lines
    assert "DONE" not in run.lines


def test_a_path_past_64_kib_of_flash(
    build_firmware: Callable[..., Firmware], tmp_path_factory
) -> None:
    # 250 x 250 cells: 62,500 steps, 125 KB of path.  Start 30 steps from the end, so
    # the emulator reads the far end of flash, with the bump pin's digitalRead in use.
    folder: Path = tmp_path_factory.mktemp("bigmap")
    big = folder / "open-250.txt"
    save_map(Grid.blank(250, 250), big)
    firmware = build_firmware(
        str(big), *EMULATOR_FLAGS, "-DCCPP_BUMP_PIN=2", "-DCCPP_FIRST_STEP=62470"
    )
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
    run = run_in_simavr(firmware.elf)
    assert positions(run.lines) == firmware.plan.path[62470:]
    assert protocol_lines(run.lines)[-1] == "DONE"
