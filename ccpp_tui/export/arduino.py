"""The path for the Arduino: the ``path.h`` header and the follower sketch folder.

:func:`format_arduino_header` writes the path as arrays in flash for
``ccpp_follower.ino``, refusing a path that would not leave room for the
sketch in the Mega 2560's flash.  :func:`write_sketch_folder` writes the whole
sketch folder (the shipped sketch, the two headers both sketches include, an
arduino-mk ``Makefile`` and ``path.h``) as ``ccpp-tui firmware`` does.
Documented in ``docs/robot.md``.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

import numpy as np

from ccpp_tui.errors import InputError
from ccpp_tui.files import check_regular_file, write_atomic, writing
from ccpp_tui.maps.grid import Cell
from ccpp_tui.planner import Plan, RobotModel

SKETCH_NAME = "ccpp_follower"
#: The generated header's name, as ``ccpp_follower.ino`` includes it.
HEADER_NAME = "path.h"
#: The version-2 sketch, which holds no path (``firmware --stream``), and its settings header.
STREAM_SKETCH_NAME = "ccpp_stream"
ROBOT_HEADER_NAME = "robot.h"
#: The motor hooks, bump switch and grid types that both sketches include; shipped once, in
#: ``ccpp_tui/firmware/``, and written into every sketch folder, where the Arduino IDE and
#: arduino-mk look for a sketch's own headers.
HOOKS_HEADER_NAME = "motor_hooks.h"
#: Reading the host's lines (``serviceSerial()``), which both sketches include; shipped and
#: written like :data:`HOOKS_HEADER_NAME`.
SERIAL_HEADER_NAME = "serial_lines.h"
#: The headers every sketch folder gets a copy of, in the order they are written.
SHARED_HEADER_NAMES = (HOOKS_HEADER_NAME, SERIAL_HEADER_NAME)
#: The streaming sketch sends cells as 16-bit numbers.
STREAM_MAX_SIDE = 65536

#: arduino-mk build for an Arduino Mega 2560 with Debian's Arduino core.
#: ``CCPP_FLAGS`` carries build-time settings: ``make CCPP_FLAGS=-DCCPP_DRIVE_MS=0``.
MAKEFILE_TEMPLATE = """\
# Build with arduino-mk (Debian: apt-get install arduino-mk arduino-core-avr gcc-avr avr-libc):
#   make                  build for an Arduino Mega 2560 (build-mega-atmega2560/{target}.elf)
#   make upload           flash it (MONITOR_PORT=/dev/ttyACM0 by default)
#   make CCPP_FLAGS='-DCCPP_DRIVE_MS=0 -DCCPP_TURN_MS=0'   settings at build time
#                         (make clean first: make does not rebuild when only the flags change)
TARGET = {target}
BOARD_TAG = mega
BOARD_SUB = atmega2560
ARDUINO_DIR ?= /usr/share/arduino
MONITOR_PORT ?= /dev/ttyACM0
MONITOR_BAUDRATE = 115200
# Debian 12's Arduino core needs DECIMAL_DIG to compile WString.cpp.
CXXFLAGS += -DDECIMAL_DIG=9 $(CCPP_FLAGS)
CFLAGS += $(CCPP_FLAGS)
include $(ARDUINO_DIR)/Arduino.mk
"""
MAKEFILE = MAKEFILE_TEMPLATE.format(target=SKETCH_NAME)


#: Flash of the ATmega2560 that a sketch may use: 256 KiB less the 8 KiB
#: stk500v2 bootloader (``upload.maximum_size`` of the Mega 2560 board).
MEGA2560_SKETCH_FLASH = 256 * 1024 - 8 * 1024
#: Kept free for the follower sketch, the Arduino core and the user's motor
#: code.  The bare sketch takes about 3.5 KB.
SKETCH_RESERVE = 16 * 1024
#: The most flash the path may take.
PATH_FLASH_LIMIT = MEGA2560_SKETCH_FLASH - SKETCH_RESERVE
#: Steps per PROGMEM array.  avr-gcc refuses objects over 32 KiB, so the path
#: is split into chunks of at most 4096 steps (16 KiB with 16-bit coordinates).
CHUNK_STEPS = 4096
#: Array elements per line of the generated header.
CELLS_PER_LINE = 12


class PathTooLarge(InputError):
    """A path that does not fit the board's flash next to the sketch."""


def coordinate_bytes(width: int, height: int) -> int:
    """1 when every coordinate fits a byte (sides up to 256 cells), else 2."""
    return 1 if max(width, height) <= 256 else 2


def path_flash_bytes(plan: Plan) -> int:
    """Flash the path array takes: two coordinates per step."""
    return len(plan.path) * 2 * coordinate_bytes(plan.width, plan.height)


def check_path_fits(plan: Plan, target: str = HEADER_NAME) -> None:
    """Raise :class:`PathTooLarge` when the path would crowd the sketch out of flash."""
    size = path_flash_bytes(plan)
    if size <= PATH_FLASH_LIMIT:
        return
    per_step = 2 * coordinate_bytes(plan.width, plan.height)
    raise PathTooLarge(
        target,
        f"a path of {len(plan.path):,} steps needing {size:,} bytes of flash"
        f" ({per_step} bytes a step)",
        f"at most {PATH_FLASH_LIMIT:,} bytes ({PATH_FLASH_LIMIT // per_step:,} steps) fit:"
        f" the Arduino Mega 2560 has {MEGA2560_SKETCH_FLASH:,} bytes for sketches"
        f" (256 KiB less its bootloader) and the follower keeps {SKETCH_RESERVE:,} of them;"
        " split the map or use a coarser cell",
    )


def format_arduino_header(
    plan: Plan, source: str, robot: RobotModel | None = None, guard: str = "CCPP_PATH_H"
) -> str:
    """The path as a C header for ``ccpp_follower.ino``.

    Defines ``CCPP_MAP_WIDTH``, ``CCPP_MAP_HEIGHT``, ``CCPP_STEPS``,
    ``CCPP_COORD_BYTES``, ``CCPP_CHUNK_STEPS``, the flash (``PROGMEM``) arrays
    ``ccppPath0``, ``ccppPath1``, ... of ``{x, y}`` pairs (``uint8_t`` or
    ``uint16_t``) and ``ccppChunkAddress(chunk)``, the far flash address of a
    chunk (paths longer than 64 KiB of flash need ``pgm_read_*_far``), and
    default hook timings ``CCPP_DRIVE_MS`` (one cell at the robot's speed) and
    ``CCPP_TURN_MS`` (a 90 degree turn).
    """
    check_path_fits(plan)
    _check_unit_steps(plan.path)
    robot = robot or RobotModel()
    coord = coordinate_bytes(plan.width, plan.height)
    ctype = "uint8_t" if coord == 1 else "uint16_t"
    chunks = [plan.path[i : i + CHUNK_STEPS] for i in range(0, len(plan.path), CHUNK_STEPS)]
    stats = plan.stats
    comment = [
        "Coverage path for ccpp_follower.ino, written by `ccpp-tui` (do not edit by hand).",
        f"Map: {_c_comment_text(source)} ({plan.width} x {plan.height} cells,"
        f" {robot.cell_size:g} m each); y is up from the bottom row.",
        f"Planner: Gajjar et al. C-cost CCPP, start ({plan.start[0]}, {plan.start[1]}),"
        f" direction order {plan.order}.",
        f"Robot model: {robot.speed:g} m/s, {robot.turn_seconds:g} s per 90 degree turn.",
        f"Metrics: {stats.moves:,} moves, {stats.covered:,} of {stats.reachable:,} reachable"
        f" cells covered ({stats.coverage:.1%}), {stats.unreachable:,} unreachable,"
        f" {stats.revisits:,} revisits, {stats.turns:,} turns, {stats.backtracks:,} backtracks,"
        f" about {stats.drive_seconds:,.0f} s of driving.",
        f"Flash: {path_flash_bytes(plan):,} bytes, {coord} byte(s) per coordinate,"
        f" in {len(chunks)} array(s) of up to {CHUNK_STEPS} steps.",
    ]
    lines = ["/*"]
    lines += [f" * {text}" for text in comment]
    lines += [
        " */",
        f"#ifndef {guard}",
        f"#define {guard}",
        "",
        "#include <avr/pgmspace.h>",
        "#include <stdint.h>",
        "",
        f"#define CCPP_MAP_WIDTH {plan.width}U",
        f"#define CCPP_MAP_HEIGHT {plan.height}U",
        f"#define CCPP_STEPS {len(plan.path)}UL",
        f"#define CCPP_COORD_BYTES {coord}",
        f"#define CCPP_CHUNK_STEPS {CHUNK_STEPS}UL",
        f"#define CCPP_CHUNKS {len(chunks)}",
        f"typedef {ctype} ccpp_coord_t;",
        "",
        "/* Default-hook timing from the robot model; a -D at build time overrides it. */",
        *_timing_defines(robot),
        "",
    ]
    lines += [
        "/* The path lives in a .text section, after the sketch's code, instead of PROGMEM's",
        "   .progmem: a long path there would push the Arduino core's own PROGMEM tables",
        "   (pin maps) out of the low 64 KiB that pgm_read_byte reaches. */",
        '#define CCPP_PATH_FLASH __attribute__((section(".text.ccpp_path")))',
        "",
    ]
    for index, chunk in enumerate(chunks):
        lines.append(f"const ccpp_coord_t ccppPath{index}[][2] CCPP_PATH_FLASH = {{")
        for start in range(0, len(chunk), CELLS_PER_LINE):
            cells = chunk[start : start + CELLS_PER_LINE]
            lines.append("    " + ", ".join(f"{{{x}, {y}}}" for x, y in cells) + ",")
        lines.append("};")
        lines.append("")
    lines.append("/* Far address of chunk `chunk`: read it with pgm_read_*_far. */")
    lines.append("static inline uint_farptr_t ccppChunkAddress(uint16_t chunk) {")
    lines.append("  switch (chunk) {")
    for index in range(len(chunks) - 1):
        lines.append(f"    case {index}: return pgm_get_far_address(ccppPath{index});")
    lines.append(f"    default: return pgm_get_far_address(ccppPath{len(chunks) - 1});")
    lines.append("  }")
    lines.append("}")
    lines.append("")
    lines.append(f"#endif /* {guard} */")
    return "\n".join(lines) + "\n"


def write_arduino_header(
    plan: Plan, path: str | os.PathLike[str], source: str, robot: RobotModel | None = None
) -> None:
    """Write :func:`format_arduino_header` to ``path`` atomically."""
    check_path_fits(plan, os.fspath(path))  # the error names this file, not path.h
    write_atomic(path, format_arduino_header(plan, source, robot).encode("ascii"))


def _timing_defines(robot: RobotModel) -> list[str]:
    """``CCPP_DRIVE_MS`` (one cell at the robot's speed) and ``CCPP_TURN_MS`` (a 90 degree turn),
    each unless a ``-D`` at build time set it."""
    return [
        "#ifndef CCPP_DRIVE_MS",
        f"#define CCPP_DRIVE_MS {round(1000 * robot.cell_size / robot.speed)}UL",
        "#endif",
        "#ifndef CCPP_TURN_MS",
        f"#define CCPP_TURN_MS {round(1000 * robot.turn_seconds)}UL",
        "#endif",
    ]


def _check_unit_steps(path: Sequence[Cell]) -> None:
    # The sketch derives N/S/E/W from consecutive cells, so every move must be one.
    xy = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    jumps = np.flatnonzero(np.abs(np.diff(xy, axis=0)).sum(axis=1) != 1)
    if len(jumps):
        k = int(jumps[0])
        raise ValueError(
            f"path step {k + 1} from {path[k]} to {path[k + 1]} is not one cell N/S/E/W"
        )


def _c_comment_text(text: str) -> str:
    """``text`` safe inside a C block comment and in an ASCII file."""
    safe = text.encode("ascii", "backslashreplace").decode("ascii")
    return safe.replace("*/", "*\\/")


def shipped_sketch(name: str = SKETCH_NAME) -> bytes:
    """A sketch as the package ships it: the follower, or ``ccpp_stream``."""
    return (resources.files("ccpp_tui") / "firmware" / name / f"{name}.ino").read_bytes()


def shipped_header(name: str) -> bytes:
    """A header both sketches include (of :data:`SHARED_HEADER_NAMES`), as the package ships it."""
    return (resources.files("ccpp_tui") / "firmware" / name).read_bytes()


def _sketch_folder(outdir: str | Path, name: str) -> Path:
    if not str(outdir):
        raise InputError("OUTDIR", "an empty folder name", "a folder (. for this one)")
    return Path(outdir) / name


def _write_sketch_files(folder: Path, name: str, replace: bool, header: Path) -> list[str]:
    """Write the sketch ``name``, the shared headers and the Makefile into ``folder``.

    An edited copy of any of them is kept unless ``replace``.

    Refuses (before writing anything) a sketch file or ``header`` that is not a
    regular file: reading a FIFO there would block for ever.
    """
    makefile = MAKEFILE_TEMPLATE.format(target=name).encode()
    files = (
        (f"{name}.ino", shipped_sketch(name)),
        *((header_name, shipped_header(header_name)) for header_name in SHARED_HEADER_NAMES),
        ("Makefile", makefile),
    )
    for target in [folder / file_name for file_name, _ in files] + [header]:
        check_regular_file(target, "a regular file (the sketch folder's own)")
    with writing(folder, "a folder that can be made"):
        folder.mkdir(parents=True, exist_ok=True)
    report = []
    for file_name, data in files:
        target = folder / file_name
        with writing(target):
            if target.exists() and target.read_bytes() != data and not replace:
                report.append(f"kept     {target} (edited; --replace-sketch overwrites it)")
                continue
            write_atomic(target, data)
        report.append(f"wrote    {target}")
    return report


def format_robot_header(size: tuple[int, int], source: str, robot: RobotModel) -> str:
    """``robot.h`` for the streaming sketch: the default hooks' timings from the robot model."""
    width, height = size
    return "\n".join(
        [
            "/*",
            " * Settings for ccpp_stream.ino, written by `ccpp-tui firmware --stream`.",
            f" * Map: {_c_comment_text(source)}, {width}x{height} cells of"
            f" {robot.cell_size:g} m; the path is streamed by the host, not kept here.",
            f" * Robot model: {robot.speed:g} m/s, {robot.turn_seconds:g} s per 90 degree turn.",
            " */",
            "#ifndef CCPP_ROBOT_H",
            "#define CCPP_ROBOT_H",
            *_timing_defines(robot),
            "#endif",
            "",
        ]
    )


def write_stream_sketch_folder(
    size: tuple[int, int],
    outdir: str | Path,
    source: str,
    robot: RobotModel,
    replace: bool = False,
) -> tuple[Path, list[str]]:
    """Write ``OUTDIR/ccpp_stream/``, the version-2 sketch, for a map of ``size`` cells.

    As with :func:`write_sketch_folder`, an edited sketch, shared header or Makefile is kept
    unless ``replace``; ``robot.h`` is always rewritten.
    """
    folder = _sketch_folder(outdir, STREAM_SKETCH_NAME)
    header = folder / ROBOT_HEADER_NAME
    if max(size) > STREAM_MAX_SIDE:
        raise InputError(
            source,
            f"a {size[0]}x{size[1]} map",
            f"sides of at most {STREAM_MAX_SIDE} cells (the link's 16-bit cells)",
        )
    report = _write_sketch_files(folder, STREAM_SKETCH_NAME, replace, header)
    with writing(header):
        write_atomic(header, format_robot_header(size, source, robot).encode())
    report.append(f"wrote    {header}")
    return folder, report


def write_sketch_folder(
    plan: Plan,
    outdir: str | Path,
    source: str,
    robot: RobotModel,
    replace: bool = False,
) -> tuple[Path, list[str]]:
    """Write ``OUTDIR/ccpp_follower/``; returns the folder and a line per file saying what happened.

    The sketch, the shared headers (``motor_hooks.h``, ``serial_lines.h``) and
    the Makefile are the user's to edit (the motor hooks live in
    ``motor_hooks.h``), so an existing copy that differs from the shipped one
    is kept unless ``replace``; ``path.h`` is always rewritten.
    """
    folder = _sketch_folder(outdir, SKETCH_NAME)
    header = folder / HEADER_NAME
    check_path_fits(plan, str(header))  # before writing anything, so no half sketch is left
    report = _write_sketch_files(folder, SKETCH_NAME, replace, header)
    with writing(header):
        write_arduino_header(plan, header, source, robot)
    report.append(f"wrote    {header} ({len(plan.path):,} steps)")
    return folder, report
