"""The follower sketch builds with arduino-mk for the Mega 2560, as shipped and for the emulator."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from ccpp_tui.export import MEGA2560_SKETCH_FLASH, SKETCH_RESERVE, path_flash_bytes
from tests.firmware.helpers import EMULATOR_FLAGS, Firmware


@pytest.mark.parametrize("map_name", ["paper-fig11.txt", "room.txt"])
def test_sketch_builds_for_the_mega(build_firmware: Callable[..., Firmware], map_name: str) -> None:
    firmware = build_firmware(map_name, *EMULATOR_FLAGS)
    assert firmware.elf.stat().st_size > 0
    sketch_bytes = firmware.flash_bytes - path_flash_bytes(firmware.plan)
    # The reserve the flash check keeps for the sketch really covers the bare sketch.
    assert 0 < sketch_bytes < SKETCH_RESERVE / 2
    assert firmware.flash_bytes < MEGA2560_SKETCH_FLASH


def test_shipped_settings_with_a_bump_pin_build(build_firmware: Callable[..., Firmware]) -> None:
    firmware = build_firmware("room.txt", "-DCCPP_BUMP_PIN=2")
    assert firmware.flash_bytes > path_flash_bytes(firmware.plan)
