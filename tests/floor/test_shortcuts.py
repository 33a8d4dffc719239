"""Backtracks driven as straight lines where they keep the robot radius."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ccpp_tui.floor.route import EDGE, EXCURSION_KINDS, Route
from ccpp_tui.floor.sweep import floor_covered
from tests.floor.helpers import FURNISHED, load_room, planned_route, write_room


@pytest.mark.parametrize("degrees", [0, 30])
def test_a_backtrack_is_driven_straight_where_a_line_keeps_the_radius(
    tmp_path: Path, degrees: int
) -> None:
    grid = load_room(write_room(tmp_path, FURNISHED.turned(degrees)), 0.3)
    route = planned_route(grid, 0.3)
    floor = route.frame.floor
    assert floor is not None
    edge = EXCURSION_KINDS.index(EDGE)
    # A pass driven on the way between two cells rejoins too, but sweeps along the edge.
    shortcuts = [
        trip for trip in route.excursions if trip.rejoin is not None and edge not in trip.kinds
    ]
    assert shortcuts
    codes = np.frombuffer(route.plan.codes, dtype=np.uint8)
    for trip in shortcuts:
        # Over covered cells only: every position it skips is a backtrack's.
        assert np.all(codes[trip.after + 1 : trip.resumes + 1] >= 2)
    # The same route driving every backtrack cell by cell is longer, and sweeps no more.
    stepwise = Route(
        route.plan, route.frame, [trip for trip in route.excursions if trip not in shortcuts]
    )
    assert route.length() < stepwise.length()
    covered = floor_covered(floor, floor.from_map(route.points()), 0.3)
    assert covered >= floor_covered(floor, floor.from_map(stepwise.points()), 0.3) - 1e-3
