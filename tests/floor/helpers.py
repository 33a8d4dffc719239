"""Generated occupancy maps for the floor tests: rooms with furniture, at any rotation."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from hypothesis import strategies as st

from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.route import Route
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.maps.occupancy import ImportSettings
from ccpp_tui.planner import RobotModel
from ccpp_tui.planner.registry import plan_with
from tests.maps.helpers import write_map_yaml, write_pgm

RESOLUTION = 0.05
FREE_GREY, OCCUPIED_GREY = 254, 0


@dataclass(frozen=True)
class Room:
    """A rectangular room ``width`` x ``height`` metres with box furniture, turned by ``angle``.

    ``furniture`` holds ``(x, y, w, h)`` boxes in the room's own metres from
    its lower-left corner.
    """

    width: float
    height: float
    furniture: tuple[tuple[float, float, float, float], ...]
    angle: float = 0.0

    def turned(self, degrees: float) -> Room:
        return Room(self.width, self.height, self.furniture, math.radians(degrees))

    def free_shape(self) -> shapely.Geometry:
        """The room's free floor as a polygon, turned about its centre and placed in the image."""
        room = shapely.box(0, 0, self.width, self.height)
        for x, y, w, h in self.furniture:
            room = room.difference(shapely.box(x, y, x + w, y + h))
        centre = (self.width / 2, self.height / 2)
        turned = shapely.affinity.rotate(room, self.angle, origin=centre, use_radians=True)
        # A wall of a few pixels round the room, whatever the turn.
        left, bottom, _, _ = turned.bounds
        return shapely.affinity.translate(turned, 0.3 - left, 0.3 - bottom)

    def grey(self) -> np.ndarray:
        """The image, top row first: free pixels are those whose centre lies in the free floor."""
        shape = self.free_shape()
        _, _, right, top = shape.bounds
        width = math.ceil((right + 0.3) / RESOLUTION)
        height = math.ceil((top + 0.3) / RESOLUTION)
        ys, xs = np.mgrid[0:height, 0:width]
        free = shapely.contains_xy(shape, (xs + 0.5) * RESOLUTION, (ys + 0.5) * RESOLUTION)
        grey = np.where(free, FREE_GREY, OCCUPIED_GREY).astype(np.uint8)
        return grey[::-1]


#: A room with two pieces of furniture, neither on a cell's edge.
FURNISHED = Room(5.0, 3.6, ((1.0, 1.0, 0.8, 0.5), (3.2, 2.2, 0.6, 0.9)))


@st.composite
def rooms(draw: st.DrawFn, turned: bool = True) -> Room:
    """A room of 2 to 6 m a side with up to three pieces of furniture, turned any way."""
    width = draw(st.floats(2.0, 6.0))
    height = draw(st.floats(2.0, 6.0))
    furniture = []
    for _ in range(draw(st.integers(0, 3))):
        w = draw(st.floats(0.1, width / 3))
        h = draw(st.floats(0.1, height / 3))
        x = draw(st.floats(0.0, width - w))
        y = draw(st.floats(0.0, height - h))
        furniture.append((x, y, w, h))
    angle = draw(st.floats(0.0, 90.0)) if turned else 0.0
    return Room(width, height, tuple(furniture)).turned(angle)


def write_room(folder: Path, room: Room, name: str = "room") -> Path:
    """The room as a ROS map YAML and PGM in ``folder``; returns the YAML's path."""
    write_pgm(folder / f"{name}.pgm", room.grey())
    return write_map_yaml(folder, f"{name}.pgm", name=f"{name}.yaml", resolution=RESOLUTION)


def load_room(path: Path, cell_size: float, **placement: object) -> Grid:
    """The room's grid; ``placement`` is ``grid_angle`` and ``grid_offset`` of the import."""
    settings = ImportSettings(cell_size=cell_size, **placement)  # type: ignore[arg-type]
    return load_map(path, settings, warn=lambda _: None)


def planned_route(grid: Grid, cell_size: float, edges: bool = True) -> Route:
    """The drive planner's plan of ``grid`` as a metric route, with or without edge passes."""
    from ccpp_tui.floor.edges import with_edge_passes

    start = grid.effective_start
    assert start is not None and grid.frame is not None and grid.frame.floor is not None
    plan = plan_with("drive", grid, start, "NSEW", RobotModel(cell_size))
    if edges:
        return with_edge_passes(plan, grid.frame, grid.frame.floor)
    return Route(plan, grid.frame)


def blocked_shape(floor: Floor) -> shapely.Geometry:
    """The blocking pixels as squares, and the space round the image when it blocks."""
    ys, xs = np.nonzero(~floor.passable)
    res = floor.resolution
    squares = shapely.box(xs * res, ys * res, (xs + 1) * res, (ys + 1) * res)
    blocked = shapely.union_all(squares)
    if floor.outside_blocks:
        width, height = floor.size
        around = shapely.box(-1, -1, width + 1, height + 1).difference(
            shapely.box(0, 0, width, height)
        )
        blocked = shapely.union(blocked, around)
    return blocked


def path_line(points: np.ndarray) -> shapely.Geometry:
    """The polyline through ``points`` (a point for a path that stays on one spot).

    A pose repeated in place is dropped: GEOS divides by a segment's length.
    """
    moved = np.concatenate(([True], np.any(np.diff(points, axis=0) != 0, axis=1)))
    points = points[moved]
    return shapely.linestrings(points) if len(points) > 1 else shapely.points(points[0])


def reachable_share(floor: Floor, start: np.ndarray | None = None, keep: float = 0.0) -> float:
    """The share of the passable pixels :func:`reachable_pixels` marks."""
    return int(np.count_nonzero(reachable_pixels(floor, start, keep))) / floor.free_pixels


def reachable_pixels(
    floor: Floor, start: np.ndarray | None = None, keep: float = 0.0
) -> np.ndarray:
    """The mask of the passable pixels a tool as wide as twice the robot radius can reach at
    all: those within the radius of a point where the robot's centre keeps the radius (and
    ``keep`` metres more) from every blocking pixel (shapely's exact distances, apart from the
    code under test); with a ``start`` (floor metres), only such points the robot can drive to
    from there."""
    radius = floor.robot_radius
    blocked = blocked_shape(floor)
    width, height = floor.size
    centres_area = shapely.box(0, 0, width, height).difference(
        shapely.buffer(blocked, radius + keep, quad_segs=32)
    )
    if start is not None:
        parts = shapely.get_parts(centres_area)
        # The start may lie on a part's boundary (a cell flush with a wall).
        centres_area = parts[np.argmin(shapely.distance(parts, shapely.points(start)))]
    ys, xs = np.nonzero(floor.passable)
    res = floor.resolution
    points = shapely.points((xs + 0.5) * res, (ys + 0.5) * res)
    reached = np.zeros(floor.shape, dtype=bool)
    reached[ys, xs] = shapely.dwithin(centres_area, points, radius + 1e-9)
    return reached
