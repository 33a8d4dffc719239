"""The options several commands share, and turning their values into core objects.

* the map: ``MAP``, ``--start``, ``--order`` (:func:`add_map_arguments`, :func:`load_with_start`);
* the planner: ``--planner`` (:func:`add_planner_argument`);
* the robot model: ``--speed``, ``--turn-time`` with ``--cell-size`` (:func:`robot_from`);
* the import of occupancy maps: ``--cell-size``, ``--robot-radius``, ``--resolution``,
  ``--occupied-thresh``, ``--free-thresh``, ``--unknown`` (:func:`import_settings_from`);
* the planners' compiled kernels, compiled once and said so (:func:`compile_kernels`);

The robot link's options are in :mod:`.link_options`, the exports' in :mod:`.export_options`.

A bad value raises :class:`~ccpp_tui.errors.InputError` (one line, exit status 2).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable

import numpy as np

from ccpp_tui.errors import InputError, quoted
from ccpp_tui.fleet import choose_starts, reachable
from ccpp_tui.fleet.planning import FLEET_PLANNER, MAX_ROBOTS
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.maps.load import check_start, load_map, parse_cell
from ccpp_tui.maps.occupancy import ImportSettings, check_settings
from ccpp_tui.planner import DEFAULT_ORDER, RobotModel, check_order
from ccpp_tui.planner.kernels import compile_all
from ccpp_tui.planner.metrics import ROBOT_LIMITS
from ccpp_tui.planner.registry import DEFAULT_PLANNER, planner_info, planner_names

# -- the map -------------------------------------------------------------------


def cell_argument(text: str) -> Cell:
    try:
        return parse_cell(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected X,Y (two whole numbers), got {quoted(text)}"
        ) from None


def order_argument(text: str) -> str:
    try:
        return check_order(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def add_map_arguments(parser: argparse.ArgumentParser, *, fleet: bool = False) -> None:
    """MAP, --start and --order, as every planning command takes them.

    ``fleet``: the command plans for ``--robots K`` too, so ``--start`` may be
    given once a robot (``args.start`` is then a list or ``None``).
    """
    parser.add_argument(
        "map",
        help="map file: text format, MovingAI .map, a ROS map YAML, or an image with --resolution",
    )
    if fleet:
        parser.add_argument(
            "--start",
            type=cell_argument,
            action="append",
            metavar="X,Y",
            help="start cell (y up); overrides the map's S; with --robots K, once a robot in"
            " order (the starts not given are chosen and printed)",
        )
        parser.add_argument(
            "--robots",
            type=bounded_number(int, 1, MAX_ROBOTS),
            default=1,
            metavar="K",
            help=f"plan K robots, 1 to {MAX_ROBOTS}, for the least makespan (default %(default)s)",
        )
    else:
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
    add_import_arguments(parser)


def add_import_arguments(parser: argparse.ArgumentParser) -> None:
    """``--cell-size`` and the options that turn an occupancy map or image into cells."""
    group = parser.add_argument_group(
        "occupancy maps (ROS map YAML, images)",
        "How an occupancy map becomes coverage cells; see docs/occupancy.md. A text or"
        " MovingAI map ignores all but --cell-size, with a warning.",
    )
    cell = ROBOT_LIMITS["cell_size"]
    group.add_argument(
        "--cell-size",
        type=bounded_number(float, *cell),
        default=RobotModel().cell_size,
        metavar="M",
        help=f"cell (robot footprint, tool width) size in metres, {cell[0]:g} to {cell[1]:g};"
        " occupancy maps are cut into cells this size from their origin (default %(default)s)",
    )
    group.add_argument(
        "--robot-radius",
        type=bounded_number(float, 0, cell[1], above=True),
        metavar="M",
        help="a cell is free when no occupied or unknown pixel comes within M metres of its"
        f" centre, above 0 and at most {cell[1]:g} (default half the cell size)",
    )
    group.add_argument(
        "--resolution",
        type=bounded_number(float, *RESOLUTION_LIMITS),
        metavar="M",
        help="metres a pixel spans, for an image without a map YAML,"
        f" {RESOLUTION_LIMITS[0]:g} to {RESOLUTION_LIMITS[1]:g}",
    )
    group.add_argument(
        "--occupied-thresh",
        type=THRESHOLD,
        metavar="T",
        help="occupancy (0..1) from which a pixel is occupied (default: the YAML's, 0.65 for"
        " images)",
    )
    group.add_argument(
        "--free-thresh",
        type=THRESHOLD,
        metavar="T",
        help="occupancy (0..1) up to which a pixel is free (default: the YAML's, 0.25 for images)",
    )
    group.add_argument(
        "--unknown",
        choices=("occupied", "free"),
        default="occupied",
        help="whether unknown pixels block the robot (default %(default)s)",
    )
    group.add_argument(
        "--grid-angle",
        type=grid_angle_argument,
        metavar="auto|DEG",
        help="turn the grid DEG degrees from the image's rows, or auto: the angle whose cells"
        " cover the most free floor (default 0, the grid along the rows)",
    )
    group.add_argument(
        "--grid-offset",
        type=grid_offset_argument,
        metavar="auto|X,Y",
        help="shift the grid's lines X, Y metres along its axes, 0 up to a cell, or auto: the"
        " shift whose cells cover the most (default 0,0, auto with --grid-angle)",
    )


AUTO = "auto"


def grid_angle_argument(text: str) -> float | str:
    """``auto`` or degrees, -360 to 360."""
    if text == AUTO:
        return AUTO
    return bounded_number(float, -360, 360)(text)


def grid_offset_argument(text: str) -> tuple[float, float] | str:
    """``auto`` or ``X,Y``: two numbers of metres, each from 0 (checked against the cell later)."""
    if text == AUTO:
        return AUTO
    parts = text.split(",")
    number = bounded_number(float, 0, 100)
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(
            f"expected auto or X,Y (two numbers of metres), got {quoted(text)}"
        )
    return number(parts[0]), number(parts[1])


def import_settings_from(args: argparse.Namespace) -> ImportSettings:
    """The :class:`ImportSettings` the options name; raises :class:`InputError` for bad values.

    ``--grid-offset`` left out is ``auto`` beside a ``--grid-angle``, else ``0,0``; either
    given keeps the import from shifting a grid whose cells are cut off.
    """
    angle: float | str | None = getattr(args, "grid_angle", None)
    given: tuple[float, float] | str | None = getattr(args, "grid_offset", None)
    if given is None:
        given = (0.0, 0.0) if angle is None else AUTO
    offset = None if isinstance(given, str) else given
    if offset is not None and max(offset) >= args.cell_size:
        raise InputError(
            "--grid-offset",
            f"{offset[0]:g},{offset[1]:g}",
            f"offsets below the cell size, {args.cell_size:g} m",
        )
    settings = ImportSettings(
        cell_size=args.cell_size,
        robot_radius=args.robot_radius,
        resolution=args.resolution,
        occupied_thresh=args.occupied_thresh,
        free_thresh=args.free_thresh,
        unknown_free=args.unknown == "free",
        grid_angle=0.0 if angle is None else (None if angle == AUTO else float(angle)),
        grid_offset=offset,
        shift_cut_off=angle is None and getattr(args, "grid_offset", None) is None,
    )
    check_settings(settings)
    return settings


def planner_argument(text: str) -> str:
    try:
        return planner_info(text).name
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def add_planner_argument(parser: argparse.ArgumentParser, *, fleet: bool = False) -> None:
    """--planner NAME, for every command that plans (the names come from the registry).

    ``fleet``: the command takes ``--robots``, and a fleet's default planner
    is another (:func:`planner_from` settles it).
    """
    default = (
        f"{DEFAULT_PLANNER}; {FLEET_PLANNER} with --robots above 1" if fleet else DEFAULT_PLANNER
    )
    parser.add_argument(
        "--planner",
        type=planner_argument,
        default=None if fleet else DEFAULT_PLANNER,
        metavar="NAME",
        help=f"coverage planner: {', '.join(planner_names())} (default {default})",
    )


def planner_from(args: argparse.Namespace) -> str:
    """``--planner``, or the default for one robot or for ``--robots`` K."""
    if args.planner is not None:
        return str(args.planner)
    return DEFAULT_PLANNER if getattr(args, "robots", 1) == 1 else FLEET_PLANNER


# -- the robot model -----------------------------------------------------------


def add_robot_arguments(parser: argparse.ArgumentParser) -> None:
    """--speed and --turn-time (--cell-size comes with the map arguments)."""
    defaults = RobotModel()
    speed, turn = ROBOT_LIMITS["speed"], ROBOT_LIMITS["turn_seconds"]
    parser.add_argument(
        "--speed",
        type=bounded_number(float, *speed),
        default=defaults.speed,
        metavar="M/S",
        help=f"driving speed in m/s, {speed[0]:g} to {speed[1]:g} (default %(default)s)",
    )
    parser.add_argument(
        "--turn-time",
        type=bounded_number(float, *turn),
        default=defaults.turn_seconds,
        metavar="S",
        help=f"seconds per 90 degree turn, {turn[0]:g} to {turn[1]:g} (default %(default)s)",
    )


def robot_from(args: argparse.Namespace) -> RobotModel:
    return RobotModel(args.cell_size, args.speed, args.turn_time)


def load_with_start(args: argparse.Namespace) -> tuple[Grid, Cell]:
    """Load ``args.map`` and settle the start cell; raises :class:`MapError`."""
    grid = load_map(args.map, import_settings_from(args))
    if args.start is not None:
        return grid, check_start(grid, args.start, args.map)
    start = grid.effective_start
    assert start is not None  # load_map refuses maps with no free cell
    return grid, start


def load_with_starts(args: argparse.Namespace) -> tuple[Grid, list[Cell]]:
    """Load ``args.map`` and settle ``args.robots`` starts (see docs/fleets.md); one-line errors.

    The ``--start`` cells given come first, robot 1's start is the map's
    when none is given, and the rest are chosen
    (:func:`~ccpp_tui.fleet.choose_starts`) and printed on stderr.  A start
    outside the map or on an obstacle, two robots on one cell, a start in
    another part of the map than robot 1's, or more robots than cells is an
    :class:`InputError`.
    """
    grid = load_map(args.map, import_settings_from(args))
    given = list(args.start or [])
    robots = args.robots
    if len(given) > robots:
        raise InputError(
            "--start", f"{len(given)} starts for {robots} robot(s)", "at most one a robot"
        )
    for cell in given:
        check_start(grid, cell, args.map)
    first = given[0] if given else grid.effective_start
    assert first is not None  # load_map refuses maps with no free cell
    for number, cell in enumerate(given, start=1):
        if cell in given[: number - 1]:
            other = given.index(cell) + 1
            raise InputError(
                "--start",
                f"({cell[0]}, {cell[1]}) for robots {other} and {number}",
                "a cell of its own for each robot",
            )
    if robots == 1:
        # One robot from a free cell: nothing to check against the others' starts.
        return grid, given or [first]
    component = reachable(grid, first)
    for number, cell in enumerate(given[1:], start=2):
        if not component[cell[1], cell[0]]:
            raise InputError(
                "--start",
                f"({cell[0]}, {cell[1]}) for robot {number}, walled off from robot 1's start"
                f" ({first[0]}, {first[1]})",
                "a start robot 1's start can reach",
            )
    cells = int(np.count_nonzero(component))
    if robots > cells:
        raise InputError(
            "--robots",
            f"{robots} robots for the {cells} cells reachable from ({first[0]}, {first[1]})",
            "at most one robot a cell",
        )
    if robots == len(given):
        return grid, given
    starts = choose_starts(grid, first, robots, given)
    chosen = ", ".join(
        f"robot {number} at {cell[0]},{cell[1]}"
        for number, cell in enumerate(starts, start=1)
        if number > len(given)
    )
    print(f"ccpp-tui: starts chosen: {chosen}", file=sys.stderr)
    return grid, starts


# -- numbers -------------------------------------------------------------------


def bounded_number(
    kind: Callable[[str], float],
    low: float,
    high: float,
    *,
    above: bool = False,
    zero: bool = False,
) -> Callable[[str], float]:
    """An argparse ``type=``: a finite number of ``kind`` from ``low`` (or above it) to ``high``.

    ``nan``, ``inf`` and values that overflow to them (``1e400``) are refused,
    as is a value that rounds to a bound it must stay above (``1e-400``).
    ``zero`` also allows exactly 0 below the range (``--rate 0``: as fast as it goes).
    """
    whole = kind is int
    what = "a whole number" if whole else "a number"
    low_text, high_text = (str(int(b)) if whole else f"{b:g}" for b in (low, high))
    bounds = (
        f"above {low_text} and at most {high_text}" if above else f"from {low_text} to {high_text}"
    )
    if zero:
        what = f"0 or {what}"

    def convert(text: str) -> float:
        try:
            value = kind(text)
        except ValueError:  # also a whole number of more digits than Python converts
            value = math.nan
        finite = whole or math.isfinite(value)
        if zero and value == 0:
            return value
        if not (finite and (low < value if above else low <= value) and value <= high):
            raise argparse.ArgumentTypeError(f"expected {what} {bounds}, got {quoted(text)}")
        return value

    return convert


#: The seed of a random generator: what numpy's generators take.
SEED = bounded_number(int, 0, 2**32 - 1)
#: An occupancy threshold, as a ROS map YAML gives one.
THRESHOLD = bounded_number(float, 0, 1)
#: Metres a pixel spans: a micrometre to 100 m (the largest cell).
RESOLUTION_LIMITS = (1e-6, 100.0)


def compile_kernels() -> None:
    """Compile the planners' kernels, or load them from the cache; one line on stderr first.

    Called by the commands that plan, after their input is read, so that a
    bad map is refused at once even on a first run.
    """
    compile_all(
        lambda seconds: print(
            f"ccpp-tui: compiling the planner kernels once, about {seconds} s",
            file=sys.stderr,
            flush=True,
        )
    )
