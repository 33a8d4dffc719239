"""Edge passes driven on the way between two cells, not out and back from one."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ccpp_tui.export.metres import format_waypoints_csv
from ccpp_tui.floor.route import EDGE, EXCURSION_KINDS, LINK
from ccpp_tui.floor.sweep import touched_pixels
from tests.floor.helpers import Room, load_room, planned_route, write_room
from tests.maps.helpers import ros_maps_dir

_EDGE = EXCURSION_KINDS.index(EDGE)
_LINK = EXCURSION_KINDS.index(LINK)
#: A room with two pillars the cells pass on every side.
PILLARS = Room(4.2, 3.0, ((1.2, 1.2, 0.3, 0.3), (2.7, 1.2, 0.3, 0.3)))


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


def test_the_waypoints_name_each_cell_a_pass_rejoins_on_by_its_move(tmp_path: Path) -> None:
    """A pass driven between two cells ends on the next cell's centre: that pose is the
    cell's (``greedy``), not the pass's link, so every cell pose the plan has is written."""
    grid = load_room(write_room(tmp_path, PILLARS), 0.3)
    route = planned_route(grid, 0.3)
    assert route.frame.floor is not None
    rows = format_waypoints_csv(route.plan, route.frame, route.excursions).splitlines()[1:]
    names = [row.rsplit(",", 1)[1] for row in rows]
    kinds = [kind.value for kind in route.plan.kinds]
    assert names.count("greedy") == kinds.count("greedy")
    assert names.count("start") == 1
