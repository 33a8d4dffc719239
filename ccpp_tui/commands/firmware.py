"""``ccpp-tui firmware MAP OUTDIR``: write the follower sketch folder with the map's path.

With ``--stream`` it writes the version-2 sketch instead, which holds no path:
the monitor streams it (docs/closed-loop.md).
"""

from __future__ import annotations

import argparse

from ccpp_tui.commands.options import (
    add_map_arguments,
    add_planner_argument,
    add_robot_arguments,
    compile_kernels,
    load_with_start,
    robot_from,
)
from ccpp_tui.export import (
    HEADER_NAME,
    SHARED_HEADER_NAMES,
    SKETCH_NAME,
    STREAM_SKETCH_NAME,
    write_sketch_folder,
    write_stream_sketch_folder,
)
from ccpp_tui.planner.registry import plan_with


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_map_arguments(parser)
    add_planner_argument(parser)
    parser.add_argument(
        "outdir",
        help=f"folder to write the sketch into; the sketch is OUTDIR/{SKETCH_NAME}/",
    )
    add_robot_arguments(parser)
    parser.add_argument(
        "--replace-sketch",
        action="store_true",
        help=f"overwrite an edited {SKETCH_NAME}.ino, {', '.join(SHARED_HEADER_NAMES)} and"
        f" Makefile (by default they are kept and only {HEADER_NAME} is rewritten)",
    )
    parser.add_argument(
        "--stream",
        action="store_true",
        help=f"write OUTDIR/{STREAM_SKETCH_NAME}/ instead: the protocol-2 sketch that holds no"
        " path and drives what `monitor` streams to it, replanned around new obstacles",
    )


def run(args: argparse.Namespace) -> int:
    grid, start = load_with_start(args)
    robot = robot_from(args)
    if args.stream:
        folder, report = write_stream_sketch_folder(
            grid.size, args.outdir, args.map, robot, args.replace_sketch
        )
    else:
        compile_kernels()
        plan = plan_with(args.planner, grid, start, args.order, robot)
        folder, report = write_sketch_folder(
            plan, args.outdir, args.map, robot, args.replace_sketch
        )
    for line in report:
        print(line)
    print(
        f"build and flash: arduino-cli compile --upload -b arduino:avr:mega -p PORT {folder}"
        f"  (or `make upload` in {folder} with arduino-mk)"
    )
    return 0
