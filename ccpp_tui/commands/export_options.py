"""The export options the commands share, and writing what they ask for.

One option a format of :mod:`ccpp_tui.export.targets` (``--csv``, ``--arduino-header``,
``--waypoints``, ``--ros-path``, ``--geojson``, ``--png``), their targets checked before
anything is planned (:func:`check_export_targets`) and written after
(:func:`write_exports`, or :func:`write_fleet_exports` once a robot for a fleet).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ccpp_tui.commands.options import bounded_number
from ccpp_tui.errors import InputError, quoted
from ccpp_tui.export.picture import MAX_PICTURE_SIDE
from ccpp_tui.export.targets import (
    FORMATS,
    ExportFormat,
    PlanExport,
    check_targets,
    fleet_files,
    write_export,
    write_fleet_export,
)
from ccpp_tui.files import STDOUT_NAMES, writing
from ccpp_tui.fleet import FleetPlan
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.ros_yaml import image_named_by
from ccpp_tui.planner import Plan, RobotModel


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


def export_targets(args: argparse.Namespace) -> list[tuple[str, str]]:
    """``(option, file)`` of every file the export options ask for (an empty name included).

    For ``--robots`` K above 1, each of :data:`PER_ROBOT_EXPORTS` stands for
    its K files; standard output cannot take them.
    """
    robots = getattr(args, "robots", 1)
    targets = []
    for fmt, target in asked_exports(args):
        files = fleet_files(fmt, target, robots) if target else [target]
        if len(files) > 1 and target in STDOUT_NAMES:
            raise InputError(
                fmt.option, f"standard output for {robots} robots", "a file name (one file a robot)"
            )
        targets += [(fmt.option, name) for name in files]
    return targets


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


def write_fleet_exports(args: argparse.Namespace, fleet: FleetPlan, grid: Grid) -> None:
    """A fleet's exports (:func:`~ccpp_tui.export.targets.write_fleet_export`): one file a
    robot (``-rN``), one GeoJSON collection, one picture."""
    for fmt, target in asked_exports(args):
        write_fleet_export(
            fmt,
            fleet,
            grid,
            target,
            source=Path(args.map).name,
            frame_id=args.frame_id,
            px_per_cell=args.px_per_cell,
        )
