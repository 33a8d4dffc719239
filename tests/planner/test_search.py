"""Backtracking searches far from uncovered ground are fenced in; the paths must not change.

The oracle is :func:`ccpp_tui.planner.reference.reference_plan`, the plain
breadth-first planner the fast one reproduced before it fenced its searches.
The fence only starts after ``_NEAR_LEVELS`` levels, which small maps seldom
reach, so the tests also start it at the first levels, with no slack (its
first bound then often fails and the retries run), and with a small first
square for the nearest uncovered cells (which then grows).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.bench.suite import random_obstacles, small_obstacles
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import ccost
from ccpp_tui.planner.ccost import CCostPlanner
from ccpp_tui.planner.reference import reference_plan
from tests.strategies import ORDERS


@contextmanager
def search_settings(**values: int) -> Iterator[None]:
    """Set the planner's search constants (``near_levels=0`` is ``_NEAR_LEVELS = 0``)."""
    names = {f"_{name.upper()}": value for name, value in values.items()}
    saved = {name: getattr(ccost, name) for name in names}
    for name, value in names.items():
        setattr(ccost, name, value)
    try:
        yield
    finally:
        for name, value in saved.items():
            setattr(ccost, name, value)


@st.composite
def cluttered_maps(draw: st.DrawFn, max_side: int = 48) -> tuple[Grid, Cell, str]:
    """A random map with 5-25% scattered obstacles, a free start and a direction order."""
    width = draw(st.integers(1, max_side))
    height = draw(st.integers(1, max_side))
    fraction = draw(st.sampled_from([0.05, 0.1, 0.15, 0.25]))
    grid = random_obstacles(width, height, fraction, seed=draw(st.integers(0, 2**32 - 1)))
    free = list(grid.free_cells())
    start = free[draw(st.integers(0, len(free) - 1))]
    return grid, start, draw(st.sampled_from(ORDERS))


def assert_reference_path(grid: Grid, start: Cell, order: str) -> CCostPlanner:
    planner = CCostPlanner(grid, start, order)
    plan = planner.run()
    oracle = reference_plan(grid, start, order)
    assert plan.path == oracle.path
    assert plan.kinds == oracle.kinds
    # No search left a mark or a fence behind (both lift an entry to 64 and more).
    assert planner._cells.max() < 64 and planner._state.max() <= ccost.BLOCKED
    return planner


@given(cluttered_maps())
def test_cluttered_maps_give_the_reference_path(case: tuple[Grid, Cell, str]) -> None:
    assert_reference_path(*case)


@pytest.mark.parametrize(
    "constants",
    [
        {"near_levels": 0, "bound_slack": 0},
        {"near_levels": 2, "bound_slack": 0},
        {"near_levels": 3, "bound_slack": 1},
        {"near_levels": 4, "bound_slack": 2},
        {"near_levels": 1, "bound_slack": 0, "frontier_radius": 1},
    ],
    ids=lambda constants: ",".join(f"{k}={v}" for k, v in constants.items()),
)
@given(case=cluttered_maps(max_side=32))
def test_fences_from_the_first_levels_give_the_reference_path(
    constants: dict[str, int], case: tuple[Grid, Cell, str]
) -> None:
    with search_settings(**constants):
        assert_reference_path(*case)


def test_fences_search_fewer_cells_on_a_cluttered_map() -> None:
    grid = random_obstacles(160, 160, 0.1, seed=11)
    fenced = assert_reference_path(grid, (0, 0), "NSEW")
    with search_settings(near_levels=-1):  # never fenced: the plain search
        plain = CCostPlanner(grid)
        plain.run()
    assert plain.path_cells() == fenced.path_cells()
    assert fenced.searched < plain.searched / 2


@given(cluttered_maps(max_side=32), st.integers(0, 2**32 - 1), st.sampled_from([0.2, 0.5, 0.8]))
def test_fences_keep_the_path_when_replanning_over_covered_cells(
    case: tuple[Grid, Cell, str], seed: int, fraction: float
) -> None:
    # Cells covered before the replan may lie anywhere, cut off from the
    # start too: their uncovered neighbours look reachable but are not.
    grid, start, order = case
    covered = np.random.default_rng(seed).random(grid.blocked.shape) < fraction
    with search_settings(near_levels=-1):
        plain = CCostPlanner(grid, start, order, covered=covered)
        plain.run()
    for near_levels in (0, 3):
        with search_settings(near_levels=near_levels, bound_slack=0):
            fenced = CCostPlanner(grid, start, order, covered=covered)
            fenced.run()
        assert fenced.path_cells() == plain.path_cells()
        assert fenced.path_kinds() == plain.path_kinds()


def test_walled_in_cells_end_the_plan_and_are_reported() -> None:
    # Blocks leave cells no path reaches; the last search finds nothing.
    grid = small_obstacles(60, 40, 0.3, seed=3)
    with search_settings(near_levels=0, bound_slack=0):
        planner = assert_reference_path(grid, (0, 0), "NSEW")
    plan = planner.plan()
    assert plan.stats.coverage == 1.0 and plan.unreachable
    assert set(plan.unreachable).isdisjoint(plan.path)
