"""``ccpp-tui firmware MAP OUTDIR``: write the follower sketch folder with the map's path.

With ``--stream`` it writes the version-2 sketch instead, which holds no path:
the monitor streams it (docs/closed-loop.md).  With ``--robots K`` it writes
one follower sketch a robot, ``OUTDIR/rN/ccpp_follower/`` with robot N's path
(docs/fleets.md); the stream sketch is one build for every robot.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ccpp_tui.commands.options import (
    add_map_arguments,
    add_planner_argument,
    add_robot_arguments,
    load_with_starts,
    planner_from,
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
from ccpp_tui.fleet import plan_fleet
from ccpp_tui.planner.registry import plan_with


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_map_arguments(parser, fleet=True)
    add_planner_argument(parser, fleet=True)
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
    grid, starts = load_with_starts(args)
    robot = robot_from(args)
    if args.stream:
        folder, report = write_stream_sketch_folder(
            grid.size, args.outdir, args.map, robot, args.replace_sketch
        )
        if args.robots > 1:
            report.append(
                f"one sketch for all {args.robots} robots: it holds no path, so each robot"
                " runs the same build and is streamed its own path"
            )
        folders = [folder]
    elif args.robots > 1:
        fleet = plan_fleet(grid, starts, planner_from(args), args.order, robot)
        report, folders = [], []
        for each in fleet.robots:
            folder, lines = write_sketch_folder(
                each.plan,
                Path(args.outdir) / f"r{each.number}",
                args.map,
                robot,
                args.replace_sketch,
            )
            report += [f"robot {each.number}: {line}" for line in lines]
            folders.append(folder)
    else:
        plan = plan_with(planner_from(args), grid, starts[0], args.order, robot)
        folder, report = write_sketch_folder(
            plan, args.outdir, args.map, robot, args.replace_sketch
        )
        folders = [folder]
    for line in report:
        print(line)
    for folder in folders:
        print(
            f"build and flash: arduino-cli compile --upload -b arduino:avr:mega -p PORT {folder}"
            f"  (or `make upload` in {folder} with arduino-mk)"
        )
    return 0
