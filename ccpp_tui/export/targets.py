"""Every export of a plan in one table: its option, its file-name ending, its writer, one check.

``ccpp-tui plan`` takes each export as an option (``--csv FILE``), the app's
export dialog and Monitor mode's "export the rest" by the file's name
(``room.waypoints.csv``); both look the format up in :data:`FORMATS`, check the
target with :func:`check_target` and write it with :func:`write_export`, so a
format, its name and the guard that keeps an export off the map being read are
each written once.  ``ccpp-tui compare --csv`` checks its table's file the same way.

=================  ===================  =========================================
option             name ends with       writes
=================  ===================  =========================================
``--csv``          ``.csv``             the paper's CSV (:mod:`.plan_csv`)
``--arduino-header`` ``.h``             the Arduino header (:mod:`.arduino`)
``--waypoints``    ``.waypoints.csv``   metric waypoints (:mod:`.metres`)
``--ros-path``     ``.yaml``, ``.yml``  a ``nav_msgs/Path`` (:mod:`.metres`)
``--geojson``      ``.geojson``         GeoJSON (:mod:`.metres`)
``--png``          ``.png``             a picture (:mod:`.picture`)
=================  ===================  =========================================

Every file is written atomically (:func:`ccpp_tui.files.write_atomic`).

A fleet's exports (:func:`write_fleet_export`) are one file a robot for
:data:`PER_ROBOT_EXPORTS` (``room-r1.csv``, ..., :func:`robot_file`), one
GeoJSON collection and one picture.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

from ccpp_tui.errors import InputError, quoted
from ccpp_tui.export import arduino, metres, picture, plan_csv
from ccpp_tui.files import STDOUT_NAMES, check_output, check_writable, same_file, writing
from ccpp_tui.fleet.plan import FleetPlan
from ccpp_tui.floor.route import Route
from ccpp_tui.maps.grid import Grid, MapFrame
from ccpp_tui.planner import Plan, RobotModel


@dataclass(frozen=True)
class PlanExport:
    """What an export writes: the plan over its map, for a robot, with the options that shape it.

    ``source`` names the map in headers and pictures; ``frame_id`` is the frame
    of the ROS path and GeoJSON; ``px_per_cell`` the picture's scale (``None``:
    from the map's size); ``edges``: whether the metric path of a map imported
    from an image takes edge passes (``--no-edges`` says no).
    """

    plan: Plan
    grid: Grid
    robot: RobotModel
    source: str
    frame_id: str = "map"
    px_per_cell: int | None = None
    edges: bool = True

    @cached_property
    def route(self) -> Route:
        """The metric path the formats in metres write, made once for all of them."""
        return metres.route_of(self.plan, self.grid, self.robot.cell_size, self.edges)


#: A writer: writes ``export`` to the target and returns a note for the user, or ``None``.
Writer = Callable[[PlanExport, str], "str | None"]


@dataclass(frozen=True)
class ExportFormat:
    """One export: how the command line asks for it, which names choose it, how it is written."""

    #: the option's name as argparse keeps it (``arduino_header``)
    name: str
    #: file-name endings that choose it by name, checked longest first over the whole table
    endings: tuple[str, ...]
    #: what it writes, as messages say it ("the paper's CSV")
    kind: str
    help: str
    metavar: str
    write: Writer

    @property
    def option(self) -> str:
        return f"--{self.name.replace('_', '-')}"


def _write_csv(export: PlanExport, target: str) -> None:
    plan_csv.write_plan_csv(export.plan, export.grid, target, export.robot.cell_size)
    return None


def _write_header(export: PlanExport, target: str) -> None:
    # A path too big for the flash is PathTooLarge, an InputError that names the target.
    arduino.write_arduino_header(export.plan, target, export.source, export.robot)
    return None


def _frame(export: PlanExport) -> MapFrame:
    return metres.frame_of(export.grid, export.robot.cell_size)


def _write_waypoints(export: PlanExport, target: str) -> None:
    route = export.route
    metres.write_waypoints_csv(export.plan, _frame(export), target, route.excursions)
    return None


def _write_ros_path(export: PlanExport, target: str) -> str | None:
    excursions = export.route.excursions
    size = metres.write_ros_path(export.plan, _frame(export), target, export.frame_id, excursions)
    if size <= metres.ARGUMENT_LIMIT:
        return None
    return (
        f"{target} has {size:,} bytes, more than the {metres.ARGUMENT_LIMIT:,} Linux passes"
        ' as one argument, so `ros2 topic pub ... "$(cat FILE)"` cannot take it: publish it'
        " with `ros2 topic pub --once /plan nav_msgs/msg/Path --yaml-file FILE`"
    )


def _write_geojson(export: PlanExport, target: str) -> None:
    excursions = export.route.excursions
    metres.write_geojson(export.plan, _frame(export), target, export.frame_id, excursions)
    return None


def _write_png(export: PlanExport, target: str) -> None:
    picture.write_plan_png(
        export.plan,
        export.grid,
        target,
        title=export.source,
        px_per_cell=export.px_per_cell,
        frame=export.grid.frame,
        route=export.route if export.grid.frame is not None else None,
    )
    return None


FORMATS: tuple[ExportFormat, ...] = (
    ExportFormat(
        "csv",
        (".csv",),
        "the paper's CSV",
        "also write the paper's CSV: boundary, obstacle cells, path (step,x,y,kind);"
        " - for standard output",
        "FILE",
        _write_csv,
    ),
    ExportFormat(
        "arduino_header",
        (".h",),
        "an Arduino header",
        "also write the path as a C header (arrays in flash) for the follower sketch;"
        " - for standard output",
        "FILE",
        _write_header,
    ),
    ExportFormat(
        "waypoints",
        (".waypoints.csv",),
        "metric waypoints",
        "write the path as x,y,yaw,kind rows in metres and radians, one per cell",
        "FILE.csv",
        _write_waypoints,
    ),
    ExportFormat(
        "ros_path",
        (".yaml", ".yml"),
        "a nav_msgs/Path",
        "write the path as a nav_msgs/Path message in YAML (for ros2 topic pub)",
        "FILE.yaml",
        _write_ros_path,
    ),
    ExportFormat(
        "geojson",
        (".geojson",),
        "GeoJSON",
        "write the path and the covered cells' outline as GeoJSON in map-frame metres",
        "FILE.geojson",
        _write_geojson,
    ),
    ExportFormat(
        "png", (".png",), "a picture", "draw the plan as a PNG picture", "FILE.png", _write_png
    ),
)

#: Endings, longest first, so ``room.waypoints.csv`` is waypoints and not the paper's CSV.
_BY_ENDING = sorted(
    ((ending, fmt) for fmt in FORMATS for ending in fmt.endings), key=lambda item: -len(item[0])
)
NAMES_EXPECTED = "a name ending in .csv, .waypoints.csv, .h, .yaml, .geojson or .png"
#: For export dialogs: which ending writes what.
NAMES_NOTE = ".csv .waypoints.csv .yaml .geojson .png .h"


def format_for_name(path: Path) -> ExportFormat:
    """The export ``path``'s name asks for; ``ValueError`` for a name no export has."""
    name = path.name.lower()
    for ending, fmt in _BY_ENDING:
        if name.endswith(ending) and len(name) > len(ending):
            return fmt
    raise ValueError(f"expected {NAMES_EXPECTED}, got {path.name!r}")


def check_target(target: str, asked_by: str, inputs: Iterable[Path] = ()) -> None:
    """Refuse a target no export can be written to, before anything is planned or written.

    An empty name, a folder name (``new/``), a folder or a FIFO
    (:func:`~ccpp_tui.files.check_output`), or one of ``inputs``: the map
    being read and the files it was made from (``--csv MAP`` would destroy the
    input).  ``asked_by`` names who asked for it (an option, a dialog) in the
    :class:`InputError`.
    """
    check_output(target, asked_by)
    if target in STDOUT_NAMES:
        return
    path = Path(target)
    for source in inputs:
        if same_file(path, source):
            raise InputError(
                asked_by,
                f"{quoted(target)}, the map being planned ({source})",
                "a file other than the map read",
            )


def check_targets(
    targets: Sequence[tuple[str, str]], inputs: Sequence[Path], *, json_on_stdout: bool = False
) -> None:
    """:func:`check_target` each ``(asked_by, target)``, and refuse two exports onto one file.

    Several exports to the null device, or another character device, are
    fine; one on standard output beside ``--json`` (``json_on_stdout``) is not.
    Each is tried for writing (:func:`~ccpp_tui.files.check_writable`), so a
    read-only file system is found before a long plan, not after it.
    """
    seen: dict[Path, str] = {}
    for asked_by, target in targets:
        check_target(target, asked_by, inputs)
        check_writable(target, asked_by)
        if target in STDOUT_NAMES:
            key = Path("/dev/stdout")
        elif Path(target).is_char_device():
            continue
        else:
            key = Path(target).resolve()
        if key in seen:
            raise InputError(asked_by, f"the same file as {seen[key]}", "one export a file")
        seen[key] = asked_by
    if json_on_stdout and any(target in STDOUT_NAMES for _, target in targets):
        raise InputError(
            "--json", "an export on standard output too", "one of them on standard output"
        )


def write_export(
    fmt: ExportFormat, export: PlanExport, target: str | os.PathLike[str]
) -> str | None:
    """Write ``export`` to ``target`` as ``fmt``; a note for the user, or ``None``.

    Raises :class:`InputError` for a plan the format cannot hold (a path too big
    for the Mega's flash) and ``OSError`` when the file cannot be written.
    """
    return fmt.write(export, os.fspath(target))


#: the exports written once a robot for a fleet (``-r1``, ``-r2``, ... before the extension);
#: a fleet's GeoJSON is one collection and its picture one picture
PER_ROBOT_EXPORTS = ("csv", "arduino_header", "waypoints", "ros_path")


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


def fleet_files(fmt: ExportFormat, target: str, robots: int) -> list[str]:
    """The files an export to ``target`` writes for a fleet of ``robots``: one, or one a robot."""
    if robots == 1 or fmt.name not in PER_ROBOT_EXPORTS:
        return [target]
    return [robot_file(target, number, fmt) for number in range(1, robots + 1)]


def write_fleet_export(
    fmt: ExportFormat,
    fleet: FleetPlan,
    grid: Grid,
    target: str,
    *,
    source: str,
    frame_id: str = "map",
    px_per_cell: int | None = None,
) -> list[str]:
    """Write a fleet's export to ``target`` as ``fmt``; the files written (:func:`fleet_files`).

    A robot's files are its cell path (a fleet's metric paths have no edge
    passes).  Each file's ``OSError`` is an :class:`InputError` naming it.
    """
    files = fleet_files(fmt, target, len(fleet.robots))
    frame = metres.frame_of(grid, fleet.robot.cell_size)
    if fmt.name == "geojson":
        with writing(target):
            metres.write_fleet_geojson(fleet, frame, target, frame_id)
    elif fmt.name == "png":
        with writing(target):
            picture.write_fleet_png(
                fleet,
                grid,
                target,
                title=source,
                px_per_cell=px_per_cell,
                frame=frame if grid.frame is not None else None,
            )
    else:
        for each, name in zip(fleet.robots, files, strict=True):
            export = PlanExport(
                each.plan, grid, fleet.robot, source=source, frame_id=frame_id, edges=False
            )
            with writing(name):
                write_export(fmt, export, name)
    return files
