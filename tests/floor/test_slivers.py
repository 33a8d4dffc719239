"""Spurs to the last slivers: the route sweeps all the floor a round tool can reach."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st

from ccpp_tui.floor.sweep import floor_covered, swept_pixels
from tests.floor.helpers import (
    Room,
    blocked_shape,
    load_room,
    path_line,
    planned_route,
    reachable_pixels,
    rooms,
    write_room,
)

#: Metres beyond the robot radius the reference robot keeps: the route's centre region is
#: eroded a little more than the radius (:func:`~ccpp_tui.floor.region.beyond_radius`), so
#: floor that a robot reaches only by touching two walls at once (a gap exactly its width)
#: is out of its reach.
KEEP = 0.003
#: Pixels a route may leave of those such a tool reaches from its start, and the share of
#: them on top: a spur is a straight drive from a cell's centre, so a sliver that only a bent
#: drive round an obstacle's corner reaches is left (4 pixels, 0.01 m², behind a 12.5 cm
#: shelf in a room turned 43 degrees: the example below).
MARGIN_PIXELS = 2
MARGIN_SHARE = 0.0025
SHELF_ROOM = Room(
    2.5, 2.0, ((0.0, 1.0, 0.75, 0.5), (0.0, 0.0, 0.5, 0.5), (1.25, 1.1875, 0.75, 0.125)), 0.7505
)


def missed_of_reachable(room: Room, cell_size: float) -> tuple[int, int, float]:
    """The reachable pixels the room's route leaves, how many are reachable, and the share of
    the floor it sweeps."""
    with tempfile.TemporaryDirectory() as folder:
        grid = load_room(write_room(Path(folder), room), cell_size)
    route = planned_route(grid, cell_size)
    floor = route.frame.floor
    assert floor is not None
    points = floor.from_map(route.points())
    assert shapely.distance(blocked_shape(floor), path_line(points)) >= floor.robot_radius - 1e-9
    swept = swept_pixels(floor, points, cell_size / 2)
    reachable = reachable_pixels(floor, points[0], KEEP)
    missed = reachable & ~swept
    covered = floor_covered(floor, points, cell_size)
    return int(np.count_nonzero(missed)), int(np.count_nonzero(reachable)), covered


@settings(max_examples=12, deadline=None)
@given(rooms(), st.sampled_from([0.3, 0.5]))
@example(
    Room(
        2.5, 2.0, ((0.0, 1.0, 0.75, 0.5), (0.0, 0.0, 0.5, 0.5), (1.25, 1.1875, 0.75, 0.125)), 0.7505
    ),
    0.3,
)
def test_the_route_sweeps_every_pixel_a_round_tool_reaches_from_its_start(
    room: Room, cell_size: float
) -> None:
    missed, reachable, _ = missed_of_reachable(room, cell_size)
    assert missed <= MARGIN_PIXELS + MARGIN_SHARE * reachable


def test_the_outer_corner_of_a_turn_is_swept() -> None:
    """A bare room 2.4 x 1.5 m at 0.3 m cells: where the path turns, a square cell's outer
    corner lies outside the tool's disc round its centre, and no pass along a wall reaches
    it; a spur towards it does."""
    missed, _, covered = missed_of_reachable(Room(2.4, 1.5, ((1.05, 0.6, 0.3, 0.3),)), 0.3)
    assert missed == 0
    assert covered > 0.99
