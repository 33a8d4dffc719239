"""Edge passes on generated rooms: clear of every blocked pixel, and the floor they sweep."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.route import EDGE, EXCURSION_KINDS, LINK, POCKET, Route
from ccpp_tui.floor.sweep import floor_covered
from tests.floor.helpers import (
    FREE_GREY,
    FURNISHED,
    OCCUPIED_GREY,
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
from tests.maps.helpers import write_map_yaml, write_pgm


def route_through(room: Room, cell_size: float) -> tuple[Route, Floor]:
    """The room written as a ROS map, imported, planned and given its edge passes."""
    with tempfile.TemporaryDirectory() as folder:
        grid = load_room(write_room(Path(folder), room), cell_size)
    route = planned_route(grid, cell_size)
    assert route.frame.floor is not None
    return route, route.frame.floor


@settings(max_examples=15)
@given(rooms(), st.sampled_from([0.3, 0.5]))
def test_the_metric_path_never_comes_within_the_robot_radius_of_a_blocked_pixel(
    room: Room, cell_size: float
) -> None:
    route, floor = route_through(room, cell_size)
    line = path_line(floor.from_map(route.points()))
    assert shapely.distance(blocked_shape(floor), line) >= floor.robot_radius - 1e-9


@settings(max_examples=15)
@given(rooms(), st.sampled_from([0.3, 0.5]))
def test_floor_covered_is_the_share_of_pixels_within_half_the_tool_of_the_path(
    room: Room, cell_size: float
) -> None:
    route, floor = route_through(room, cell_size)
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
        kinds = {EXCURSION_KINDS[code] for code in excursion.kinds.tolist()}
        if excursion.rejoin is None:
            assert kinds <= {LINK, EDGE, POCKET} and (EDGE in kinds or POCKET in kinds)
        elif EDGE in kinds:  # a pass driven on the way to the next cell
            assert kinds == {LINK, EDGE} and excursion.rejoin > excursion.after
        else:  # a backtrack's straight shortcut, on to a later cell
            assert kinds == {LINK} and excursion.rejoin > excursion.after + 1
        # Back on the cell it left (or a shortcut's), the path goes on from there as planned.
        assert np.allclose(excursion.xy[-1], route.cell_centre(excursion.resumes))
        steps = np.hypot(*np.diff(excursion.xy, axis=0).T)
        assert steps.max() <= 0.3 + 1e-9 or len(excursion.xy) < 3


def test_a_pocket_behind_a_door_too_narrow_for_cell_moves_is_planned_and_reached(
    tmp_path: Path,
) -> None:
    """Two rooms joined by a door 0.45 m wide, where no 0.3 m cell centre keeps the robot
    radius (the grid's centres fall at 1.35 and 1.65 m, the door's clear ones from 1.45 to
    1.6 m): the robot fits, the cells' moves do not."""
    grey = np.full((48, 60), FREE_GREY, dtype=np.uint8)
    grey[:6] = grey[-6:] = grey[:, :6] = grey[:, -6:] = OCCUPIED_GREY  # walls 0.3 m thick
    grey[22:26] = OCCUPIED_GREY  # the wall between the rooms, 0.2 m thick
    grey[22:26, 26:35] = FREE_GREY  # its door, 1.3 to 1.75 m from the left
    write_pgm(tmp_path / "two.pgm", grey)
    path = write_map_yaml(tmp_path, "two.pgm", name="two.yaml", resolution=RESOLUTION)
    grid = load_room(path, 0.3)
    cells = planned_route(grid, 0.3, edges=False)
    assert cells.plan.stats.unreachable >= 5  # the far room
    route = planned_route(grid, 0.3)
    floor = route.frame.floor
    assert floor is not None
    kinds = {EXCURSION_KINDS[code] for e in route.excursions for code in e.kinds.tolist()}
    assert POCKET in kinds
    points = floor.from_map(route.points())
    assert (
        floor_covered(floor, points, 0.3)
        > 0.97
        > 0.7
        > floor_covered(floor, floor.from_map(cells.points()), 0.3)
    )
    assert shapely.distance(blocked_shape(floor), path_line(points)) >= 0.15 - 1e-9
