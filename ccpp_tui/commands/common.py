"""Argument helpers shared by the commands that take a map."""

from __future__ import annotations

import argparse
from collections.abc import Callable

from ccpp_tui.grid import Cell, Grid
from ccpp_tui.maps import MapError, check_start, load_map, parse_cell
from ccpp_tui.planner import DEFAULT_ORDER, RobotModel, check_order


def cell_argument(text: str) -> Cell:
    try:
        return parse_cell(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected X,Y (two whole numbers), got {text!r}"
        ) from None


def order_argument(text: str) -> str:
    try:
        return check_order(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def add_map_arguments(parser: argparse.ArgumentParser) -> None:
    """MAP, --start and --order, as every planning command takes them."""
    parser.add_argument("map", help="map file (text format or MovingAI .map)")
    parser.add_argument(
        "--start",
        type=cell_argument,
        metavar="X,Y",
        help="start cell (y up); overrides the map's S",
    )
    parser.add_argument(
        "--order",
        type=order_argument,
        default=DEFAULT_ORDER,
        metavar="NSEW",
        help="tie-break direction order, a permutation of NSEW (default %(default)s)",
    )


def add_robot_arguments(parser: argparse.ArgumentParser) -> None:
    defaults = RobotModel()
    parser.add_argument(
        "--cell-size",
        type=float,
        default=defaults.cell_size,
        metavar="M",
        help="cell (robot footprint) size in metres (default %(default)s)",
    )
    parser.add_argument(
        "--speed",
        type=float,
        default=defaults.speed,
        metavar="M/S",
        help="driving speed in m/s (default %(default)s)",
    )
    parser.add_argument(
        "--turn-time",
        type=float,
        default=defaults.turn_seconds,
        metavar="S",
        help="seconds per 90 degree turn (default %(default)s)",
    )


def robot_from(args: argparse.Namespace) -> RobotModel:
    for name in ("cell_size", "speed"):
        if getattr(args, name) <= 0:
            raise MapError(
                f"--{name.replace('_', '-')}", str(getattr(args, name)), "a positive number"
            )
    if args.turn_time < 0:
        raise MapError("--turn-time", str(args.turn_time), "zero or more seconds")
    return RobotModel(args.cell_size, args.speed, args.turn_time)


def load_with_start(args: argparse.Namespace) -> tuple[Grid, Cell]:
    """Load ``args.map`` and settle the start cell; raises :class:`MapError`."""
    grid = load_map(args.map)
    if args.start is not None:
        return grid, check_start(grid, args.start, args.map)
    start = grid.effective_start
    assert start is not None  # load_map refuses maps with no free cell
    return grid, start


def bounded_number(
    kind: Callable[[str], float],
    low: float | None = None,
    high: float | None = None,
    *,
    above: bool = False,
) -> Callable[[str], float]:
    """An argparse ``type=``: a number of ``kind`` from ``low`` (or above it) to ``high``."""

    def convert(text: str) -> float:
        try:
            value = kind(text)
        except ValueError:
            what = "a whole number" if kind is int else "a number"
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        if low is not None and (value <= low if above else value < low):
            raise argparse.ArgumentTypeError(
                f"expected a number {'above' if above else 'of at least'} {low:g}, got {text!r}"
            )
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"expected at most {high:g}, got {text!r}")
        return value

    return convert
