"""Plan mode's fleet stepped on its clock, without the app: random maps, robots, robot models."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from ccpp_tui.fleet import reachable
from ccpp_tui.maps import load_map
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import RobotModel
from ccpp_tui.ui.fleet_session import FleetSession
from ccpp_tui.ui.planning import PlanKey
from tests.helpers import MAPS_DIR
from tests.strategies import grids

ROBOT_MODELS = [
    RobotModel(),
    RobotModel(cell_size=0.3, speed=0.7, turn_seconds=0.0),
    RobotModel(cell_size=0.1, speed=0.1, turn_seconds=2.5),
]


@st.composite
def fleet_cases(draw: st.DrawFn) -> tuple[Grid, Cell, int]:
    """A random map, robot 1's start and a robots count the start's component has room for."""
    grid = draw(grids(10))
    start = draw(st.sampled_from(list(grid.free_cells())))
    room = int(np.count_nonzero(reachable(grid, start)))
    assume(room >= 2)
    return grid, start, draw(st.integers(2, min(6, room)))


def session_of(case: tuple[Grid, Cell, int], robot: RobotModel) -> FleetSession:
    grid, start, robots = case
    return FleetSession(grid, PlanKey(0, start, "NSEW", "ccost", robots), robot)


def visits_counted(session: FleetSession) -> np.ndarray:
    """How often each cell was reached by each robot's path up to its position, from scratch."""
    visits = np.zeros_like(session.visits)
    for each, position in zip(session.robots, session.positions, strict=True):
        for x, y in each.plan.xy[: position + 1].tolist():
            visits[y, x] += 1
    return visits


def arrivals_in_seconds(session: FleetSession, index: int) -> list[Fraction]:
    """Robot ``index``'s arrival on each cell of its path, in exact seconds, turn by turn."""
    robot = session.robot
    move, turn = Fraction(robot.cell_size) / Fraction(robot.speed), Fraction(robot.turn_seconds)
    each = session.robots[index]
    path = [tuple(cell) for cell in each.plan.xy.tolist()]
    waits = dict(each.waits)
    times = [Fraction(0)]
    for k in range(1, len(path)):
        clock = times[-1] + waits.get(k - 1, Fraction(0)) + move
        if k >= 2:
            before = (path[k - 1][0] - path[k - 2][0], path[k - 1][1] - path[k - 2][1])
            after = (path[k][0] - path[k - 1][0], path[k][1] - path[k - 1][1])
            if before != after:
                clock += turn * (2 if before == (-after[0], -after[1]) else 1)
        times.append(clock)
    return times


@settings(max_examples=40, deadline=None)
@given(fleet_cases(), st.sampled_from(ROBOT_MODELS))
def test_every_step_moves_each_robot_at_most_one_cell_and_never_onto_another(
    case: tuple[Grid, Cell, int], robot: RobotModel
) -> None:
    session = session_of(case, robot)
    move = Fraction(robot.cell_size) / Fraction(robot.speed)
    arrivals = [arrivals_in_seconds(session, index) for index in range(len(session.robots))]
    # The last robot is done at the makespan, which the last step reaches.
    makespan = max(times[-1] for times in arrivals)
    assert float(makespan) == pytest.approx(session.fleet.makespan_seconds)
    assert (session.total - 1) * move < makespan <= session.total * move
    before = session.cells()
    for step in range(1, session.total + 1):
        session.forward(1)
        cells = session.cells()
        assert len(set(cells)) == len(cells), f"two robots on one cell at step {step}"
        for index, (old, new) in enumerate(zip(before, cells, strict=True)):
            assert abs(old[0] - new[0]) + abs(old[1] - new[1]) <= 1
            # Each robot stands where its path has it at this step's time.
            position = sum(1 for time in arrivals[index] if time <= step * move) - 1
            assert session.positions[index] == position
        before = cells
    assert session.at_end and session.seconds_now == float(makespan)
    assert session.covered_count == int(np.count_nonzero(reachable(case[0], case[1])))


@settings(max_examples=40, deadline=None)
@given(fleet_cases(), st.lists(st.integers(-40, 40), min_size=1, max_size=12))
def test_steps_forward_back_and_jumps_keep_the_covered_cells_exact(
    case: tuple[Grid, Cell, int], moves: list[int]
) -> None:
    session = session_of(case, RobotModel())
    for count in moves:
        step = session.step
        if count >= 0:
            session.forward(count)
        else:
            session.back(-count)
        assert session.step == max(0, min(session.total, step + count))
        assert np.array_equal(session.visits, visits_counted(session))
    session.home()
    assert session.step == 0 and session.covered_count == len(session.robots)
    assert session.cells() == session.starts


def test_four_robots_on_the_room_step_as_plan_robots_4_plans_them() -> None:
    from ccpp_tui.fleet import choose_starts, plan_fleet

    grid = load_map(MAPS_DIR / "room.txt")
    start = grid.effective_start
    assert start is not None
    session = FleetSession(grid, PlanKey(0, start, "NSEW", "drive", 4))
    starts = choose_starts(grid, start, 4)
    expected = plan_fleet(grid, starts, "drive")
    assert session.starts == starts
    assert session.fleet.to_json()["robots"] == expected.to_json()["robots"]
    assert np.array_equal(session.fleet.territories, expected.territories)
    assert session.fleet.makespan_seconds == expected.makespan_seconds == 256.5
    # One move is 1.25 s: 256.5 s end in step 206.
    assert session.total == 206
    assert [robot.moves for robot in session.now()] == [0, 0, 0, 0]
    session.to_end()
    assert all(robot.done for robot in session.now())
