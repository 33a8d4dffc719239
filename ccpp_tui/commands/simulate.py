"""``ccpp-tui simulate MAP``: a simulated robot on a pseudo-terminal, for the monitor to watch."""

from __future__ import annotations

import argparse
import sys

from ccpp_tui.commands.options import (
    add_map_arguments,
    bounded_number,
    cell_argument,
    load_with_start,
)
from ccpp_tui.errors import InputError
from ccpp_tui.robot.simulator import LineNoise, PtyPort, SimulatedRobot, StreamPort, drive

#: argparse types
_PROBABILITY = bounded_number(float, 0, 1)
_AT_LEAST_0 = bounded_number(float, 0)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_map_arguments(parser)
    parser.add_argument(
        "--rate",
        type=_AT_LEAST_0,
        default=20.0,
        metavar="STEPS_PER_S",
        help="lines a second (default %(default)s; 0 sends as fast as the port takes them)",
    )
    parser.add_argument(
        "--drop",
        type=_PROBABILITY,
        default=0.0,
        metavar="P",
        help="drop POS lines with probability P",
    )
    parser.add_argument(
        "--garble",
        type=_PROBABILITY,
        default=0.0,
        metavar="P",
        help="garble POS lines (always into malformed ones) with probability P",
    )
    parser.add_argument(
        "--obstacle",
        type=cell_argument,
        action="append",
        default=[],
        metavar="X,Y",
        help="a hidden obstacle the map does not show (repeatable); reported as OBS when reached",
    )
    parser.add_argument(
        "--seed", type=int, default=None, help="random seed for --drop and --garble"
    )
    parser.add_argument(
        "--boot",
        type=_AT_LEAST_0,
        default=0.1,
        metavar="S",
        help="seconds from the port opening to READY, like a board's reset (default %(default)s)",
    )
    parser.add_argument(
        "--stdout",
        action="store_true",
        help="write the lines to standard output instead of a pty (for `monitor --exec`)",
    )


def run(args: argparse.Namespace) -> int:
    grid, start = load_with_start(args)
    if args.drop + args.garble > 1.0:
        raise InputError("--drop/--garble", f"{args.drop} + {args.garble}", "a sum of at most 1")
    try:
        robot = SimulatedRobot(grid, start, args.order, frozenset(args.obstacle))
    except ValueError as error:
        raise InputError(
            "--obstacle", str(error), "a free cell of the map other than the start"
        ) from None
    noise = LineNoise(args.drop, args.garble, args.seed)

    def say(text: str) -> None:
        print(f"simulate: {text}", file=sys.stderr, flush=True)

    port: PtyPort | StreamPort
    if args.stdout:
        port = StreamPort()
    else:
        port = PtyPort()
        print(f"port: {port.name}", flush=True)
        say(f"connect with: ccpp-tui {args.map} --port {port.name}")
    try:
        ending = drive(robot, noise, port, args.rate, args.boot, say)
        say(
            f"{ending}: sent {noise.sent} lines ({noise.dropped} dropped, {noise.garbled} garbled)"
            + (f", obstacles found {robot.found}" if robot.found else "")
        )
        if isinstance(port, PtyPort):
            # Closing the pty now would throw away lines the monitor has not read yet.
            say("waiting for the monitor to close the port (Ctrl-C quits)")
            while not port.wait_closed(3600):
                pass
    finally:
        if isinstance(port, PtyPort):
            port.close()
    return 0
