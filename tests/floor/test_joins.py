"""Edge passes cut to what only they sweep, and driven on the way between two cells."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.route import EDGE, EXCURSION_KINDS, LINK, Excursion
from ccpp_tui.floor.sweep import swept_pixels, touched_pixels
from ccpp_tui.floor.trim import trimmed_passes
from tests.floor.helpers import Room, load_room, planned_route, write_room
from tests.maps.helpers import ros_maps_dir

_EDGE = EXCURSION_KINDS.index(EDGE)
_LINK = EXCURSION_KINDS.index(LINK)
#: A room with two pillars the cells pass on every side.
PILLARS = Room(4.2, 3.0, ((1.2, 1.2, 0.3, 0.3), (2.7, 1.2, 0.3, 0.3)))


def _open_floor() -> Floor:
    """A 2 x 1 m floor of 0.05 m pixels, nothing blocking inside (the border blocks)."""
    return Floor(np.ones((20, 40), dtype=bool), 0.05, (0.0, 0.0, 0.0), 0.15, True)


def _pass_along(floor: Floor, y: float, x0: float, x1: float) -> Excursion:
    """From the cell centre (x0, 0.5) to (x0, y), along to (x1, y), and straight back."""
    along = np.column_stack((np.linspace(x0, x1, 9), np.full(9, y)))
    points = np.concatenate((along, [[x0, 0.5]]))
    kinds = np.full(len(points), _EDGE, dtype=np.uint8)
    kinds[0] = kinds[-1] = _LINK
    return Excursion(0, floor.to_map(points), kinds)


def test_a_pass_over_floor_the_cells_sweep_is_dropped() -> None:
    floor = _open_floor()
    trip = _pass_along(floor, 0.3, 0.3, 1.7)
    others = np.ones(floor.shape, dtype=bool)
    assert trimmed_passes([trip], np.array([[0.3, 0.5]]), others, floor, 0.3, 0.3) == []


def test_a_pass_keeps_only_the_stretch_that_sweeps_floor_of_its_own() -> None:
    floor = _open_floor()
    trip = _pass_along(floor, 0.3, 0.3, 1.7)
    home = np.array([[0.3, 0.5]])
    own = swept_pixels(floor, np.array([[0.3, 0.3], [0.9, 0.3]]), 0.15)
    others = ~own  # only the pass's first 0.6 m sweeps floor nothing else sweeps
    (trimmed,) = trimmed_passes([trip], home, others, floor, 0.3, 0.3)
    points = floor.from_map(trimmed.xy)
    assert points[:, 0].max() < 1.2  # the last piece within reach of x = 0.9 m
    length = np.hypot(*np.diff(np.concatenate((home, points)), axis=0).T).sum()
    assert length < 0.2 + 1.4 + 1.42  # shorter than the pass out and back
    swept = swept_pixels(floor, np.concatenate((home, points)), 0.15)
    assert not (own & ~swept).any()


def test_a_pass_round_a_pillar_rides_on_a_cell_move(tmp_path: Path) -> None:
    grid = load_room(write_room(tmp_path, PILLARS), 0.3)
    route = planned_route(grid, 0.3)
    floor = route.frame.floor
    assert floor is not None
    riding = [
        trip for trip in route.excursions if trip.rejoin == trip.after + 1 and _EDGE in trip.kinds
    ]
    assert riding
    for trip in riding:
        # It leaves one cell's centre and ends on the next one's, the move between left out.
        assert np.allclose(trip.xy[-1], route.cell_centre(trip.after + 1))
    points = floor.from_map(route.points())
    assert not touched_pixels(floor, points, floor.robot_radius).any()


def test_the_sandbox_path_at_0_3_m_is_at_most_0_85_times_the_polygon_planners() -> None:
    """113 m for the polygon planner; the floor swept stays at the ceiling, 98.44%."""
    grid = load_room(ros_maps_dir() / "tb3_sandbox.yaml", 0.3)
    route = planned_route(grid, 0.3)
    assert route.length() <= 0.85 * 113
    covered = route.floor_covered()
    assert covered is not None and covered >= 0.9844
    floor = route.frame.floor
    assert floor is not None
    assert not touched_pixels(floor, floor.from_map(route.points()), floor.robot_radius).any()
