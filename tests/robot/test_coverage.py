"""The monitor's coverage state: following the plan, off-plan cells, discovered obstacles."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import Plan
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.robot.coverage import CoverageState
from ccpp_tui.robot.protocol import Diagnostic, FeedLine, Sent, parse_line
from ccpp_tui.robot.sim.follower import SimulatedRobot
from tests.robot.helpers import plan_lines


def feed(state: CoverageState, lines: list[str]) -> None:
    size = state.grid.size
    state.apply(FeedLine(i * 0.01, line, parse_line(line, size)) for i, line in enumerate(lines))


def planned_cells(plan: Plan) -> set[Cell]:
    return set(plan.path)


def reported_cells(state: CoverageState) -> set[Cell]:
    ys, xs = np.nonzero(state.reported)
    return set(zip(xs.tolist(), ys.tolist(), strict=True))


def test_a_perfect_run_covers_the_plan(room: tuple[Grid, Plan]) -> None:
    grid, plan = room
    state = CoverageState(grid, plan)
    feed(state, plan_lines(plan))
    assert state.done
    assert reported_cells(state) == planned_cells(plan)
    assert state.reached == state.planned_count == len(planned_cells(plan))
    assert state.coverage == 1.0
    assert state.off_plan_count == 0
    assert state.malformed == 0
    assert state.summary() == {
        "lines": len(plan.path) + 2,
        "malformed": 0,
        "positions": len(plan.path),
        "covered": len(planned_cells(plan)),
        "planned": len(planned_cells(plan)),
        "coverage": 1.0,
        "off_plan": 0,
        "obstacles": [],
        "cut_off": 0,
        "done": True,
    }


def test_dropped_reports_skip_ahead_without_going_off_plan(room: tuple[Grid, Plan]) -> None:
    grid, plan = room
    state = CoverageState(grid, plan)
    lines = plan_lines(plan)
    kept = [line for i, line in enumerate(lines) if i % 3 or not line.startswith("POS")]
    feed(state, kept)
    assert state.off_plan_count == 0
    assert 0.5 < state.coverage < 1.0


def test_following_a_plan_makes_no_python_object_per_cell(room: tuple[Grid, Plan]) -> None:
    # The cells as a list of tuples took 10 of the 17 s that Monitor mode
    # spent preparing a run of a 4096x4096 map.
    grid, planned = room
    lines = plan_lines(planned)
    plan = Plan(grid.width, grid.height, planned.start, planned.order, planned.xy, planned.codes,
                [], planned.stats)  # fmt: skip
    state = CoverageState(grid, plan)
    feed(state, [line for i, line in enumerate(lines) if i % 3 or not line.startswith("POS")])
    assert "path" not in vars(plan)  # the cached list of tuples, never built
    assert state.off_plan_count == 0 and 0.5 < state.coverage < 1.0


def test_off_plan_and_out_of_order_cells_are_marked(room: tuple[Grid, Plan]) -> None:
    grid, plan = room
    state = CoverageState(grid, plan)
    far = plan.path[300]  # on the plan, but far too early
    feed(state, ["READY", *(f"POS,{x},{y}" for x, y in plan.path[:2]), "POS,0,0"])
    feed(state, [f"POS,{far[0]},{far[1]}", *(f"POS,{x},{y}" for x, y in plan.path[2:5])])
    assert state.off_plan[0, 0]  # a wall
    assert state.off_plan[far[1], far[0]]
    assert state.off_plan_count == 2
    assert not state.off_plan[plan.path[4][1], plan.path[4][0]]  # back on the plan
    assert state.robot == plan.path[4]


def test_heading_follows_the_moves(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    state = CoverageState(grid, plan)
    headings = []
    for line in ["POS,0,0", "POS,0,1", "POS,1,1", "POS,1,0", "POS,0,0"]:
        feed(state, [line])
        headings.append(state.heading)
    assert headings == [None, "N", "E", "S", "W"]


def test_malformed_and_text_lines_are_counted_and_change_nothing(
    fig11: tuple[Grid, Plan],
) -> None:
    grid, plan = fig11
    state = CoverageState(grid, plan)
    feed(state, ["POS,3", "POS,a,b", "POS,9,9", "hello", "OBS,-1,0"])
    assert (state.malformed, state.texts, state.lines, state.covered) == (4, 1, 5, 0)
    assert state.obstacles == []


def test_host_lines_are_not_robot_lines(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    state = CoverageState(grid, plan)
    state.apply([FeedLine(0, "PAUSE", Sent()), FeedLine(0, "stderr", Diagnostic())])
    assert state.lines == 0


def reachable(grid: Grid, start: Cell) -> set[Cell]:
    seen = {start}
    todo = deque([start])
    while todo:
        x, y = todo.popleft()
        for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if n not in seen and grid.is_free(*n):
                seen.add(n)
                todo.append(n)
    return seen


def half_way(grid: Grid, plan: Plan) -> tuple[CoverageState, int, Cell]:
    """A run that has reported the first half of ``plan``: its state, that half's length
    and the planned cell ahead of the robot."""
    state = CoverageState(grid, plan)
    half = len(plan.path) // 2
    feed(state, ["READY", *(f"POS,{x},{y}" for x, y in plan.path[:half])])
    return state, half, plan.path[half]


def test_obstacle_replans_around_it_over_every_cell_still_reachable(
    room: tuple[Grid, Plan],
) -> None:
    grid, plan = room
    state, half, ahead = half_way(grid, plan)
    before = reported_cells(state)
    feed(state, [f"OBS,{ahead[0]},{ahead[1]}"])
    assert state.obstacles == [ahead]
    assert state.discovered[ahead[1], ahead[0]]
    remaining = state.remaining
    assert remaining is not None
    assert remaining.path[0] == plan.path[half - 1]  # from the robot's cell
    assert ahead not in remaining.path
    still = reachable(state.map_with_obstacles(), remaining.path[0])
    assert set(remaining.path) | before >= still
    assert set(remaining.path) <= still
    # Driving the new remainder finishes the job.
    feed(state, [*(f"POS,{x},{y}" for x, y in remaining.path[1:]), "DONE"])
    assert state.coverage == 1.0
    assert state.off_plan_count == 0
    assert state.planned_count == len(still)


def test_a_replan_changes_the_cells_it_touched_not_the_whole_new_path(
    room: tuple[Grid, Plan],
) -> None:
    # On a 4096x4096 map the new path has 16 million cells: a change listing
    # them all took seconds to build, and seconds more to draw from.
    state, _, ahead = half_way(*room)
    size = state.grid.size
    change = state.apply(
        [
            FeedLine(
                9.0, f"OBS,{ahead[0]},{ahead[1]}", parse_line(f"OBS,{ahead[0]},{ahead[1]}", size)
            )
        ]
    )
    assert change.replanned is not None and len(change.replanned.path) > 100
    assert change.cells == {ahead}  # the robot already stood before it


def test_an_obstacle_that_cuts_off_cells_drops_them_from_the_plan() -> None:
    grid = Grid.from_rows(["...", ".#.", "S.."])
    # A ring round the middle: blocking both neighbours of the start cuts it off.
    plan = plan_coverage(grid)
    assert plan.path[1] == (0, 1)  # north first
    state = CoverageState(grid, plan)
    feed(state, ["POS,0,0", "OBS,0,1"])
    assert state.remaining is not None and state.remaining.path[1] == (1, 0)
    feed(state, ["OBS,1,0"])
    assert state.obstacles == [(0, 1), (1, 0)]
    assert state.planned_count == 1  # only the robot's own cell is left
    assert state.cut_off == 5  # of 8 planned: 2 became obstacles, 5 are cut off
    assert state.coverage == 1.0


def test_known_obstacles_are_ignored_and_discarding_forgets_found_ones(
    fig11: tuple[Grid, Plan],
) -> None:
    grid, plan = fig11
    state = CoverageState(grid, plan)
    feed(state, ["POS,0,0", "OBS,2,2", "OBS,4,4", "OBS,4,4"])
    assert state.obstacles == [(4, 4)] and state.replans == 1
    assert state.discard_obstacles() == [(4, 4)]
    assert state.obstacles == [] and not state.discovered.any()
    assert not state.map_with_obstacles().blocked[4, 4]


def test_the_host_replans_as_the_simulated_robot_does(room: tuple[Grid, Plan]) -> None:
    grid, plan = room
    hidden = frozenset({plan.path[100], plan.path[400]})
    robot = SimulatedRobot(grid, plan.start, hidden=hidden)
    state = CoverageState(grid, plan)
    feed(state, [m.line for m in robot.messages()])
    assert state.done
    assert set(state.obstacles) == hidden
    assert state.off_plan_count == 0
    assert state.coverage == 1.0
    assert reported_cells(state) == reachable(state.map_with_obstacles(), plan.start)


def test_kept_obstacles_join_the_map(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    state = CoverageState(grid, plan)
    feed(state, ["POS,0,0", "OBS,4,4"])
    assert state.keep_obstacles() == [(4, 4)]
    assert state.grid.blocked[4, 4] and not grid.blocked[4, 4]  # the caller's map is untouched
    assert state.obstacles == [] and state.map_with_obstacles().blocked[4, 4]
    feed(state, ["OBS,4,4"])
    assert state.obstacles == [] and state.replans == 1  # known now: no second replan


def test_replanning_after_lost_lines_agrees_with_the_robot(room: tuple[Grid, Plan]) -> None:
    """With POS lines dropped, the host still works out the path the robot takes."""
    grid, plan = room
    hidden = frozenset({plan.path[150], plan.path[420]})
    robot = SimulatedRobot(grid, plan.start, hidden=hidden)
    state = CoverageState(grid, plan)
    lines = [m.line for m in robot.messages()]
    # Lose every third POS, and always the one just before each OBS.
    kept = [
        line
        for i, line in enumerate(lines)
        if not line.startswith("POS") or (i % 3 and not lines[i + 1].startswith("OBS"))
    ]
    feed(state, kept)
    assert state.done and set(state.obstacles) == hidden
    assert state.off_plan_count == 0
    assert state.planned_count == len(reachable(state.map_with_obstacles(), plan.start))
    assert 0.6 < state.coverage < 0.7  # a third of the reports lost, nothing else


def test_elapsed_stops_at_done(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    state = CoverageState(grid, plan)
    feed(state, plan_lines(plan))  # one line every 0.01 s
    assert state.elapsed(100.0) == pytest.approx((len(plan.path) + 1) * 0.01)
    assert state.since_last(100.0) == pytest.approx(100.0 - (len(plan.path) + 1) * 0.01)


def test_cells_parsed_against_a_bigger_map_are_malformed_here(fig11: tuple[Grid, Plan]) -> None:
    # A link that read them before a resize and a new run caught up: never an IndexError.
    grid, plan = fig11
    state = CoverageState(grid, plan)
    bigger = (40, 20)
    lines = ["POS,30,15", "OBS,4,19", "POS,0,0"]
    state.apply([FeedLine(0.1, line, parse_line(line, bigger)) for line in lines])
    assert state.malformed == 2 and state.positions == 1 and state.obstacles == []
