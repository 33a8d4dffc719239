"""The version-2 host believes nothing a robot says that the moves it sent do not bear out.

Each test runs the host's feeder against the simulated robot (:class:`ClosedLoop`)
and then has the robot say something false, numbered as its next line, so the
only thing wrong with the line is what it claims.
"""

from __future__ import annotations

import numpy as np
import pytest

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import Plan
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.robot.feeder import Phase
from ccpp_tui.robot.protocol import Done, Malformed, Rerouted, SensorFault
from ccpp_tui.robot.sim.streaming import StreamRobot
from tests.robot.helpers import ClosedLoop, reachable


def thirty_cells_in(room: tuple[Grid, Plan]) -> ClosedLoop:
    """A run on room.txt whose robot has driven 30 cells and is then stopped by the test."""
    grid, plan = room
    loop = ClosedLoop(grid, plan, StreamRobot(grid))
    loop.run(until=lambda: loop.robot.step >= 30)
    return loop


def only_malformed(items: list[object]) -> bool:
    return [type(item.event) for item in items] == [Malformed]  # type: ignore[attr-defined]


# -- 1: step counts ----------------------------------------------------------------


@pytest.mark.parametrize(
    "line",
    [("DONE", 100_030), ("ACK", 1, 1, 100_030, 100_030), ("WAIT", 1, 100_030)],
    ids=["DONE", "ACK", "WAIT"],
)
def test_a_step_beyond_the_moves_sent_is_malformed_and_covers_nothing(
    room: tuple[Grid, Plan], line: tuple[object, ...]
) -> None:
    loop = thirty_cells_in(room)
    covered, sent = loop.covered(), loop.feeder.status.sent_end
    assert 30 < sent < loop.feeder.status.route_end
    items = loop.say(*line)
    assert only_malformed(items), items
    assert f"beyond the {sent} moves sent" in items[0].event.reason  # type: ignore[union-attr]
    assert loop.covered() == covered
    assert not loop.state.done and loop.state.coverage < 0.1
    assert loop.feeder.status.phase is Phase.FEEDING and loop.feeder.status.robot_step == 30


def test_a_position_before_any_move_was_sent_is_malformed(room: tuple[Grid, Plan]) -> None:
    grid, plan = room
    loop = ClosedLoop(grid, plan, StreamRobot(grid))
    loop.say("READY", 2, 256)
    x, y = plan.path[5]
    items = loop.say("POS", 5, x, y)
    assert only_malformed(items), items
    assert loop.covered() == set()
    assert loop.state.reached == 0


def test_a_position_off_the_cell_its_step_leads_to_is_malformed(room: tuple[Grid, Plan]) -> None:
    loop = thirty_cells_in(room)
    covered = loop.covered()
    wrong = next(cell for cell in room[0].free_cells() if cell not in covered)
    items = loop.say("POS", 31, *wrong)
    assert only_malformed(items), items
    assert loop.covered() == covered
    assert loop.feeder.status.replans == 0 and loop.feeder.status.robot_step == 30


def test_done_before_the_route_ends_is_malformed(room: tuple[Grid, Plan]) -> None:
    loop = thirty_cells_in(room)
    items = loop.say("DONE", 30)
    assert only_malformed(items), items
    assert not loop.state.done and loop.feeder.status.phase is Phase.FEEDING


def test_the_run_goes_on_to_done_after_the_lies(room: tuple[Grid, Plan]) -> None:
    grid, plan = room
    loop = thirty_cells_in(room)
    for line in [("DONE", 100_030), ("POS", 31, 0, 0), ("OBS", 30, 20, 15), ("DONE", 30)]:
        loop.say(*line)
    loop.run()
    assert loop.state.done and loop.covered() == reachable(grid, plan.start, ())
    assert [item.event for item in loop.log if isinstance(item.event, Done)] == [Done()]


# -- 2 and 3: obstacles ------------------------------------------------------------


def test_an_obstacle_anywhere_but_the_cell_driven_into_is_malformed(
    room: tuple[Grid, Plan],
) -> None:
    loop = thirty_cells_in(room)
    grid = room[0]
    robot_cell, step = loop.robot.cell, loop.robot.step
    ahead = loop.feeder._route_cell(step + 1)
    lies = [cell for cell in grid.free_cells() if cell not in (robot_cell, ahead)]
    assert len(lies) > 500
    for cell in lies:
        assert only_malformed(loop.say("OBS", step, *cell)), cell
    assert loop.state.obstacles == [] and loop.feeder.status.replans == 0
    assert loop.state.coverage < 0.1 and loop.state.cut_off == 0


def test_an_obstacle_on_the_robots_own_cell_is_malformed_and_the_run_goes_on(
    room: tuple[Grid, Plan],
) -> None:
    grid, plan = room
    loop = thirty_cells_in(room)
    assert loop.robot.cell is not None
    items = loop.say("OBS", loop.robot.step, *loop.robot.cell)
    assert only_malformed(items), items
    loop.run()
    assert loop.state.done and loop.covered() == reachable(grid, plan.start, ())


def test_the_cell_driven_into_is_taken_as_an_obstacle(room: tuple[Grid, Plan]) -> None:
    loop = thirty_cells_in(room)
    step = loop.robot.step
    ahead = loop.feeder._route_cell(step + 1)
    assert ahead is not None
    loop.say("OBS", step, *ahead)
    replans = [item.event for item in loop.poll() if isinstance(item.event, Rerouted)]
    assert [event.obstacle for event in replans] == [ahead]
    assert loop.state.obstacles == [ahead]


# -- 6: windows that fit the robot -------------------------------------------------


@pytest.mark.parametrize("capacity", [1, 2, 16, 23])
def test_a_robot_with_room_for_fewer_moves_than_a_window_is_fed_to_the_end(
    room: tuple[Grid, Plan], capacity: int
) -> None:
    grid, plan = room
    hidden = frozenset({(5, 3)})
    loop = ClosedLoop(grid, plan, StreamRobot(grid, hidden, capacity=capacity))
    loop.run(limit=60.0)
    assert loop.state.done and loop.covered() == reachable(grid, plan.start, hidden)
    windows = [line.split(",")[5].split("*")[0] for line in loop.sent if line.startswith("$MOVES")]
    assert max(len(letters) for letters in windows) == capacity


# -- 7: a line said twice ------------------------------------------------------------


def test_a_repeated_line_is_a_duplicate_not_a_reboot(room: tuple[Grid, Plan]) -> None:
    loop = thirty_cells_in(room)
    line = loop.robot._line("WAIT", 1, 30)
    loop.hear(line)
    items = loop.hear(line)
    status = loop.feeder.status
    assert status.lost == 0 and status.duplicates == 1
    assert "duplicate" in items[0].line
    loop.run()
    assert loop.feeder.status.lost == 0 and loop.feeder.status.duplicates == 1
    assert loop.feeder.status.summary()["duplicates"] == 1


def test_numbering_that_starts_again_is_still_a_reboot(room: tuple[Grid, Plan]) -> None:
    # The robot reset and its READY and HERE were lost: its WAIT is line 2 of the new boot.
    loop = thirty_cells_in(room)
    before = loop.robot._seq
    loop.robot._seq = 2
    loop.say("WAIT", 0, 30)
    assert loop.feeder.status.lost == 2 and loop.feeder.status.duplicates == 0
    assert before > 2


# -- 4: obstacles that wall the robot in ---------------------------------------------


def test_a_bumper_stuck_closed_pauses_the_robot_rather_than_walling_it_in(
    room: tuple[Grid, Plan],
) -> None:
    grid, plan = room
    robot = StreamRobot(grid, stuck_at=30)
    loop = ClosedLoop(grid, plan, robot)
    loop.run(until=lambda: robot.paused, limit=60.0)
    faults = [item for item in loop.log if isinstance(item.event, SensorFault)]
    assert len(faults) == 1, faults
    fault = faults[0].event
    assert isinstance(fault, SensorFault)
    assert fault.cell == robot.cell and robot.step == 30
    assert "sensor fault: obstacles reported on every side of" in faults[0].line
    # The sides before the last were taken as obstacles; the last was not, so the way out
    # stays open and nothing is cut off.
    assert loop.feeder._open_sides(fault.cell) == [fault.obstacle]
    assert fault.obstacle not in loop.state.obstacles and len(loop.state.obstacles) >= 1
    assert loop.state.cut_off == 0 and not loop.state.done
    assert loop.feeder.status.sensor_faults == 1
    assert loop.feeder.status.summary()["sensor_faults"] == 1
    # Paused, it stays put; resumed with the bumper still stuck, it is paused again.
    loop.run(until=lambda: loop.t > 40.0)
    assert robot.step == 30 and robot.paused
    assert loop.feeder.command("RESUME", loop.t)
    loop.run(until=lambda: not robot.paused)
    loop.run(until=lambda: robot.paused, limit=120.0)
    assert loop.feeder.status.sensor_faults == 2 and robot.step == 30
    # Once the bumper is seen to, RESUME drives it on to the end.
    robot.stuck_at = None
    assert loop.feeder.command("RESUME", loop.t)
    loop.run()
    assert loop.state.done
    assert loop.covered() == reachable(grid, plan.start, loop.state.obstacles)


def test_a_single_obstacle_that_walls_the_robot_in_ends_the_run_with_cells_cut_off() -> None:
    # One report is no sensor fault: the robot really is shut in, and the run says so.
    grid = Grid(np.ones((3, 4), dtype=bool))
    grid.blocked[1, :] = False  # a corridor of 4 cells, from (0, 1) to (3, 1)
    plan = plan_coverage(grid, (0, 1))
    loop = ClosedLoop(grid, plan, StreamRobot(grid, frozenset({(1, 1)})))
    loop.run()
    assert loop.state.done and loop.covered() == {(0, 1)}
    assert loop.state.cut_off == 2 and loop.state.summary()["cut_off"] == 2
    assert loop.feeder.status.sensor_faults == 0


# -- 5: bursts ------------------------------------------------------------------------


def test_a_burst_of_lines_asking_for_replans_costs_one(room: tuple[Grid, Plan]) -> None:
    # A robot carried from cell to cell says HERE from each: the lines of one read replan once,
    # from the last cell, when the read is done.
    grid = room[0]
    loop = thirty_cells_in(room)
    cells = [cell for cell in grid.free_cells() if cell not in loop.covered()][:300]
    for x, y in cells:
        loop.say("HERE", 256, 1, 30, x, y, "N")
    assert loop.feeder.status.replans == 0
    replans = [item.event for item in loop.poll() if isinstance(item.event, Rerouted)]
    assert len(replans) == 1 and loop.feeder.status.replans == 1
    assert replans[0].plan is not None and replans[0].plan.start == cells[-1]
    loop.robot.carry(cells[-1])
    loop.run()
    assert loop.state.done and loop.covered() >= reachable(grid, cells[-1], ())


def test_a_burst_of_the_same_obstacle_costs_one_replan(room: tuple[Grid, Plan]) -> None:
    loop = thirty_cells_in(room)
    step = loop.robot.step
    ahead = loop.feeder._route_cell(step + 1)
    assert ahead is not None
    for _ in range(300):
        loop.say("OBS", step, *ahead)
    loop.poll()
    assert loop.feeder.status.replans == 1 and loop.state.obstacles == [ahead]
