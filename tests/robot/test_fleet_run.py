"""A fleet's live run in process: the hold rule, a shared obstacle, a failed robot's hand-over.

Each robot is the simulated streaming robot (the sketch's behaviour, line for
line) and the host is the fleet's coordinator with a feeder a robot, stepped
on one virtual clock (:class:`~tests.robot.helpers.FleetLoop`).  Every run
checks that no two robots ever stood on one cell or swapped cells.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from ccpp_tui.fleet import FleetPlan, RobotPlan, choose_starts, divide, plan_fleet
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner.registry import plan_with
from ccpp_tui.robot.fleet_run import RobotState
from tests.fleet.helpers import component
from tests.helpers import MAPS_DIR
from tests.robot.helpers import FleetLoop, reachable
from tests.strategies import grids

ROOM = MAPS_DIR / "room.txt"
HIDDEN = [(5, 3), (10, 6)]


def room_fleet(count: int = 3) -> tuple[Grid, FleetPlan]:
    grid = load_map(ROOM)
    start = grid.effective_start
    assert start is not None
    return grid, plan_fleet(grid, choose_starts(grid, start, count))


def finished(loop: FleetLoop) -> bool:
    """The fleet is done and every robot still there has heard its DONE answered."""
    return loop.fleet.done and all(
        sim.finished
        for number, sim in enumerate(loop.robots, start=1)
        if number not in loop.cut_off
    )


def covered_cells(loop: FleetLoop) -> set[Cell]:
    ys, xs = np.nonzero(loop.fleet.covered_by)
    return set(zip(xs.tolist(), ys.tolist(), strict=True))


def test_three_robots_cover_the_room_round_two_hidden_obstacles_never_meeting() -> None:
    grid, plan = room_fleet()
    loop = FleetLoop(grid, plan, HIDDEN)
    loop.run(lambda: finished(loop))
    summary = loop.fleet.summary()
    expected = reachable(grid, plan.robots[0].start, HIDDEN)
    assert summary["done"] and summary["covered"] == summary["reachable"] == len(expected)
    assert covered_cells(loop) == expected
    # Who covered what adds up, and every cell is counted once.
    assert sum(robot["covered"] for robot in summary["robots"]) == len(expected)
    assert all(robot["state"] == "done" for robot in summary["robots"])
    assert sorted(tuple(found["cell"]) for found in summary["obstacles"]) == HIDDEN
    # Each robot's covered cells are cells it stood on: its start or its trail.
    for number, (sim, robot) in enumerate(zip(loop.robots, plan.robots, strict=True), start=1):
        ys, xs = np.nonzero(loop.fleet.covered_by == number)
        mine = set(zip(xs.tolist(), ys.tolist(), strict=True))
        assert mine <= {robot.start, *sim.trail}
    assert loop.clashes() == []


def test_robots_done_and_answered_stay_done_when_they_go_quiet_or_their_links_end() -> None:
    grid, plan = room_fleet(2)
    loop = FleetLoop(grid, plan)
    loop.run(lambda: finished(loop))
    # Answered, they say nothing more; the simulators then close their ports.
    end = loop.t + 2 * loop.fleet.robot_timeout
    loop.run(lambda: loop.t > end)
    loop.cut(1)
    loop.step()
    summary = loop.fleet.summary()
    assert [robot["state"] for robot in summary["robots"]] == ["done", "done"]
    assert loop.fleet.take_notes() == []


def test_an_obstacle_one_robot_finds_replans_the_others_whose_route_crosses_it() -> None:
    grid, plan = room_fleet()
    paths = [list(robot.plan.path) for robot in plan.robots]
    # A cell one robot drives onto early and another only late, both by plan.
    finder, crosser, cell = next(
        (a, b, c)
        for a, first in enumerate(paths)
        for b, later in enumerate(paths)
        if a != b
        for i, c in enumerate(later)
        if c in first[1:] and first.index(c) + 40 < i
    )
    loop = FleetLoop(grid, plan, [cell])
    loop.run(lambda: finished(loop))
    assert loop.robots[finder].found == [cell]
    # The other robot never drove into it: it was told, and went round.
    assert cell not in loop.robots[crosser].found and cell not in loop.robots[crosser].trail
    assert loop.fleet.robot(crosser + 1).feeder.status.replans >= 1
    summary = loop.fleet.summary()
    assert summary["obstacles"] == [{"cell": list(cell), "robot": finder + 1}]
    assert summary["done"]
    assert loop.clashes() == []


def test_a_robot_lost_a_third_of_the_way_hands_its_cells_to_the_others() -> None:
    grid, plan = room_fleet()
    loop = FleetLoop(grid, plan, HIDDEN)
    reach = len(reachable(grid, plan.robots[0].start, HIDDEN))
    loop.run(lambda: loop.fleet.summary()["covered"] >= reach // 3)
    before = loop.fleet.summary()["robots"][1]["covered"]
    loop.cut(2)
    loop.run(lambda: finished(loop))
    summary = loop.fleet.summary()
    robots = summary["robots"]
    assert summary["done"] and summary["covered"] == reach
    assert robots[1]["state"] == "handed over" and robots[1]["covered"] == before
    assert robots[0]["state"] == robots[2]["state"] == "done"
    assert robots[0]["covered"] + robots[2]["covered"] == reach - before
    assert summary["hand_overs"] == 1
    assert loop.clashes() == []


def test_a_robot_that_comes_back_is_given_a_share_again() -> None:
    grid, plan = room_fleet()
    loop = FleetLoop(grid, plan, HIDDEN)
    reach = len(reachable(grid, plan.robots[0].start, HIDDEN))
    loop.run(lambda: loop.fleet.summary()["covered"] >= reach // 4)
    loop.cut(2)
    loop.run(lambda: loop.fleet.summary()["covered"] >= reach // 2)
    gone = loop.fleet.summary()["robots"][1]
    assert gone["state"] == "handed over"
    loop.restore(2)
    loop.run(lambda: finished(loop))
    summary = loop.fleet.summary()
    back = summary["robots"][1]
    assert summary["done"] and summary["covered"] == reach
    assert back["state"] == "done" and back["covered"] > gone["covered"]
    assert loop.fleet.robot(2).state is RobotState.DONE
    assert loop.clashes() == []


@pytest.mark.parametrize("count", [2, 4])
def test_robots_in_a_corridor_map_pass_each_other(count: int) -> None:
    """Rooms joined by one-cell doors: robots crossing others' ground are held, never stuck."""
    rows = [
        "#############",
        "#.....#.....#",
        "#.....#.....#",
        "#...........#",
        "#.....#.....#",
        "###.#####.###",
        "#.....#.....#",
        "#...........#",
        "#.....#.....#",
        "#############",
    ]
    blocked = np.array([[ch == "#" for ch in row] for row in reversed(rows)])
    grid = Grid(blocked)
    starts = choose_starts(grid, (1, 1), count)
    plan = plan_fleet(grid, starts)
    loop = FleetLoop(grid, plan, [])
    loop.run(lambda: finished(loop))
    assert loop.fleet.summary()["covered"] == int(np.count_nonzero(~blocked))
    assert loop.clashes() == []


def test_robots_sent_over_each_others_ground_are_held_apart() -> None:
    """Each robot's route sweeps the whole map, head-on into the other's: held, never meeting."""
    grid = Grid(np.zeros((6, 8), dtype=bool))
    starts = [(0, 0), (7, 5), (0, 5)]
    robots = tuple(
        RobotPlan(number, plan_with("drive", grid, start), (), 16)
        for number, start in enumerate(starts, start=1)
    )
    territories = divide(grid, starts) + 1
    plan = dataclasses.replace(plan_fleet(grid, starts), robots=robots, territories=territories)
    loop = FleetLoop(grid, plan)
    loop.run(lambda: finished(loop))
    summary = loop.fleet.summary()
    assert summary["done"] and summary["covered"] == 48
    assert sum(robot["waits"] for robot in summary["robots"]) > 0
    assert loop.clashes() == []


@given(grids(max_side=16), st.data())
def test_fleets_on_random_maps_cover_every_reachable_cell_never_meeting(
    grid: Grid, data: st.DataObject
) -> None:
    first = data.draw(st.sampled_from(list(grid.free_cells())))
    reach = component(grid, first)
    assume(len(reach) >= 4)
    count = data.draw(st.integers(2, min(4, len(reach) // 2)))
    plan = plan_fleet(grid, choose_starts(grid, first, count))
    loop = FleetLoop(grid, plan)
    loop.run(lambda: finished(loop), limit=300)
    assert covered_cells(loop) == reach
    assert loop.clashes() == []
