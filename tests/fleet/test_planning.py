"""The fleet planner on random maps and robot counts, and one robot's plan unchanged."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ccpp_tui.fleet import choose_starts, plan_fleet, reachable
from ccpp_tui.maps import load_map
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import RobotModel
from ccpp_tui.planner.registry import plan_with
from tests.fleet.helpers import check_fleet_plan
from tests.helpers import MAPS_DIR
from tests.strategies import grids

# Fast planners for the properties; the default (drive) once on a bundled map below.
PLANNERS = ["ccost", "boustrophedon", "wavefront"]

ROBOTS = [
    RobotModel(),
    RobotModel(cell_size=0.3, speed=0.7, turn_seconds=0.0),
    RobotModel(cell_size=0.1, speed=0.1, turn_seconds=2.5),
]


@st.composite
def fleets(draw: st.DrawFn, max_side: int = 12) -> tuple[Grid, list[Cell]]:
    """A random map and 2 to 6 distinct starts in one component (some drawn, the rest chosen)."""
    grid = draw(grids(max_side))
    first = draw(st.sampled_from(list(grid.free_cells())))
    cells = np.argwhere(reachable(grid, first))
    count = draw(st.integers(1, min(6, len(cells))))
    drawn = draw(st.integers(1, count))
    picks = draw(
        st.lists(st.integers(0, len(cells) - 1), min_size=drawn, max_size=drawn, unique=True)
    )
    given = [(int(cells[i][1]), int(cells[i][0])) for i in picks]
    return grid, choose_starts(grid, given[0], count, given)


@given(fleets(), st.sampled_from(PLANNERS), st.sampled_from(ROBOTS))
def test_fleet_plans_keep_every_promise(
    case: tuple[Grid, list[Cell]], planner: str, robot: RobotModel
) -> None:
    grid, starts = case
    fleet = plan_fleet(grid, starts, planner, robot=robot)
    check_fleet_plan(grid, starts, fleet)
    assert fleet.makespan_seconds >= fleet.lower_bound_seconds


@settings(max_examples=25)
@given(fleets(max_side=30), st.sampled_from(PLANNERS))
def test_fleet_plans_on_larger_maps(case: tuple[Grid, list[Cell]], planner: str) -> None:
    grid, starts = case
    check_fleet_plan(grid, starts, plan_fleet(grid, starts, planner))


@pytest.mark.parametrize("count", [2, 4, 8])
def test_the_drive_planner_fleet_on_the_room(count: int) -> None:
    grid = load_map(MAPS_DIR / "room.txt")
    assert grid.effective_start is not None
    starts = choose_starts(grid, grid.effective_start, count)
    fleet = plan_fleet(grid, starts)
    check_fleet_plan(grid, starts, fleet)
    assert fleet.planner == "drive"


@pytest.mark.parametrize("name", ["paper-fig11.txt", "room.txt", "circle.txt"])
@pytest.mark.parametrize("planner", ["ccost", "drive"])
def test_one_robot_is_the_planner_s_plan_unchanged(name: str, planner: str) -> None:
    grid = load_map(MAPS_DIR / name)
    start = grid.effective_start
    assert start is not None
    fleet = plan_fleet(grid, [start], planner)
    alone = plan_with(planner, grid, start)
    (robot,) = fleet.robots
    assert robot.waits == ()
    assert np.array_equal(robot.plan.xy, alone.xy) and robot.plan.codes == alone.codes
    # The JSON is the plan's, as ccpp-tui plan printed it before fleets (planning time apart).
    text = "".join(fleet.json_text())
    same = robot.plan.stats.seconds
    assert text == "".join(alone.json_text()).replace(
        f'"seconds":{alone.stats.seconds!r}', f'"seconds":{same!r}'
    )


def test_figure_11_is_unchanged_for_one_robot() -> None:
    grid = load_map(MAPS_DIR / "paper-fig11.txt")
    fleet = plan_fleet(grid, [(0, 0)], "ccost")
    path = fleet.robots[0].plan.path
    # The paper's Figure 11: the first 16 moves up and down the columns.
    assert path[:6] == [(0, 0), (0, 1), (0, 2), (0, 3), (0, 4), (1, 4)]
    assert fleet.robots[0].plan.stats.moves == 22


def test_starts_the_map_cannot_hold_are_refused() -> None:
    grid = Grid.from_rows(["..#..", "..#.."])
    with pytest.raises(ValueError, match="not reachable"):
        plan_fleet(grid, [(0, 0), (4, 0)], "ccost")
    with pytest.raises(ValueError, match="one cell"):
        plan_fleet(grid, [(0, 0), (0, 0)], "ccost")
    with pytest.raises(ValueError, match="not a free cell"):
        plan_fleet(grid, [(0, 0), (2, 0)], "ccost")


def test_a_cancelled_fleet_stops_at_the_next_look_and_an_uncancelled_one_plans_as_ever() -> None:
    from ccpp_tui.bench.suite import random_obstacles
    from ccpp_tui.fleet import FleetCancelled

    grid = random_obstacles(120, 120, 0.1, 3)
    starts = choose_starts(grid, (0, 0), 4)
    looks: list[int] = []

    def cancelled() -> bool:
        looks.append(1)
        return len(looks) >= 3

    with pytest.raises(FleetCancelled):
        plan_fleet(grid, starts, "ccost", cancelled=cancelled)
    assert len(looks) == 3  # it stopped at the look that said so
    planned = plan_fleet(grid, starts, "ccost", cancelled=lambda: False)
    assert planned.to_json()["robots"] == plan_fleet(grid, starts, "ccost").to_json()["robots"]
