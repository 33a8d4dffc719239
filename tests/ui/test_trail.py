"""The trail model: per-cell arrows, visits and backtrack marks, with exact undo."""

from __future__ import annotations

import numpy as np
from hypothesis import given

from ccpp_tui.planner import CoveragePlanner, MoveKind
from ccpp_tui.ui.widgets.trail import EAST, NONE, NORTH, SOUTH, WEST, Trail, direction
from tests.strategies import grids_with_start


def same(a: Trail, b: Trail) -> bool:
    return (
        np.array_equal(a.exits, b.exits)
        and np.array_equal(a.visits, b.visits)
        and np.array_equal(a.backtrack, b.backtrack)
        and a.position == b.position
        and a.heading == b.heading
    )


def test_directions_are_y_up() -> None:
    assert direction((2, 2), (2, 3)) == NORTH
    assert direction((2, 2), (2, 1)) == SOUTH
    assert direction((2, 2), (3, 2)) == EAST
    assert direction((2, 2), (1, 2)) == WEST
    assert direction((2, 2), (4, 2)) == NONE  # not one step: no arrow


def test_a_revisited_cell_shows_its_latest_exit_and_pop_restores_the_first() -> None:
    trail = Trail(3, 1)
    trail.push((0, 0), MoveKind.START)
    trail.push((1, 0))
    trail.push((2, 0))
    trail.push((1, 0), MoveKind.BACKTRACK)
    assert trail.exits[0, 1] == EAST and trail.visits[0, 1] == 2
    assert trail.push((0, 0), MoveKind.BACKTRACK) == ((1, 0), (0, 0))
    assert trail.exits[0, 1] == WEST and trail.backtrack[0, 1]
    assert trail.visits[0, 1] == 2 and trail.visits[0, 0] == 2
    assert trail.heading == WEST
    assert trail.pop() == ((1, 0), (0, 0))
    assert trail.exits[0, 1] == EAST and not trail.backtrack[0, 1]
    assert trail.position == (1, 0)


@given(grids_with_start(max_side=8))
def test_pushes_and_pops_match_the_trail_built_from_the_path(case) -> None:
    grid, start, order = case
    planner = CoveragePlanner(grid, start, order)
    planner.run()
    path = planner.path_cells()
    kinds = planner.path_kinds()
    trail = Trail(grid.width, grid.height)
    for cell, kind in zip(path, kinds, strict=True):
        trail.push(cell, kind)
    assert same(trail, Trail.from_path(grid.width, grid.height, path, kinds))
    assert int(trail.backtrack.sum()) <= sum(kind is MoveKind.BACKTRACK for kind in kinds)
    # Popping back to every earlier step gives that step's trail exactly.
    for length in range(len(path) - 1, 0, -1):
        trail.pop()
        built = Trail.from_path(grid.width, grid.height, path[:length], kinds[:length])
        assert same(trail, built), length
