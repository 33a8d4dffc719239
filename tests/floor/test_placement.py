"""Where the grid lies on an imported map: turned, shifted, or placed to cover the most."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from ccpp_tui.floor.placement import lay
from ccpp_tui.floor.sweep import touched_pixels
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.occupancy import CUT_OFF_SHARE, largest_region
from tests.floor.helpers import (
    Room,
    blocked_shape,
    load_room,
    path_line,
    planned_route,
    rooms,
    write_room,
)
from tests.maps.helpers import ros_maps_dir

FURNISHED = Room(5.0, 3.6, ((1.0, 1.0, 0.8, 0.5), (3.2, 2.2, 0.6, 0.9)))


def test_no_placement_options_lay_the_grid_as_before(tmp_path: Path) -> None:
    path = write_room(tmp_path, FURNISHED)
    before = load_room(path, 0.3)
    at_zero = load_room(path, 0.3, grid_angle=0.0, grid_offset=(0.0, 0.0))
    assert before == at_zero and before.frame == at_zero.frame
    assert before.frame is not None and before.frame.angle == 0.0


def test_auto_turns_the_grid_with_a_turned_room(tmp_path: Path) -> None:
    path = write_room(tmp_path, FURNISHED.turned(30))
    along_rows = load_room(path, 0.3)
    turned = load_room(path, 0.3, grid_angle=30.0, grid_offset=None)
    automatic = load_room(path, 0.3, grid_angle=None)
    assert automatic.frame is not None and automatic.frame.angle == pytest.approx(30.0)
    assert automatic.frame.yaw == pytest.approx(math.radians(30))
    shares = [g.frame.free_area_covered for g in (along_rows, turned, automatic) if g.frame]
    rows, at_30, auto = (float(share or 0) for share in shares)
    assert rows + 0.02 < auto == at_30


@settings(max_examples=10)
@given(rooms(), st.floats(-90, 90), st.floats(0, 0.29), st.floats(0, 0.29))
def test_a_placed_grid_keeps_the_robot_radius_on_every_move(
    room: Room, degrees: float, x: float, y: float
) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = write_room(Path(folder), room)
        grid = load_room(path, 0.3, grid_angle=degrees, grid_offset=(x, y))
    route = planned_route(grid, 0.3)
    floor = route.frame.floor
    assert floor is not None and route.frame.angle == pytest.approx(degrees)
    points = floor.from_map(route.points())
    assert not touched_pixels(floor, points, floor.robot_radius).any()
    line = path_line(points)
    assert shapely.distance(blocked_shape(floor), line) >= floor.robot_radius - 1e-9


def test_lay_covers_the_whole_image_at_any_angle(tmp_path: Path) -> None:
    grid = load_room(write_room(tmp_path, FURNISHED), 0.3)
    assert grid.frame is not None and grid.frame.floor is not None
    floor = grid.frame.floor
    width, height = floor.size
    corners = np.array([[0, 0], [width, 0], [0, height], [width, height]]) * (1 - 1e-12)
    for degrees in (0, 10, 45, 80, -30):
        placement = lay(floor, 0.3, math.radians(degrees), (0.1, 0.2))
        cells = placement.cells_of(corners)
        assert cells.min() >= 0
        assert (cells[:, 0] < placement.columns).all() and (cells[:, 1] < placement.rows).all()


#: Three compartments joined by 0.6 m gaps along the top wall: a 0.5 m robot fits through, but
#: the default grid's rows of cell centres miss the 0.1 m band of each gap its moves need, so
#: its cells fall apart into three regions; shifted a third of a cell, a row runs through.
COMPARTMENTS = Room(4.6, 1.92, ((1.5, 0.0, 0.1, 1.32), (3.0, 0.0, 0.1, 1.32)))


def _largest_region_share(grid: Grid) -> float:
    free = ~grid.blocked
    return largest_region(free)[1] / int(np.count_nonzero(free))


def test_a_grid_cut_off_by_narrow_passages_is_shifted_by_default(tmp_path: Path) -> None:
    path = write_room(tmp_path, COMPARTMENTS)
    corner = load_room(path, 0.5, shift_cut_off=False)
    assert _largest_region_share(corner) < CUT_OFF_SHARE
    default = load_room(path, 0.5)
    assert default.frame is not None and corner.frame is not None
    assert (default.frame.origin_x, default.frame.origin_y) != (
        corner.frame.origin_x,
        corner.frame.origin_y,
    )
    assert _largest_region_share(default) == 1.0
    swept = planned_route(default, 0.5).floor_covered()
    assert swept is not None and swept >= (planned_route(corner, 0.5).floor_covered() or 0)


def test_the_sandbox_at_half_a_metre_is_swept_to_its_ceiling_by_default() -> None:
    """Its default grid falls apart at the pillars; shifted, the route sweeps 98.4%."""
    path = ros_maps_dir() / "tb3_sandbox.yaml"
    default = load_room(path, 0.5)
    assert _largest_region_share(default) > 0.9
    swept = planned_route(default, 0.5).floor_covered()
    assert swept is not None and swept >= 0.98


def test_a_grid_whose_start_region_holds_most_cells_keeps_its_corner(tmp_path: Path) -> None:
    path = write_room(tmp_path, FURNISHED)
    assert load_room(path, 0.5) == load_room(path, 0.5, shift_cut_off=False)
    assert load_room(path, 0.5).frame == load_room(path, 0.5, shift_cut_off=False).frame
