"""Edge passes on generated rooms: clear of every blocked pixel, and the floor they sweep."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from ccpp_tui.floor.route import EDGE, LINK
from ccpp_tui.floor.sweep import floor_covered
from tests.floor.helpers import (
    RESOLUTION,
    Room,
    blocked_shape,
    load_room,
    path_line,
    planned_route,
    reachable_share,
    rooms,
    write_room,
)

#: A room with two pieces of furniture, neither on a cell's edge.
FURNISHED = Room(5.0, 3.6, ((1.0, 1.0, 0.8, 0.5), (3.2, 2.2, 0.6, 0.9)))


@settings(max_examples=15)
@given(rooms(), st.sampled_from([0.3, 0.5]))
def test_the_metric_path_never_comes_within_the_robot_radius_of_a_blocked_pixel(
    room: Room, cell_size: float
) -> None:
    with tempfile.TemporaryDirectory() as folder:
        grid = load_room(write_room(Path(folder), room), cell_size)
    route = planned_route(grid, cell_size)
    floor = route.frame.floor
    assert floor is not None
    line = path_line(floor.from_map(route.points()))
    assert shapely.distance(blocked_shape(floor), line) >= floor.robot_radius - 1e-9


@settings(max_examples=15)
@given(rooms(), st.sampled_from([0.3, 0.5]))
def test_floor_covered_is_the_share_of_pixels_within_half_the_tool_of_the_path(
    room: Room, cell_size: float
) -> None:
    with tempfile.TemporaryDirectory() as folder:
        grid = load_room(write_room(Path(folder), room), cell_size)
    route = planned_route(grid, cell_size)
    floor = route.frame.floor
    assert floor is not None
    points = floor.from_map(route.points())
    ys, xs = np.nonzero(floor.passable)
    centres = shapely.points((xs + 0.5) * RESOLUTION, (ys + 0.5) * RESOLUTION)
    distance = shapely.distance(path_line(points), centres)
    near_edge = np.abs(distance - cell_size / 2) < 1e-9
    low = np.count_nonzero((distance <= cell_size / 2) & ~near_edge) / len(centres)
    high = np.count_nonzero(distance <= cell_size / 2 + 1e-9) / len(centres)
    assert low <= floor_covered(floor, points, cell_size) <= high


@pytest.mark.parametrize("cell_size", [0.3, 0.5])
def test_a_room_turned_30_degrees_is_covered_as_well_as_square_on(
    tmp_path: Path, cell_size: float
) -> None:
    """Each against the floor a round tool reaches at all: a turned room's walls are pixel
    staircases, whose inner corners no round tool reaches."""
    shares = []
    for degrees in (0, 30):
        grid = load_room(write_room(tmp_path, FURNISHED.turned(degrees), f"r{degrees}"), cell_size)
        route = planned_route(grid, cell_size)
        floor = route.frame.floor
        assert floor is not None
        covered = floor_covered(floor, floor.from_map(route.points()), cell_size)
        shares.append(covered / reachable_share(floor))
    square_on, turned = shares
    assert square_on > 0.99
    assert abs(turned - square_on) <= 0.01


def test_edge_passes_sweep_the_strips_the_cells_leave(tmp_path: Path) -> None:
    grid = load_room(write_room(tmp_path, FURNISHED.turned(30)), 0.3)
    cells = planned_route(grid, 0.3, edges=False)
    route = planned_route(grid, 0.3)
    floor = route.frame.floor
    assert floor is not None
    before = floor_covered(floor, floor.from_map(cells.points()), 0.3)
    after = floor_covered(floor, floor.from_map(route.points()), 0.3)
    assert before < 0.8 < 0.97 < after
    assert route.excursions and not cells.excursions
    for excursion in route.excursions:
        kinds = {("link", "edge")[code] for code in excursion.kinds.tolist()}
        assert kinds <= {LINK, EDGE} and EDGE in kinds
        # Back on the cell it left: the path goes on from there as planned.
        assert np.allclose(excursion.xy[-1], route.cell_centre(excursion.after))
        steps = np.hypot(*np.diff(excursion.xy, axis=0).T)
        assert steps.max() <= 0.3 + 1e-9 or len(excursion.xy) < 3
