"""The compiled C-cost planner against the pure-Python one it replaced, and its properties.

The oracle, tests/planner/oracles/ccost.py, is the planner as it was before
its loops were compiled.  The compiled one must plan the same path, cell for
cell, with the same kinds, statistics and cells searched, on the bundled
maps, generated ones, the MovingAI maps and random ones; and its stepping
(step, step back, slices) must walk the same path.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.bench.suite import (
    random_obstacles,
    scattered_cells,
    small_obstacles,
    sparse_rectangles,
)
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner import Plan
from ccpp_tui.planner.ccost import CCostPlanner
from tests.helpers import MAPS_DIR
from tests.planner.oracles.ccost import PythonCCostPlanner
from tests.strategies import ORDERS, grids_with_start


def timeless(plan: Plan) -> Plan:
    return dataclasses.replace(plan, stats=dataclasses.replace(plan.stats, seconds=0.0))


def assert_same_plan(
    grid: Grid, start: Cell | None = None, order: str = "NSEW", covered: np.ndarray | None = None
) -> Plan:
    plan = CCostPlanner(grid, start, order, covered).run()
    oracle = PythonCCostPlanner(grid, start, order, covered).run()
    assert plan.codes == oracle.codes
    assert np.array_equal(plan.xy, oracle.xy)
    assert timeless(plan) == timeless(oracle)  # stats, unreachable cells, cells searched
    return plan


@pytest.mark.parametrize("path", sorted(MAPS_DIR.glob("*.txt")), ids=lambda p: p.stem)
@pytest.mark.parametrize("order", ["NSEW", "WENS", "SWNE"])
def test_compiled_planner_plans_as_before_on_bundled_maps(path: Path, order: str) -> None:
    assert_same_plan(load_map(path), order=order)


@pytest.mark.parametrize(
    "grid",
    [
        sparse_rectangles(150, 90, 0.02, seed=1),
        small_obstacles(80, 70, 0.05, seed=2),
        small_obstacles(60, 60, 0.25, seed=3),  # walled-in cells: unreachable ones too
        scattered_cells(40, 120, 300, seed=4),
        random_obstacles(300, 300, 0.1, seed=5),  # long searches: fenced ones, second tries
    ],
    ids=["rectangles", "small-obstacles", "dense-small-obstacles", "scattered", "random"],
)
def test_compiled_planner_plans_as_before_on_generated_maps(grid: Grid) -> None:
    for order in ORDERS[::7]:
        plan = assert_same_plan(grid, order=order)
    assert plan.searched > 0


def test_compiled_planner_plans_as_before_on_movingai_maps(movingai: Path) -> None:
    maps = sorted(movingai.glob("*.map"))
    assert maps
    for path in maps:
        assert_same_plan(load_map(path))


@given(grids_with_start(max_side=24))
def test_compiled_planner_plans_as_before_on_random_maps(case: tuple[Grid, Cell, str]) -> None:
    assert_same_plan(*case)


@given(grids_with_start(max_side=20), st.integers(0, 2**32 - 1), st.sampled_from([0.2, 0.5, 0.8]))
def test_compiled_planner_replans_as_before_over_covered_cells(
    case: tuple[Grid, Cell, str], seed: int, fraction: float
) -> None:
    grid, start, order = case
    covered = np.random.default_rng(seed).random(grid.blocked.shape) < fraction
    assert_same_plan(grid, start, order, covered)


@given(grids_with_start(max_side=16))
def test_compiled_paths_are_connected_and_cover_exactly_the_reachable_cells(
    case: tuple[Grid, Cell, str],
) -> None:
    grid, start, order = case
    planner = CCostPlanner(grid, start, order)
    plan = planner.run()
    xy = plan.xy
    assert np.all(np.abs(np.diff(xy, axis=0)).sum(axis=1) == 1)  # 4-connected
    assert not grid.blocked[xy[:, 1], xy[:, 0]].any()
    visited = {(int(x), int(y)) for x, y in xy}
    assert len(visited) == plan.stats.covered == plan.stats.reachable
    assert len(visited) + len(plan.unreachable) == grid.free_count
    # No search left a mark or a fence behind.
    assert planner._cells.max() < 64


@given(grids_with_start(max_side=12), st.integers(1, 40))
def test_stepping_walks_the_batch_path_and_steps_back_exactly(
    case: tuple[Grid, Cell, str], slice_moves: int
) -> None:
    grid, start, order = case
    batch = CCostPlanner(grid, start, order).run()
    stepped = CCostPlanner(grid, start, order)
    before = stepped.cost_grid()
    while stepped.advance(slice_moves):
        pass
    assert stepped.path_codes() == batch.codes
    # Back to move 0 one move at a time: every C-cost as it was.
    while stepped.step_back() is not None:
        pass
    assert np.array_equal(stepped.cost_grid(), before)
    moves = [stepped.step() for _ in range(len(batch.codes) - 1)]
    assert [move.cell for move in moves if move] == batch.path[1:]
    assert stepped.step() is None and stepped.done


def test_a_path_longer_than_its_first_room_grows() -> None:
    # A comb: every tooth is a dead end whose way back revisits it.
    rows = ["." * 41] + [".#" * 20 + "."] * 30
    grid = Grid.from_rows(rows)
    planner = CCostPlanner(grid, (0, 0))
    room = planner._path.size
    plan = planner.run()
    assert len(plan.codes) > room
    assert timeless(plan) == timeless(PythonCCostPlanner(grid, (0, 0)).run())


def test_stepping_past_the_first_room_grows_the_path_and_undoes_each_move() -> None:
    rows = ["." * 41] + [".#" * 20 + "."] * 30
    grid = Grid.from_rows(rows)
    planner = CCostPlanner(grid, (0, 0))
    room = planner._path.size
    moves = []
    while (move := planner.step()) is not None:
        moves.append(move)
    assert len(moves) + 1 > room
    assert moves == [planner.move_at(step) for step in range(1, len(moves) + 1)]
    assert planner.path_codes() == CCostPlanner(grid, (0, 0)).run().codes
    undone = []
    while (move := planner.step_back()) is not None:
        undone.append(move)
    assert undone == moves[::-1]
    assert planner.steps == 0 and planner.covered_count == 1
