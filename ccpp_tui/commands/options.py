"""The options several commands share, and turning their values into core objects.

* the map: ``MAP``, ``--start``, ``--order`` (:func:`add_map_arguments`, :func:`load_with_start`);
* the planner: ``--planner`` (:func:`add_planner_argument`);
* the robot model: ``--speed``, ``--turn-time`` with ``--cell-size`` (:func:`robot_from`);
* the robot link: ``--port``, ``--exec``, ``--replay``, ``--record``, ...
  (:func:`link_options_from`);
* the import of occupancy maps: ``--cell-size``, ``--robot-radius``, ``--resolution``,
  ``--occupied-thresh``, ``--free-thresh``, ``--unknown`` (:func:`import_settings_from`);
* the planners' compiled kernels, compiled once and said so (:func:`compile_kernels`);
* the exports, one option a format of :mod:`ccpp_tui.export.targets`: ``--csv``,
  ``--arduino-header``, ``--waypoints``, ``--ros-path``, ``--geojson``, ``--png``
  (:func:`check_export_targets`, :func:`write_exports`).

A bad value raises :class:`~ccpp_tui.errors.InputError` (one line, exit status 2).
"""

from __future__ import annotations

import argparse
import math
import shlex
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ccpp_tui.errors import InputError, quoted
from ccpp_tui.export.picture import MAX_PICTURE_SIDE
from ccpp_tui.export.targets import (
    FORMATS,
    ExportFormat,
    PlanExport,
    check_targets,
    write_export,
)
from ccpp_tui.files import STDOUT_NAMES, writing
from ccpp_tui.fleet import FleetPlan, choose_starts, reachable
from ccpp_tui.fleet.planning import FLEET_PLANNER, MAX_ROBOTS
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.maps.load import check_start, load_map, parse_cell
from ccpp_tui.maps.occupancy import ImportSettings, check_settings
from ccpp_tui.maps.ros_yaml import image_named_by
from ccpp_tui.planner import DEFAULT_ORDER, Plan, RobotModel, check_order
from ccpp_tui.planner.kernels import compile_all
from ccpp_tui.planner.metrics import ROBOT_LIMITS
from ccpp_tui.planner.registry import DEFAULT_PLANNER, planner_info, planner_names
from ccpp_tui.robot.link import LINE_DECODERS, LineDecoder, LinkOptions, load_decoder
from ccpp_tui.robot.recording import (
    BadRecording,
    Recorder,
    RecordingError,
    check_target,
    iter_recording,
)
from ccpp_tui.robot.sources import (
    DEFAULT_BAUD,
    PORT_KINDS,
    ExecSpec,
    PortError,
    ReplaySpec,
    SerialSpec,
    SourceSpec,
)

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

    ``--grid-offset`` left out is ``auto`` beside a ``--grid-angle``, else ``0,0``.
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
    if robots == len(given) or robots == 1:
        return grid, given or [first]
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


# -- the robot link ------------------------------------------------------------


def add_link_arguments(
    parser: argparse.ArgumentParser, *, speed_alias: bool = False, fleet: bool = False
) -> None:
    """The options that say where the robot's feed comes from.

    ``speed_alias`` keeps ``--speed`` as a deprecated name of ``--replay-speed``
    (``monitor`` took it so before ``--speed`` meant the robot's speed).
    ``fleet``: each source option may be given once a robot, in any mix
    (:func:`fleet_links_from` reads them).
    """
    group = parser.add_argument_group("robot link")
    # A fleet's links may be any mix, one robot each in the order given.
    source = group if fleet else group.add_mutually_exclusive_group()
    each = {"action": _FleetLink, "default": None} if fleet else {}
    fleet_note = " (repeatable: robot i on the i-th link)" if fleet else ""
    source.add_argument(
        "--port",
        metavar="URL",
        help="serial device (/dev/ttyACM0) or pyserial URL: loop://, socket://HOST:PORT, "
        "rfc2217://HOST:PORT, hwgrep://PATTERN" + fleet_note,
        **each,  # type: ignore[arg-type]
    )
    source.add_argument(
        "--exec",
        dest="exec_command",
        metavar="COMMAND",
        help="run COMMAND (a shell command) and read the robot's lines from its output"
        + fleet_note,
        **each,  # type: ignore[arg-type]
    )
    source.add_argument(
        "--replay",
        metavar="FILE",
        help="play back a recording made with --record" + fleet_note,
        **each,  # type: ignore[arg-type]
    )
    group.add_argument(
        "--baud",
        type=bounded_number(int, 1, 12_000_000),
        default=DEFAULT_BAUD,
        help="baud rate for --port, 1 to 12000000 (default %(default)s)",
    )
    replay_speed = bounded_number(float, 0.001, 1_000_000)
    group.add_argument(
        "--replay-speed",
        dest="replay_speed",
        type=replay_speed,
        default=1.0,
        metavar="X",
        help="replay X times as fast as recorded, 0.001 to 1000000 (default %(default)s)",
    )
    if speed_alias:
        group.add_argument(
            "--speed",
            dest="replay_speed",
            type=replay_speed,
            action=_DeprecatedAlias,
            metavar="X",
            help="deprecated name of --replay-speed",
        )
    group.add_argument(
        "--record",
        metavar="FILE",
        help="save every received line to FILE (JSON Lines); FILE is replaced only by a "
        "recording of at least one line",
    )
    group.add_argument(
        "--force",
        action="store_true",
        help="let --record replace a file that is not a recording, even the map",
    )
    group.add_argument(
        "--feed-stderr",
        action="store_true",
        help="with --exec, read the command's standard error as feed too, not just log it "
        "(implied by --decode simavr: simavr prints the UART there)",
    )
    group.add_argument(
        "--decode",
        choices=["auto", "plain", *LINE_DECODERS],
        default="auto",
        help="how each line of the feed is unwrapped; auto picks simavr for an --exec "
        "command that runs simavr, else plain",
    )


class _FleetLink(argparse.Action):
    """``--port``, ``--exec`` or ``--replay`` once a robot: kept in order in ``args.links``.

    The option's own attribute holds its first value, as for one robot.
    """

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: object,
        option_string: str | None = None,
    ) -> None:
        links = list(getattr(namespace, "links", None) or [])
        links.append((self.dest, values))
        namespace.links = links
        if getattr(namespace, self.dest, None) is None:
            setattr(namespace, self.dest, values)


class _DeprecatedAlias(argparse.Action):
    """Store the value as the new option does, and say once on stderr to use the new name."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: object,
        option_string: str | None = None,
    ) -> None:
        print(
            f"ccpp-tui: {option_string} is deprecated here, use --replay-speed"
            " (--speed will be the robot's speed in m/s, as for plan)",
            file=sys.stderr,
        )
        setattr(namespace, self.dest, values)


def link_options_from(args: argparse.Namespace) -> LinkOptions | None:
    """The robot link the options name (source, decoder, recorder), or ``None`` for none."""
    spec = link_spec_from(args)
    if spec is None:
        if args.record is not None:
            raise InputError(
                "--record", "no robot link", "--port URL, --exec COMMAND or --replay FILE"
            )
        return None
    return LinkOptions(spec, decoder_from(args), recorder_from(args, spec))


def link_spec_from(args: argparse.Namespace) -> SourceSpec | None:
    """The source the link options name, or ``None`` if none was given."""
    for dest in ("port", "exec_command", "replay"):
        value = getattr(args, dest)
        if value is not None:
            return _link_spec(args, dest, value)
    return None


def fleet_links_from(args: argparse.Namespace) -> list[LinkOptions]:
    """One robot's link each, in the order the options came (``add_link_arguments(fleet=True)``).

    With ``--record FILE``, robot N records to ``FILE`` with ``-rN`` before its
    extension, as a fleet's exports are named.
    """
    links = getattr(args, "links", None) or []
    options = []
    for number, (dest, value) in enumerate(links, start=1):
        spec = _link_spec(args, dest, value)
        recorder = None
        if args.record is not None and len(links) > 1:
            recorder = _recorder(args, spec, robot_file(args.record, number))
        elif args.record is not None:
            recorder = recorder_from(args, spec)
        options.append(LinkOptions(spec, decoder_from(args), recorder))
    return options


def _link_spec(args: argparse.Namespace, dest: str, value: str) -> SourceSpec:
    """The source of one ``--port`` (``dest`` port), ``--exec`` (exec_command) or ``--replay``."""
    if dest == "port":
        try:
            return SerialSpec(value, args.baud)
        except PortError as error:
            raise InputError("--port", f"{value!r} ({error.found})", PORT_KINDS) from None
    if dest == "exec_command":
        if not value.strip():
            # sh -c "" exits at once, which would look like a robot that said nothing.
            raise InputError("--exec", "an empty command", "a shell command that runs the robot")
        return ExecSpec(value, stderr_is_feed=args.feed_stderr or decoder_name(args) == "simavr")
    if not value:
        raise InputError("--replay", "an empty file name", "a recording made with --record")
    # Read it through now (a line at a time), so a bad recording is a
    # one-line error before anything starts.
    try:
        for _record in iter_recording(value):
            pass
    except BadRecording as error:
        raise InputError(error.source, error.found, error.expected, error.line) from None
    return ReplaySpec(value, args.replay_speed)


def decoder_name(args: argparse.Namespace) -> str:
    """``--decode``, with ``auto`` settled: simavr for a command that runs simavr."""
    if args.decode != "auto":
        return str(args.decode)
    if args.exec_command is not None:
        try:
            words = shlex.split(args.exec_command) or [""]
        except ValueError:  # unbalanced quotes: the shell will say so
            words = [""]
        if Path(words[0]).name == "simavr":
            return "simavr"
    return "plain"


def decoder_from(args: argparse.Namespace) -> LineDecoder | None:
    name = decoder_name(args)
    try:
        return load_decoder(name)
    except ValueError as error:
        raise InputError("--decode", str(error), "an installed decoder") from None


def recorder_from(args: argparse.Namespace, spec: SourceSpec) -> Recorder | None:
    """The recorder ``--record`` asks for; its target is checked before the run starts."""
    if args.record is None:
        return None
    return _recorder(args, spec, args.record)


def _recorder(args: argparse.Namespace, spec: SourceSpec, target: str) -> Recorder:
    if not target:
        raise InputError("--record", "an empty file name", "a file to record to")
    check_target(target, force=args.force, keep=[args.map] if args.map else [])
    try:
        return Recorder(target, spec.description)
    except RecordingError as error:
        raise InputError(str(target), error.found, "a file that can be written") from None


# -- exports -------------------------------------------------------------------


def add_export_arguments(parser: argparse.ArgumentParser) -> None:
    """An option for every export of :data:`~ccpp_tui.export.targets.FORMATS`, as ``plan`` has."""
    cells, metric = FORMATS[:2], FORMATS[2:]
    for fmt in cells:
        parser.add_argument(fmt.option, metavar=fmt.metavar, help=fmt.help)
    group = parser.add_argument_group(
        "paths in metres and pictures", "Written atomically; see docs/occupancy.md for the formats."
    )
    for fmt in metric:
        group.add_argument(fmt.option, metavar=fmt.metavar, help=fmt.help)
    group.add_argument(
        "--frame-id",
        default="map",
        metavar="NAME",
        help="the frame_id of --ros-path and --geojson (default %(default)s)",
    )
    group.add_argument(
        "--no-edges",
        dest="edges",
        action="store_false",
        help="leave the edge passes along walls and furniture out of the metric path of an"
        " occupancy map (--waypoints, --ros-path, --geojson, --png, floor_covered)",
    )
    group.add_argument(
        "--px-per-cell",
        type=bounded_number(int, 1, MAX_PICTURE_SIDE),
        metavar="N",
        help="pixels a cell in --png (default: from the map's size, 48 for 5x5, 1 for 4096x4096)",
    )


def asked_exports(args: argparse.Namespace) -> list[tuple[ExportFormat, str]]:
    """Every export the options ask for, with its file (an empty name included)."""
    return [
        (fmt, getattr(args, fmt.name))
        for fmt in FORMATS
        if getattr(args, fmt.name, None) is not None
    ]


#: the exports written once a robot for a fleet (``-r1``, ``-r2``, ... before the extension);
#: a fleet's GeoJSON is one collection and its picture one picture
PER_ROBOT_EXPORTS = ("csv", "arduino_header", "waypoints", "ros_path")


def export_targets(args: argparse.Namespace) -> list[tuple[str, str]]:
    """``(option, file)`` of every file the export options ask for (an empty name included).

    For ``--robots`` K above 1, each of :data:`PER_ROBOT_EXPORTS` stands for
    its K files; standard output cannot take them.
    """
    robots = getattr(args, "robots", 1)
    targets = []
    for fmt, target in asked_exports(args):
        if robots == 1 or fmt.name not in PER_ROBOT_EXPORTS or not target:
            targets.append((fmt.option, target))
            continue
        if target in STDOUT_NAMES:
            raise InputError(
                fmt.option, f"standard output for {robots} robots", "a file name (one file a robot)"
            )
        targets += [
            (fmt.option, robot_file(target, number, fmt)) for number in range(1, robots + 1)
        ]
    return targets


def robot_file(name: str, number: int, fmt: ExportFormat | None = None) -> str:
    """Robot ``number``'s file of an export to ``name``: ``room.csv`` -> ``room-r2.csv``.

    The number goes before the format's whole ending (``room-r2.waypoints.csv``),
    so the file is still named as its format.  A character device
    (``/dev/null``) stays itself.
    """
    path = Path(name)
    if path.is_char_device():
        return name
    endings = [] if fmt is None else [e for e in fmt.endings if path.name.lower().endswith(e)]
    ending = endings[0] if endings else path.suffix
    stem = path.name[: len(path.name) - len(ending)] if ending else path.name
    return str(path.with_name(f"{stem}-r{number}{path.name[len(stem) :]}"))


def exports_to_stdout(args: argparse.Namespace) -> bool:
    """Whether an export writes to standard output (``--csv -``)."""
    return any(target in STDOUT_NAMES for _, target in asked_exports(args))


def check_export_targets(args: argparse.Namespace) -> None:
    """Refuse export targets that cannot work, before anything is planned or written.

    The targets of every export option (``compare --csv``, its table's file, too) through
    :func:`~ccpp_tui.export.targets.check_targets`: no folder, FIFO or empty
    name, not the map being read or its image, not two exports onto one file,
    and none on standard output beside ``--json``.
    """
    from ccpp_tui.export.metres import check_frame_id

    try:
        check_frame_id(getattr(args, "frame_id", "map"))
    except ValueError:
        raise InputError("--frame-id", quoted(args.frame_id), "a frame id without spaces") from None
    inputs = []
    for name in getattr(args, "maps", None) or [args.map]:  # compare reads several
        inputs.append(Path(name))
        image = image_named_by(Path(name))
        if image is not None:
            inputs.append(image)
    check_targets(export_targets(args), inputs, json_on_stdout=getattr(args, "json", False))


def check_picture_size(args: argparse.Namespace, grid: Grid) -> None:
    """Refuse a ``--px-per-cell`` too large for the map, before anything is planned or written."""
    from ccpp_tui.export import picture

    if not getattr(args, "png", None):
        return
    try:
        picture.check_px_per_cell(grid, args.px_per_cell or 1)
    except ValueError as error:
        raise InputError("--px-per-cell", str(args.px_per_cell), str(error)) from None


def write_exports(
    args: argparse.Namespace, plan: Plan, grid: Grid, robot: RobotModel
) -> PlanExport:
    """Write every file the export options ask for; notes go to stderr.

    Returns the export, whose metric path (:attr:`PlanExport.route`, with the
    edge passes of an occupancy map unless ``--no-edges``) is made once for
    all the files and the report.
    """
    export = PlanExport(
        plan,
        grid,
        robot,
        source=Path(args.map).name,
        frame_id=getattr(args, "frame_id", "map"),
        px_per_cell=getattr(args, "px_per_cell", None),
        edges=getattr(args, "edges", True),
    )
    for fmt, target in asked_exports(args):
        with writing(target):
            note = write_export(fmt, export, target)
        if note is not None:
            print(f"ccpp-tui: note: {note}", file=sys.stderr)
    return export


def write_fleet_exports(
    args: argparse.Namespace, fleet: FleetPlan, grid: Grid, robot: RobotModel
) -> None:
    """A fleet's exports: one file a robot (``-rN``), one GeoJSON collection, one picture.

    A robot's files are its cell path (a fleet's metric paths have no edge passes).
    """
    from ccpp_tui.export import metres, picture

    for each in fleet.robots:
        export = PlanExport(
            each.plan,
            grid,
            robot,
            source=Path(args.map).name,
            frame_id=args.frame_id,
            edges=False,
        )
        for fmt, target in asked_exports(args):
            if fmt.name in PER_ROBOT_EXPORTS:
                with writing(name := robot_file(target, each.number, fmt)):
                    write_export(fmt, export, name)
    frame = metres.frame_of(grid, robot.cell_size)
    if args.geojson:
        with writing(args.geojson):
            metres.write_fleet_geojson(fleet, frame, args.geojson, args.frame_id)
    if args.png:
        with writing(args.png):
            picture.write_fleet_png(
                fleet,
                grid,
                args.png,
                title=Path(args.map).name,
                px_per_cell=args.px_per_cell,
                frame=frame if grid.frame is not None else None,
            )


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
