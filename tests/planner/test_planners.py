"""Every planner of the registry on random maps, and what each promises.

The checks are from scratch (a flood fill, the path itself), sharing no code
with the planners: the path is 4-connected, never on an obstacle, starts at
the start; a complete planner covers exactly the reachable cells; spiral-stc
reports exactly the free cells it leaves uncovered; and the stepping API
steps every planner through the same path that ``run()`` returns.
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import RobotModel, initial_costs
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.planner.plan import PlanPrefixes
from ccpp_tui.planner.registry import PLANNERS, create, plan_with, planner_info, planner_names
from tests.planner.helpers import reachable_from
from tests.strategies import grids_with_start

NAMES = planner_names()


def path_is_a_drive(grid: Grid, path: list[tuple[int, int]], start: tuple[int, int]) -> None:
    assert path[0] == start
    for cell in path:
        assert grid.is_free(*cell), f"{cell} is an obstacle or off the map"
    for before, after in pairwise(path):
        assert abs(before[0] - after[0]) + abs(before[1] - after[1]) == 1, (before, after)


@pytest.mark.parametrize("name", NAMES)
@given(case=grids_with_start(max_side=12))
def test_every_planner_drives_a_4_connected_path_over_free_cells(name, case) -> None:
    grid, start, order = case
    plan = plan_with(name, grid, start, order)
    path_is_a_drive(grid, plan.path, start)
    assert len(plan.path) == plan.stats.moves + 1 == len(plan.kinds)


@pytest.mark.parametrize("name", [name for name in NAMES if PLANNERS[name].complete])
@given(
    case=grids_with_start(max_side=12),
    seed=st.integers(0, 2**32 - 1),
    share=st.sampled_from((0.2, 0.6, 0.95)),
    turn_seconds=st.sampled_from((0.0, 1.0, 5.0)),
)
def test_a_complete_planner_replans_from_covered_ground(
    name, case, seed, share, turn_seconds
) -> None:
    """A replan part-way through a run: the robot stands on covered ground, other
    cells are covered too, and every uncovered reachable cell is still covered."""
    grid, start, order = case
    rng = np.random.default_rng(seed)
    covered = (rng.random(grid.blocked.shape) < share) & ~grid.blocked
    covered[start[1], start[0]] = True
    planner = create(name, grid, start, order, RobotModel(turn_seconds=turn_seconds), covered)
    planner.run()
    assert planner.covered_count == planner.reachable_count()
    assert planner.path_xy()[0].tolist() == list(start)


@pytest.mark.parametrize("name", [name for name in NAMES if PLANNERS[name].complete])
@given(case=grids_with_start(max_side=12))
def test_a_complete_planner_covers_exactly_the_reachable_cells(name, case) -> None:
    grid, start, order = case
    plan = plan_with(name, grid, start, order)
    reachable = reachable_from(grid, start)
    assert set(plan.path) == reachable
    assert plan.stats.covered == plan.stats.reachable == len(reachable)
    assert plan.stats.coverage == 1.0
    free = set(grid.free_cells())
    assert set(plan.unreachable) == free - reachable
    assert plan.stats.unreachable == len(free - reachable)
    # Revisits are the moves beyond one per covered cell.
    assert plan.stats.revisits == plan.stats.moves - (len(reachable) - 1)


@given(case=grids_with_start(max_side=14))
def test_spiral_stc_reports_exactly_the_cells_it_leaves_uncovered(case) -> None:
    grid, start, order = case
    plan = plan_with("spiral-stc", grid, start, order)
    visited = set(plan.path)
    free = set(grid.free_cells())
    assert set(plan.unreachable) == free - visited
    assert len(plan.unreachable) == len(set(plan.unreachable))
    reachable = reachable_from(grid, start)
    assert plan.stats.reachable == len(reachable)
    assert plan.stats.covered == len(visited)
    assert plan.stats.coverage == pytest.approx(len(visited) / len(reachable))


@given(side=st.integers(1, 8), seed=st.integers(0, 2**16))
def test_spiral_stc_covers_an_open_even_map_without_a_revisit(side, seed) -> None:
    """Gabriely and Rimon: on free 2x2 blocks the tour visits every cell once."""
    grid = Grid(np.zeros((2 * side, 2 * side), dtype=bool))
    rng = np.random.default_rng(seed)
    start = (int(rng.integers(0, 2 * side)), int(rng.integers(0, 2 * side)))
    plan = plan_with("spiral-stc", grid, start)
    assert plan.stats.coverage == 1.0
    assert plan.stats.revisits == 0
    assert plan.stats.moves == 4 * side * side - 1


@pytest.mark.parametrize("name", NAMES)
@given(case=grids_with_start(max_side=8))
def test_stepping_goes_through_the_run_path_and_back_exactly(name, case) -> None:
    grid, start, order = case
    whole = plan_with(name, grid, start, order)
    planner = create(name, grid, start, order)
    costs_at_start = planner.cost_grid().copy()
    stepped = [planner.position]
    while (move := planner.step()) is not None:
        stepped.append(move.cell)
        covered = planner.covered_grid()
        assert covered[move.cell[1], move.cell[0]]
        # Equation 1 for every planner: walls, the outside and covered cells count.
        expected = np.where(grid.blocked, -1, initial_costs(grid.blocked | covered))
        assert np.array_equal(planner.cost_grid(), expected)
    assert stepped == whole.path
    assert planner.done
    while planner.step_back() is not None:
        pass
    assert planner.steps == 0
    assert np.array_equal(planner.cost_grid(), costs_at_start)


@pytest.mark.parametrize("name", NAMES)
def test_run_after_steps_and_reset_gives_the_same_plan(name, maps_dir) -> None:
    from ccpp_tui.maps.load import load_map

    grid = load_map(maps_dir / "room.txt")
    planner = create(name, grid)
    for _ in range(25):
        planner.step()
    planner.step_back()
    assert planner.steps == 24
    first = planner.run()
    planner.reset()
    assert planner.steps == 0
    assert planner.covered_count == 1
    assert planner.run().path == first.path


def test_the_paper_planner_through_the_registry_is_the_paper_planner(maps_dir) -> None:
    """``--planner ccost`` (the default) plans exactly what the C-cost planner plans."""
    from ccpp_tui.maps.load import load_map

    grid = load_map(maps_dir / "paper-fig11.txt")
    assert plan_with("ccost", grid).path == plan_coverage(grid).path
    assert planner_info("ccost").uses_costs


def test_an_unknown_planner_names_the_choices() -> None:
    with pytest.raises(ValueError, match="drive"):
        planner_info("zigzag")


def generated_maps() -> list[Grid]:
    """Random maps of 24 to 40 cells a side, 5% to 25% obstacles, the start corner open."""
    maps = []
    for seed in range(12):
        rng = np.random.default_rng(1000 + seed)
        width, height = (int(side) for side in rng.integers(24, 41, 2))
        blocked = rng.random((height, width)) < (0.05, 0.1, 0.15, 0.25)[seed % 4]
        blocked[:2, :2] = False
        maps.append(Grid(blocked, (0, 0)))
    return maps


@pytest.mark.parametrize("grid", generated_maps(), ids=lambda grid: repr(grid))
def test_the_drive_planner_drives_less_than_boustrophedon(grid) -> None:
    drive = plan_with("drive", grid).stats
    sweep = plan_with("boustrophedon", grid).stats
    assert drive.coverage == 1.0
    assert drive.drive_seconds < sweep.drive_seconds


def test_the_robot_model_changes_the_drive_plan(maps_dir) -> None:
    """A robot that turns for free wants fewer moves; one that turns slowly, fewer turns."""
    from ccpp_tui.maps.load import load_map

    grid = load_map(maps_dir / "room.txt")
    free_turns = RobotModel(turn_seconds=0.0)
    slow_turns = RobotModel(turn_seconds=10.0)
    for_free = plan_with("drive", grid, robot=free_turns)
    for_slow = plan_with("drive", grid, robot=slow_turns)
    assert for_free.path != for_slow.path
    assert for_free.stats.moves <= for_slow.stats.moves
    assert for_slow.stats.turns <= for_free.stats.turns
    # Each is the better of the two for its own robot.
    assert free_turns.drive_seconds(for_free.stats.moves, for_free.stats.turns) <= (
        free_turns.drive_seconds(for_slow.stats.moves, for_slow.stats.turns)
    )


@pytest.mark.parametrize("name", NAMES)
@given(case=grids_with_start(max_side=10), chunk=st.integers(1, 9), robot_turn=st.floats(0, 5))
def test_the_running_counts_of_a_plan_give_the_planner_s_stats_at_every_move(
    name, case, chunk: int, robot_turn: float
) -> None:
    # Plan mode's panel reads these at every step instead of the planner's stats(),
    # which counts the turns of the whole path so far (a second at 16 million moves).
    grid, start, order = case
    robot = RobotModel(turn_seconds=robot_turn)
    planner = create(name, grid, start, order, robot)
    planner.run()
    plan = planner.plan(1.5, robot)
    prefixes = PlanPrefixes(plan, chunk)
    planner.reset()
    while True:
        expected = planner.stats(1.5, robot)
        assert prefixes.stats(planner.steps, planner.covered_count, robot) == expected
        if planner.step() is None:
            break
