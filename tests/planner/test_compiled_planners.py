"""The compiled path planners against their pure-Python predecessors, and their properties.

The oracles (tests/planner/oracles) are the boustrophedon, wavefront,
spiral-STC and drive planners as they were before their loops were
compiled.  Each compiled planner must plan the same path, cell for cell,
with the same kinds, statistics and cells searched.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ccpp_tui.bench.suite import (
    random_obstacles,
    scattered_cells,
    small_obstacles,
    sparse_rectangles,
)
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner import Plan, RobotModel
from ccpp_tui.planner.registry import create, planner_info
from tests.helpers import MAPS_DIR
from tests.planner.oracles import python_planner
from tests.strategies import ORDERS, grids_with_start

PATH_PLANNERS = ["boustrophedon", "wavefront", "spiral-stc", "drive"]
#: a robot that turns slowly, so that drive's lanes and improvement pass win
SLOW_TURNS = RobotModel(turn_seconds=2.0)


def timeless(plan: Plan) -> Plan:
    return dataclasses.replace(plan, stats=dataclasses.replace(plan.stats, seconds=0.0))


def assert_same_plan(
    name: str,
    grid: Grid,
    start: Cell | None = None,
    order: str = "NSEW",
    covered: np.ndarray | None = None,
    robot: RobotModel | None = None,
) -> Plan:
    plan = create(name, grid, start, order, robot, covered).run()
    oracle = python_planner(name, grid, start, order, robot, covered).run()
    assert plan.codes == oracle.codes
    assert np.array_equal(plan.xy, oracle.xy)
    assert timeless(plan) == timeless(oracle)  # stats, unreachable cells, cells searched
    return plan


@pytest.mark.parametrize("name", PATH_PLANNERS)
@pytest.mark.parametrize("path", sorted(MAPS_DIR.glob("*.txt")), ids=lambda p: p.stem)
def test_compiled_planners_plan_as_before_on_bundled_maps(name: str, path: Path) -> None:
    grid = load_map(path)
    for order in ("NSEW", "WENS"):
        assert_same_plan(name, grid, order=order, robot=SLOW_TURNS)


@pytest.mark.parametrize("name", PATH_PLANNERS)
@pytest.mark.parametrize(
    "grid",
    [
        sparse_rectangles(150, 90, 0.02, seed=1),
        small_obstacles(80, 70, 0.05, seed=2),
        small_obstacles(60, 60, 0.25, seed=3),  # walled-in cells: unreachable ones too
        scattered_cells(40, 120, 300, seed=4),
        random_obstacles(200, 200, 0.1, seed=5),  # long searches, wide levels
    ],
    ids=["rectangles", "small-obstacles", "dense-small-obstacles", "scattered", "random"],
)
def test_compiled_planners_plan_as_before_on_generated_maps(name: str, grid: Grid) -> None:
    plan = assert_same_plan(name, grid)
    assert plan.stats.covered > 0
    if name == "boustrophedon":
        assert_same_plan(name, grid, order="ESWN")


def test_compiled_planners_plan_as_before_on_movingai_maps(movingai: Path) -> None:
    maps = sorted(movingai.glob("*.map"))
    assert maps
    for path in maps:
        grid = load_map(path)
        for name in PATH_PLANNERS:
            assert_same_plan(name, grid)


@settings(max_examples=40)
@given(st.sampled_from(PATH_PLANNERS), grids_with_start(max_side=20))
def test_compiled_planners_plan_as_before_on_random_maps(
    name: str, case: tuple[Grid, Cell, str]
) -> None:
    assert_same_plan(name, *case, robot=SLOW_TURNS)


@settings(max_examples=40)
@given(
    st.sampled_from(PATH_PLANNERS),
    grids_with_start(max_side=16),
    st.integers(0, 2**32 - 1),
    st.sampled_from([0.2, 0.5]),
)
def test_compiled_planners_replan_as_before_over_covered_cells(
    name: str, case: tuple[Grid, Cell, str], seed: int, fraction: float
) -> None:
    grid, start, order = case
    covered = np.random.default_rng(seed).random(grid.blocked.shape) < fraction
    assert_same_plan(name, grid, start, order, covered)


@given(st.sampled_from(PATH_PLANNERS), grids_with_start(max_side=16))
def test_compiled_paths_are_connected_and_complete_planners_cover_the_reachable_cells(
    name: str, case: tuple[Grid, Cell, str]
) -> None:
    grid, start, order = case
    plan = create(name, grid, start, order).run()
    xy = plan.xy
    assert np.all(np.abs(np.diff(xy, axis=0)).sum(axis=1) == 1)  # 4-connected
    assert not grid.blocked[xy[:, 1], xy[:, 0]].any()
    visited = {(int(x), int(y)) for x, y in xy}
    assert len(visited) == plan.stats.covered
    if planner_info(name).complete:
        assert plan.stats.covered == plan.stats.reachable
        assert len(visited) + len(plan.unreachable) == grid.free_count


@pytest.mark.parametrize("seed", range(4))
def test_wavefront_searches_with_wide_levels_plan_as_before(seed: int) -> None:
    # Open ground with a few walls: the searches back run many levels over
    # 160 cells wide, whose order (cell index) decides the first found target.
    grid = sparse_rectangles(120, 120, 0.01, seed=seed)
    for name in ("boustrophedon", "wavefront"):
        assert_same_plan(name, grid, order=ORDERS[seed * 5])
