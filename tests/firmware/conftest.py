"""Fixtures for the firmware tests: the sketch built once per session, the UART harness."""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest

from tests.firmware.helpers import (
    HARNESS_SOURCE,
    SIMAVR_HEADERS,
    Firmware,
    build_sketch,
    build_stream_sketch,
    require_tools,
)


def cached_builds(
    tmp_path_factory: pytest.TempPathFactory,
    folder: str,
    build_in: Callable[[Path, str, tuple[str, ...]], Firmware],
) -> Callable[..., Firmware]:
    """``build(map_name, *flags)``: ``build_in`` a new temporary ``folder``, once per arguments."""
    built: dict[tuple[str, tuple[str, ...]], Firmware] = {}

    def build(map_name: str, *flags: str) -> Firmware:
        key = (map_name, flags)
        if key not in built:
            require_tools(emulator=False)
            built[key] = build_in(tmp_path_factory.mktemp(folder), map_name, flags)
        return built[key]

    return build


@pytest.fixture(scope="session")
def build_firmware(
    tmp_path_factory: pytest.TempPathFactory,
) -> Callable[..., Firmware]:
    """``build_firmware(map_name, *flags)``: export, build with arduino-mk, cache per session."""
    return cached_builds(tmp_path_factory, "firmware", build_sketch)


@pytest.fixture(scope="session")
def build_stream_firmware(
    tmp_path_factory: pytest.TempPathFactory,
) -> Callable[..., Firmware]:
    """``build_stream_firmware(map_name, *flags)``: the protocol-2 sketch, cached per session."""
    return cached_builds(tmp_path_factory, "stream-firmware", build_stream_sketch)


@pytest.fixture(scope="session")
def uart_harness(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``uart_harness.c`` compiled against libsimavr: the emulator with its UART on stdin/stdout."""
    require_tools(emulator=True)
    if shutil.which("gcc") is None or not (SIMAVR_HEADERS / "sim_avr.h").is_file():
        pytest.skip("needs gcc and libsimavr-dev: apt-get install gcc libc6-dev libsimavr-dev")
    binary = tmp_path_factory.mktemp("harness") / "uart_harness"
    command = ["gcc", "-O2", "-Wall", "-o", str(binary), str(HARNESS_SOURCE)]
    result = subprocess.run(
        [*command, f"-I{SIMAVR_HEADERS}", "-lsimavr"],
        capture_output=True,
        text=True,
    )
    if result.returncode != 0:
        pytest.fail(f"building the UART harness failed:\n{result.stderr}")
    return binary
