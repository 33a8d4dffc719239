"""The floor swept along the metric path of the ROS and ipa maps, against a polygon planner.

For each map of ``../shared/bench-maps/ros`` and each tool width, runs
``ccpp-tui plan MAP --cell-size W --planner drive --waypoints FILE`` in
this process (plus ``GRID_OPTIONS``, say ``--grid-angle auto``), then
measures on the waypoint file as a robot would drive it:

* ``floor``: the share of the map's free pixels (unknown counted as
  blocked) whose centre lies within half the tool width of the path;
* ``length``: the path's metres, and its ratio to the polygon planner's;
* ``touched``: blocked or unknown pixels closer than the robot radius (half
  the tool width) to the path, and whether it keeps that far from the
  image's border;
* ``reachable``: the ceiling, the share of the free pixels within half the
  tool of some point the robot's centre can drive to from the path's start
  while keeping the robot radius from every blocked pixel square (and the
  image's border): shapely's distances, the blocked squares buffered by the
  radius (32 segments a quarter circle, whose chords make the figure a hair
  high), the part of the rest the start is in (a door exactly the robot's
  width, which a robot touching both sides passes, splits it: there the
  figure can be a hair low);
* ``s``: the command's median wall time over ``--runs`` runs.

The polygon planner's figures (the ``coverage-path-planner`` wheel: lanes
at the best of 12 angles and a lap round every boundary) are those measured
for issue 25.  Usage::

    python benchmarks/floor_bench.py [--ros DIR] [--runs 3] [--widths 0.3,0.5] [-- OPTIONS]
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import shapely

from ccpp_tui import cli
from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.sweep import clear_of_border, floor_covered, touched_pixels
from ccpp_tui.maps.load import load_map
from ccpp_tui.maps.occupancy import ImportSettings

ROS_DEFAULT = Path(__file__).resolve().parents[2] / "shared" / "bench-maps" / "ros"
# (beside the repository, as the tests look for it; --ros names another folder)
MAPS = {
    "depot": "depot.yaml",
    "sandbox": "tb3_sandbox.yaml",
    "Freiburg52": "Freiburg52_scan_furnitures.png",
    "lab": "lab_ipa_furnitures.png",
    "office_a": "office_a_furnitures.png",
}
#: The polygon planner's floor share and path length (m) by map and tool width.
POLYGON = {
    ("depot", 0.3): (0.988, 1926.0),
    ("sandbox", 0.3): (0.984, 113.0),
    ("Freiburg52", 0.3): (0.869, 1769.0),
    ("lab", 0.3): (0.934, 1422.0),
    ("depot", 0.5): (0.985, None),
    ("sandbox", 0.5): (0.981, None),
    ("Freiburg52", 0.5): (0.865, None),
    ("lab", 0.5): (0.929, None),
}


def quiet(_: str) -> None:
    """Swallow the import's warnings: the figures are the point here."""


def run_plan(arguments: list[str]) -> float:
    """Run ``ccpp-tui plan`` in this process; its wall time in seconds."""
    began = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        status = cli.main(arguments)
    if status:
        raise SystemExit(f"plan failed ({status}): {' '.join(arguments)}")
    return time.perf_counter() - began


def reachable_share(floor: Floor, start: np.ndarray, half_width: float) -> float:
    """The share of the free pixels a tool ``half_width`` round reaches from ``start``."""
    ys, xs = np.nonzero(~floor.passable)
    res = floor.resolution
    width, height = floor.size
    blocked = shapely.union_all(shapely.box(xs * res, ys * res, (xs + 1) * res, (ys + 1) * res))
    if floor.outside_blocks:
        frame = shapely.box(0, 0, width, height)
        blocked = shapely.union(blocked, shapely.box(-1, -1, width + 1, height + 1) - frame)
    area = shapely.box(0, 0, width, height) - shapely.buffer(
        blocked, floor.robot_radius, quad_segs=32
    )
    parts = shapely.get_parts(area)
    # The start may lie on its part's boundary (a cell flush with a wall).
    part = parts[np.argmin(shapely.distance(parts, shapely.points(start)))]
    ys, xs = np.nonzero(floor.passable)
    points = shapely.points((xs + 0.5) * res, (ys + 0.5) * res)
    return int(np.count_nonzero(shapely.dwithin(part, points, half_width + 1e-9))) / len(xs)


def measure(path: Path, width: float, runs: int, options: list[str]) -> dict[str, object]:
    image = ["--resolution", "0.05"] if path.suffix == ".png" else []
    with tempfile.TemporaryDirectory() as folder:
        waypoints = Path(folder) / "path.csv"
        arguments = [
            "plan", str(path), "--cell-size", str(width), "--planner", "drive",
            *image, "--waypoints", str(waypoints), *options,
        ]  # fmt: skip
        seconds = statistics.median(run_plan(arguments) for _ in range(runs))
        rows = list(csv.DictReader(waypoints.open()))
    xy = np.array([[float(row["x"]), float(row["y"])] for row in rows])
    settings = ImportSettings(cell_size=width, resolution=0.05 if image else None)
    grid = load_map(path, settings, warn=quiet)
    assert grid.frame is not None and grid.frame.floor is not None
    floor = grid.frame.floor
    # The measure counts free pixels only, whatever --unknown says.
    points = floor.from_map(xy)
    return {
        "floor": floor_covered(floor, points, width),
        "length": float(np.hypot(*np.diff(xy, axis=0).T).sum()),
        "touched": int(np.count_nonzero(touched_pixels(floor, points, floor.robot_radius))),
        "border": clear_of_border(floor, points, floor.robot_radius),
        "seconds": seconds,
        "reachable": reachable_share(floor, points[0], width / 2),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ros", type=Path, default=ROS_DEFAULT)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--widths", default="0.3,0.5")
    parser.add_argument("--maps", default=",".join(MAPS))
    parser.add_argument("options", nargs="*", help="more plan options, after --")
    args = parser.parse_args()
    print(f"plan --planner drive {' '.join(args.options)}; median of {args.runs} runs\n")
    print("| map | tool | floor covered (polygon) | reachable | path m (x polygon) | touched | s |")
    print("|---|---|---|---|---|---|---|")
    for width in (float(text) for text in args.widths.split(",")):
        for name in args.maps.split(","):
            result = measure(args.ros / MAPS[name], width, args.runs, args.options)
            polygon_floor, polygon_length = POLYGON.get((name, width), (None, None))
            floor = f"{result['floor']:.2%}"
            if polygon_floor is not None:
                floor += f" ({polygon_floor:.1%})"
            reachable = f"{result['reachable']:.2%}"
            length = f"{result['length']:,.0f}"
            if polygon_length is not None:
                length += f" ({result['length'] / polygon_length:.2f}x)"  # type: ignore[operator]
            touched = f"{result['touched']}{'' if result['border'] else ' + border'}"
            print(f"| {name} | {width:g} m | {floor} | {reachable} | {length} | {touched} |"
                  f" {result['seconds']:.2f} |")  # fmt: skip


if __name__ == "__main__":
    main()
