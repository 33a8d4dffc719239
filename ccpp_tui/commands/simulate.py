"""``ccpp-tui simulate MAP``: a simulated robot on a pseudo-terminal, for the monitor to watch.

With ``--stream`` it is a version-2 robot (:mod:`ccpp_tui.robot.sim.streaming`)
that holds no path and drives what the monitor streams to it.
"""

from __future__ import annotations

import argparse
import functools
import sys
import threading
from collections.abc import Callable

from ccpp_tui.commands.options import (
    SEED,
    add_map_arguments,
    add_planner_argument,
    bounded_number,
    cell_argument,
    load_with_start,
)
from ccpp_tui.errors import InputError
from ccpp_tui.fleet import MAX_ROBOTS
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.robot.sim.follower import LineNoise, PtyPort, SimulatedRobot, StreamPort, drive
from ccpp_tui.robot.sim.streaming import BitNoise, StreamRobot, drive_stream

#: argparse types
_PROBABILITY = bounded_number(float, 0, 1)
#: A rate below a line in 1000 s is no simulation (and 1/rate would overflow for a denormal).
_RATE = bounded_number(float, 0.001, 1_000_000, zero=True)
_BOOT_SECONDS = bounded_number(float, 0, 3600)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_map_arguments(parser)
    add_planner_argument(parser)
    parser.add_argument(
        "--rate",
        type=_RATE,
        default=20.0,
        metavar="STEPS_PER_S",
        help="lines a second, 0.001 to 1000000 (default %(default)s; 0 sends as fast as the"
        " port takes them)",
    )
    parser.add_argument(
        "--drop",
        type=_PROBABILITY,
        default=0.0,
        metavar="P",
        help="drop POS lines with probability P, 0 to 1 (with --stream: any line, both ways)",
    )
    parser.add_argument(
        "--garble",
        type=_PROBABILITY,
        default=0.0,
        metavar="P",
        help="garble POS lines (always into malformed ones) with probability P, 0 to 1",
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
        "--seed",
        type=SEED,
        default=None,
        help="random seed for --drop and --garble, 0 to 4294967295",
    )
    parser.add_argument(
        "--boot",
        type=_BOOT_SECONDS,
        default=0.1,
        metavar="S",
        help="seconds from the port opening to READY, like a board's reset, up to 3600"
        " (default %(default)s)",
    )
    stream = parser.add_argument_group("version 2 (--stream)")
    stream.add_argument(
        "--stream",
        action="store_true",
        help="act as a version-2 robot: checked lines, the path streamed by the monitor",
    )
    stream.add_argument(
        "--corrupt",
        type=_PROBABILITY,
        default=0.0,
        metavar="P",
        help="flip bits in a fraction P of the lines, both ways (with --stream; --drop then "
        "drops lines both ways too)",
    )
    stream.add_argument(
        "--robots",
        type=bounded_number(int, 1, MAX_ROBOTS),
        default=1,
        metavar="K",
        help=f"K robots (1 to {MAX_ROBOTS}), each on its own pty, one port printed a line, for"
        " `monitor --port P1 --port P2 ...`; the hidden obstacles are in the world of all",
    )
    stream.add_argument(
        "--reset-at",
        type=bounded_number(int, 1, 10**9),
        default=None,
        metavar="STEP",
        help="reboot after driving STEP moves (1 to 1000000000), keeping the cell as the sketch"
        " does",
    )
    stream.add_argument(
        "--stuck-at",
        type=bounded_number(int, 1, 10**9),
        default=None,
        metavar="STEP",
        help="from STEP moves on (1 to 1000000000) the bumper is stuck closed: every move bumps",
    )
    stream.add_argument(
        "--moved-at",
        type=_hand_move,
        default=None,
        metavar="STEP:X,Y",
        help="after driving STEP moves, carry the robot to cell X,Y by hand; it says HERE",
    )
    parser.add_argument(
        "--stdout",
        action="store_true",
        help="write the lines to standard output instead of a pty (for `monitor --exec`)",
    )


def _hand_move(text: str) -> tuple[int, Cell]:
    step, _, cell = text.partition(":")
    if not step.isdigit() or int(step) < 1:
        raise argparse.ArgumentTypeError(f"expected STEP:X,Y with STEP 1 or more, got {text!r}")
    return int(step), cell_argument(cell)


def _check_obstacles(grid: Grid, start: Cell, obstacles: list[Cell]) -> None:
    """Refuse a hidden obstacle that is not a free cell of the map, or is the start."""
    for cell in obstacles:
        if cell == start or not grid.is_free(*cell):
            raise InputError(
                "--obstacle",
                f"{cell[0]},{cell[1]}",
                f"a free cell of the {grid.width}x{grid.height} map other than the start"
                f" {start[0]},{start[1]}",
            )


def run(args: argparse.Namespace) -> int:
    if args.stream:
        return _run_stream(args)
    stream_only = (
        ("--robots", args.robots if args.robots > 1 else 0),
        ("--corrupt", args.corrupt),
        ("--reset-at", args.reset_at),
        ("--stuck-at", args.stuck_at),
        ("--moved-at", args.moved_at),
    )
    for flag, value in stream_only:
        if value:
            raise InputError(flag, str(value), "--stream with it (a version-2 robot)")
    grid, start = load_with_start(args)
    if args.drop + args.garble > 1.0:
        raise InputError("--drop/--garble", f"{args.drop} + {args.garble}", "a sum of at most 1")
    _check_obstacles(grid, start, args.obstacle)
    robot = SimulatedRobot(grid, start, args.order, frozenset(args.obstacle), planner=args.planner)
    noise = LineNoise(args.drop, args.garble, args.seed)

    port = _open_port(args)
    try:
        ending = drive(robot, noise, port, args.rate, args.boot, _say)
        _say(
            f"{ending}: sent {noise.sent} lines ({noise.dropped} dropped, {noise.garbled} garbled)"
            + (f", obstacles found {robot.found}" if robot.found else "")
        )
        _linger(port)
    finally:
        if isinstance(port, PtyPort):
            port.close()
    return 0


def _run_stream(args: argparse.Namespace) -> int:
    if args.garble:
        raise InputError("--garble", str(args.garble), "--corrupt P with --stream")
    if args.drop + args.corrupt > 1.0:
        raise InputError("--drop/--corrupt", f"{args.drop} + {args.corrupt}", "a sum of at most 1")
    grid, start = load_with_start(args)
    _check_obstacles(grid, start, args.obstacle)
    if args.moved_at is not None and not grid.is_free(*args.moved_at[1]):
        cell = args.moved_at[1]
        raise InputError("--moved-at", f"{cell[0]},{cell[1]}", "a free cell of the map")
    if args.robots > 1:
        return _run_stream_fleet(args, grid)
    _stream_robot(args, grid, _open_port(args), _say)
    return 0


def _run_stream_fleet(args: argparse.Namespace, grid: Grid) -> int:
    """K streaming robots in one world, each on a pty of its own, in a thread each."""
    if args.stdout:
        raise InputError("--robots", str(args.robots), "one robot with --stdout")
    ports = [PtyPort() for _ in range(args.robots)]
    for port in ports:
        print(f"port: {port.name}", flush=True)
    links = " ".join(f"--port {port.name}" for port in ports)
    _say(f"connect with: ccpp-tui {args.map} {links}  (or monitor {args.map} --no-ui ...)")
    threads = [
        threading.Thread(
            target=_stream_robot,
            args=(args, grid, port, functools.partial(_say_for, number), number),
            name=f"robot-{number}",
            daemon=True,
        )
        for number, port in enumerate(ports, start=1)
    ]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    return 0


def _stream_robot(
    args: argparse.Namespace,
    grid: Grid,
    port: PtyPort | StreamPort,
    say: Callable[[str], None],
    number: int = 1,
) -> None:
    """Drive one streaming robot on ``port`` until it is done, then wait for the monitor."""
    robot = StreamRobot(
        grid,
        frozenset(args.obstacle),
        reset_at=args.reset_at,
        moved_at=args.moved_at,
        stuck_at=args.stuck_at,
    )
    # Each robot's wire has noise of its own, repeatable from the seed.
    seed = None if args.seed is None else args.seed + 2 * (number - 1)
    outward = BitNoise(args.drop, args.corrupt, seed)
    inward = BitNoise(args.drop, args.corrupt, None if seed is None else seed + 1)
    try:
        ending = drive_stream(robot, port, args.rate, outward, inward, args.boot, say)
        say(
            f"{ending} at step {robot.step}: sent {outward.passed + outward.dropped} lines "
            f"({outward.dropped} dropped, {outward.corrupted} corrupted); heard "
            f"{inward.passed} ({inward.dropped} dropped, {inward.corrupted} corrupted)"
            + (f"; obstacles found {robot.found}" if robot.found else "")
            + (f"; reset {robot.resets} time(s)" if robot.resets else "")
        )
        _linger(port, say)
    finally:
        if isinstance(port, PtyPort):
            port.close()


def _say(text: str) -> None:
    print(f"simulate: {text}", file=sys.stderr, flush=True)


def _say_for(number: int, text: str) -> None:
    _say(f"robot {number}: {text}")


def _open_port(args: argparse.Namespace) -> PtyPort | StreamPort:
    if args.stdout:
        return StreamPort()
    port = PtyPort()
    print(f"port: {port.name}", flush=True)
    _say(f"connect with: ccpp-tui {args.map} --port {port.name}")
    return port


def _linger(port: PtyPort | StreamPort, say: Callable[[str], None] = _say) -> None:
    if isinstance(port, PtyPort):
        # Closing the pty now would throw away lines the monitor has not read yet.
        say("waiting for the monitor to close the port (Ctrl-C quits)")
        while not port.wait_closed(3600):
            pass
