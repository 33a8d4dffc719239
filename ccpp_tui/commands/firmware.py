"""``ccpp-tui firmware MAP OUTDIR``: write the follower sketch folder with the map's path.

Also home of the ``--csv`` and ``--arduino-header`` options that ``ccpp-tui
plan`` takes, so both commands export the same way.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from contextlib import contextmanager
from importlib import resources
from pathlib import Path

from ccpp_tui.commands.common import (
    add_map_arguments,
    add_robot_arguments,
    load_with_start,
    robot_from,
)
from ccpp_tui.export import PathTooLarge, check_path_fits, write_arduino_header, write_plan_csv
from ccpp_tui.grid import Grid
from ccpp_tui.maps import MapError, write_atomic
from ccpp_tui.planner import Plan, RobotModel, plan_coverage

SKETCH_NAME = "ccpp_follower"
#: The generated header's name, as ``ccpp_follower.ino`` includes it.
HEADER_NAME = "path.h"

#: arduino-mk build for an Arduino Mega 2560 with Debian's Arduino core.
#: ``CCPP_FLAGS`` carries build-time settings: ``make CCPP_FLAGS=-DCCPP_DRIVE_MS=0``.
MAKEFILE = """\
# Build with arduino-mk (Debian: apt-get install arduino-mk arduino-core-avr gcc-avr avr-libc):
#   make                  build for an Arduino Mega 2560 (build-mega-atmega2560/ccpp_follower.elf)
#   make upload           flash it (MONITOR_PORT=/dev/ttyACM0 by default)
#   make CCPP_FLAGS='-DCCPP_DRIVE_MS=0 -DCCPP_TURN_MS=0'   settings at build time
#                         (make clean first: make does not rebuild when only the flags change)
TARGET = ccpp_follower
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


def add_export_arguments(parser: argparse.ArgumentParser) -> None:
    """``--csv`` and ``--arduino-header``, as ``ccpp-tui plan`` takes them."""
    parser.add_argument(
        "--csv",
        metavar="FILE",
        help="also write the paper's CSV: boundary, obstacle cells, path (step,x,y,kind)",
    )
    parser.add_argument(
        "--arduino-header",
        metavar="FILE",
        help="also write the path as a C header (arrays in flash) for the follower sketch",
    )


def write_exports(args: argparse.Namespace, plan: Plan, grid: Grid, robot: RobotModel) -> None:
    """Write the files asked for with ``--csv`` and ``--arduino-header``."""
    if args.csv:
        with _reported(args.csv):
            write_plan_csv(plan, grid, args.csv, robot.cell_size)
    if args.arduino_header:
        with _reported(args.arduino_header):
            write_arduino_header(plan, args.arduino_header, args.map, robot)


@contextmanager
def _reported(target: str | Path, expected: str = "a file that can be written") -> Iterator[None]:
    """Turn a failed export into a :class:`MapError` naming the file (exit status 2)."""
    try:
        yield
    except PathTooLarge as error:
        raise MapError(str(target), error.found, error.expected) from None
    except OSError as error:
        raise MapError(str(target), _what_failed(error), expected) from None


def _what_failed(error: OSError) -> str:
    if isinstance(error, IsADirectoryError):
        return "a directory"
    if isinstance(error, NotADirectoryError):
        return "a file where a folder should be"
    if isinstance(error, FileNotFoundError):
        return "no such folder"
    if isinstance(error, PermissionError):
        return "no permission to write there"
    return (error.strerror or str(error)).lower()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_map_arguments(parser)
    parser.add_argument(
        "outdir",
        help=f"folder to write the sketch into; the sketch is OUTDIR/{SKETCH_NAME}/",
    )
    add_robot_arguments(parser)
    parser.add_argument(
        "--replace-sketch",
        action="store_true",
        help=f"overwrite an edited {SKETCH_NAME}.ino and Makefile (by default they are kept"
        f" and only {HEADER_NAME} is rewritten)",
    )


def shipped_sketch() -> bytes:
    """The follower sketch as the package ships it."""
    return (
        resources.files("ccpp_tui") / "firmware" / SKETCH_NAME / f"{SKETCH_NAME}.ino"
    ).read_bytes()


def write_sketch_folder(
    plan: Plan,
    outdir: str | Path,
    source: str,
    robot: RobotModel,
    replace: bool = False,
) -> tuple[Path, list[str]]:
    """Write ``OUTDIR/ccpp_follower/``; returns the folder and a line per file saying what happened.

    The sketch and Makefile are the user's to edit (the motor hooks live in
    the sketch), so an existing copy that differs from the shipped one is
    kept unless ``replace``; ``path.h`` is always rewritten.
    """
    folder = Path(outdir) / SKETCH_NAME
    header = folder / HEADER_NAME
    with _reported(header):
        check_path_fits(plan)  # before writing anything, so no half sketch is left
    with _reported(folder, "a folder that can be made"):
        folder.mkdir(parents=True, exist_ok=True)
    report = []
    for name, data in ((f"{SKETCH_NAME}.ino", shipped_sketch()), ("Makefile", MAKEFILE.encode())):
        target = folder / name
        with _reported(target):
            if target.exists() and target.read_bytes() != data and not replace:
                report.append(f"kept     {target} (edited; --replace-sketch overwrites it)")
                continue
            write_atomic(target, data)
        report.append(f"wrote    {target}")
    with _reported(header):
        write_arduino_header(plan, header, source, robot)
    report.append(f"wrote    {header} ({len(plan.path):,} steps)")
    return folder, report


def run(args: argparse.Namespace) -> int:
    grid, start = load_with_start(args)
    robot = robot_from(args)
    plan = plan_coverage(grid, start, args.order, robot)
    folder, report = write_sketch_folder(plan, args.outdir, args.map, robot, args.replace_sketch)
    for line in report:
        print(line)
    print(
        f"build and flash: arduino-cli compile --upload -b arduino:avr:mega -p PORT {folder}"
        f"  (or `make upload` in {folder} with arduino-mk)"
    )
    return 0
