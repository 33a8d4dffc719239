"""One export chosen by the file's name, as the app's export keys write them.

``*.csv`` is the paper's CSV and ``*.waypoints.csv`` the metric waypoints,
``*.h`` the Arduino header, ``*.yaml``/``*.yml`` a ``nav_msgs/Path``,
``*.geojson`` the GeoJSON and ``*.png`` the picture (``docs/occupancy.md``,
"Export formats").  Every file is written atomically.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ccpp_tui.export import arduino, metres, picture, plan_csv
from ccpp_tui.files import same_file
from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import Plan, RobotModel

#: File name endings and what they export, longest ending first.
KINDS = (
    ("waypoints.csv", "metric waypoints"),
    (".csv", "the paper's CSV"),
    (".h", "an Arduino header"),
    (".yaml", "a nav_msgs/Path"),
    (".yml", "a nav_msgs/Path"),
    (".geojson", "GeoJSON"),
    (".png", "a picture"),
)
NAMES_EXPECTED = "a name ending in .csv, .waypoints.csv, .h, .yaml, .geojson or .png"
#: For export dialogs: which ending writes what.
NAMES_NOTE = ".csv .waypoints.csv .yaml .geojson .png .h"


def export_kind(path: Path) -> str:
    """What ``path``'s name exports; ``ValueError`` for a name no export has."""
    name = path.name.lower()
    for ending, kind in KINDS:
        if name.endswith(ending) and len(name) > len(ending):
            return kind
    raise ValueError(f"expected {NAMES_EXPECTED}, got {path.name!r}")


def write_named_export(
    path: Path,
    plan: Plan,
    grid: Grid,
    robot: RobotModel,
    *,
    source: str,
    keep: Sequence[Path] = (),
) -> str:
    """Write the export ``path``'s name asks for; returns what it wrote.

    ``source`` names the map in headers and pictures; ``keep`` are files no
    export may replace (the map being edited, an imported map and its image).
    Raises ``ValueError`` for such a file or a name no export has, and
    ``OSError`` when the file cannot be written.
    """
    kind = export_kind(path)
    for protected in keep:
        if same_file(path, protected):
            raise ValueError(f"{path.name} is the map itself; choose another name")
    frame = metres.frame_of(grid, robot.cell_size)
    if kind == "metric waypoints":
        metres.write_waypoints_csv(plan, frame, path)
    elif kind == "the paper's CSV":
        plan_csv.write_plan_csv(plan, grid, path, robot.cell_size)
    elif kind == "an Arduino header":
        try:
            arduino.write_arduino_header(plan, path, source, robot)
        except arduino.PathTooLarge as error:
            raise ValueError(str(error)) from None
    elif kind == "a nav_msgs/Path":
        metres.write_ros_path(plan, frame, path)
    elif kind == "GeoJSON":
        metres.write_geojson(plan, frame, path)
    else:
        picture.write_plan_png(plan, grid, path, title=source, frame=grid.frame)
    return kind
