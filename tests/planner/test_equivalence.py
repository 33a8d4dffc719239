"""The fast planner against the plain reference loop, on the paper's figure and many maps.

Every move must match: the compiled planner is an optimisation of
:mod:`ccpp_tui.planner.reference`, never a different planner.
"""

from __future__ import annotations

import dataclasses
import pickle
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given

from ccpp_tui.bench.suite import scattered_cells, small_obstacles, sparse_rectangles
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner import MoveKind, path_arrays
from ccpp_tui.planner.ccost import CCostPlanner, plan_coverage
from ccpp_tui.planner.reference import reference_plan
from tests.helpers import MAPS_DIR
from tests.strategies import ORDERS, grids_with_start

FIGURE_11_PREFIX = [
    (0, 0), (0, 1), (0, 2), (0, 3), (0, 4), (1, 4), (1, 3), (1, 2),
    (1, 1), (1, 0), (2, 0), (2, 1), (3, 1), (3, 0), (4, 0), (4, 1),
]  # fmt: skip


def assert_same_as_reference(grid: Grid, start: Cell | None = None, order: str = "NSEW") -> None:
    plan = plan_coverage(grid, start, order)
    oracle = reference_plan(grid, start, order)
    assert len(plan.path) == len(oracle.path)
    assert plan.path == oracle.path
    assert plan.kinds == oracle.kinds


def test_reference_reproduces_the_paper_figure_11() -> None:
    # The oracle must itself be right, independently of the fast planner.
    oracle = reference_plan(load_map(MAPS_DIR / "paper-fig11.txt"))
    assert oracle.path[:16] == FIGURE_11_PREFIX
    assert len(oracle.path) == 23  # 22 moves over 22 free cells: one revisit
    assert len(set(oracle.path)) == 22
    assert oracle.kinds.count(MoveKind.BACKTRACK) >= 1


@pytest.mark.parametrize("path", sorted(MAPS_DIR.glob("*.txt")), ids=lambda p: p.stem)
@pytest.mark.parametrize("order", ["NSEW", "WENS", "SWNE"])
def test_fast_planner_matches_the_reference_on_bundled_maps(path: Path, order: str) -> None:
    assert_same_as_reference(load_map(path), order=order)


@given(grids_with_start(max_side=14))
def test_fast_planner_matches_the_reference_on_random_maps(case: tuple[Grid, Cell, str]) -> None:
    grid, start, order = case
    assert_same_as_reference(grid, start, order)


@pytest.mark.parametrize(
    "grid",
    [
        sparse_rectangles(150, 90, 0.02, seed=1),
        small_obstacles(80, 70, 0.05, seed=2),
        small_obstacles(60, 60, 0.25, seed=3),  # walled-in cells: unreachable ones too
        scattered_cells(40, 120, 300, seed=4),
    ],
    ids=["rectangles", "small-obstacles", "dense-small-obstacles", "scattered"],
)
def test_fast_planner_matches_the_reference_on_generated_maps(grid: Grid) -> None:
    for order in ORDERS[::7]:
        assert_same_as_reference(grid, order=order)


def test_fast_planner_matches_the_reference_on_movingai_maps(movingai: Path) -> None:
    maps = sorted(movingai.glob("*.map"))
    assert maps
    for path in maps:
        assert_same_as_reference(load_map(path))


def test_step_back_after_a_full_run_restores_move_zero() -> None:
    grid = small_obstacles(40, 30, 0.1, seed=5)
    planner = CCostPlanner(grid)
    costs, covered = planner.cost_grid(), planner.covered_grid()
    planner.run()
    while planner.step_back() is not None:
        pass
    assert planner.steps == 0
    assert np.array_equal(planner.cost_grid(), costs)
    assert np.array_equal(planner.covered_grid(), covered)
    # ... and stepping forward again gives the same path as the reference.
    while planner.step() is not None:
        pass
    assert planner.path_cells() == reference_plan(grid).path


def test_plan_lists_are_built_once_from_the_packed_arrays() -> None:
    grid = small_obstacles(30, 20, 0.1, seed=8)
    planner = CCostPlanner(grid)
    plan = planner.run()
    assert plan.path == planner.path_cells() == reference_plan(grid).path
    assert plan.kinds == planner.path_kinds()
    assert all(type(cell) is tuple and type(cell[0]) is int for cell in plan.path)
    assert plan.path is plan.path  # built once, then kept
    assert plan == planner.plan() and plan.to_json() == planner.plan().to_json()
    shorter = dataclasses.replace(plan, xy=plan.xy[:3], codes=plan.codes[:3])
    assert shorter.path == plan.path[:3] and shorter.kinds == plan.kinds[:3]
    xy, codes = path_arrays(plan.path, plan.kinds)
    assert np.array_equal(xy, plan.xy) and codes == plan.codes
    assert shorter != plan and pickle.loads(pickle.dumps(plan)) == plan
    with pytest.raises(dataclasses.FrozenInstanceError):
        plan.path = []  # type: ignore[misc]
