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


@pytest.fixture(scope="session")
def build_firmware(
    tmp_path_factory: pytest.TempPathFactory,
) -> Callable[..., Firmware]:
    """``build_firmware(map_name, *flags)``: export, build with arduino-mk, cache per session."""
    built: dict[tuple[str, tuple[str, ...]], Firmware] = {}

    def build(map_name: str, *flags: str) -> Firmware:
        key = (map_name, flags)
        if key not in built:
            require_tools(emulator=False)
            built[key] = build_sketch(tmp_path_factory.mktemp("firmware"), map_name, flags)
        return built[key]

    return build


@pytest.fixture(scope="session")
def build_stream_firmware(
    tmp_path_factory: pytest.TempPathFactory,
) -> Callable[..., Firmware]:
    """``build_stream_firmware(map_name, *flags)``: the protocol-2 sketch, cached per session."""
    built: dict[tuple[str, tuple[str, ...]], Firmware] = {}

    def build(map_name: str, *flags: str) -> Firmware:
        key = (map_name, flags)
        if key not in built:
            require_tools(emulator=False)
            root = tmp_path_factory.mktemp("stream-firmware")
            built[key] = build_stream_sketch(root, map_name, flags)
        return built[key]

    return build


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
