"""The trail model: per-cell arrows, visits and backtrack marks, with exact undo."""

from __future__ import annotations

import gc

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.planner import MoveKind
from ccpp_tui.planner.ccost import CCostPlanner
from ccpp_tui.planner.registry import PLANNERS, create
from ccpp_tui.ui.drawing.trail import EAST, NONE, NORTH, SOUTH, WEST, Trail, direction
from tests.strategies import grids_with_start
from tests.ui.helpers import same_trail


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
    planner = CCostPlanner(grid, start, order)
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


def test_a_long_trail_keeps_its_moves_in_numpy_not_in_python_containers() -> None:
    # A 4096x4096 run has 16.5 million moves: in Python lists, every full
    # garbage collection walks them all (a stall of seconds) and freeing the
    # trail frees millions of objects one by one.
    side = 300
    snake = [(x if y % 2 == 0 else side - 1 - x, y) for y in range(side) for x in range(side)]
    trail = Trail.from_path(side, side, snake)
    for _ in range(5):
        trail.pop()
    trail.push(snake[-5])
    held = gc.get_referents(trail.__dict__)
    containers = [item for item in held if isinstance(item, (list, tuple, dict, set))]
    assert all(len(item) < 100 for item in containers), [type(c) for c in containers]
    assert len(trail) == side * side - 4 and trail.position == snake[-5]


def test_pushes_past_the_first_room_grow_the_arrays() -> None:
    trail = Trail(5000, 1)
    for x in range(5000):
        trail.push((x, 0))
    assert len(trail) == 5000 and trail.position == (4999, 0) and trail.heading == EAST
    assert trail.exits[0, :4999].tolist() == [EAST] * 4999
    while len(trail) > 1:
        trail.pop()
    assert trail.position == (0, 0) and not trail.exits.any()
    assert trail.pop() == ((0, 0),) and trail.position is None and trail.pop() == ()


@given(grids_with_start(max_side=8), st.sampled_from(sorted(PLANNERS)), st.integers(0, 80))
def test_the_trail_of_a_planner_is_that_of_its_plan(case, name: str, moves: int) -> None:
    # of_planner reads the packed path and codes, not plan(): they must say the same.
    grid, start, order = case
    planner = create(name, grid, start, order)
    planner.advance(moves)
    plan = planner.plan()
    built = Trail.from_path(grid.width, grid.height, plan.xy, plan.codes)
    assert same(Trail.of_planner(planner), built)


@given(grids_with_start(max_side=8))
def test_a_built_trail_pops_back_to_the_trail_of_every_shorter_path(case) -> None:
    # The undo records from_path makes, not only those push makes, restore older exits.
    grid, start, order = case
    planner = CCostPlanner(grid, start, order)
    planner.run()
    xy, codes = planner.path_xy(), planner.path_codes()
    trail = Trail.from_path(grid.width, grid.height, xy, codes)
    for length in range(len(xy) - 1, 0, -1):
        trail.pop()
        assert same(trail, Trail.from_path(grid.width, grid.height, xy[:length], codes[:length]))


@given(
    grids_with_start(max_side=8),
    st.sampled_from(sorted(PLANNERS)),
    st.lists(st.integers(1, 12), max_size=12),
    st.integers(0, 6),
)
def test_a_trail_extended_a_slice_at_a_time_is_the_trail_pushed_move_by_move(
    case, name: str, slices: list[int], popped: int
) -> None:
    # A jump follows the planner a slice at a time: each extend must leave exactly
    # the trail that pushing the slice's moves one by one leaves, undo records included,
    # also after pops left stale records in the arrays' spare room.
    grid, start, order = case
    planner = create(name, grid, start, order)
    planner.run()
    xy, codes = planner.path_xy(), planner.path_codes()
    kinds = planner.path_kinds()
    extended = Trail(grid.width, grid.height)
    extended.extend(xy, codes)
    pushed = Trail(grid.width, grid.height)
    for k in range(len(xy)):
        pushed.push((int(xy[k, 0]), int(xy[k, 1])), kinds[k])
    assert same_trail(extended, pushed)
    for _ in range(popped):
        pushed.pop()
        extended.pop()
    at = len(extended)
    for size in slices:
        extended.extend(xy[at : at + size], codes[at : at + size])
        for k in range(at, min(at + size, len(xy))):
            pushed.push((int(xy[k, 0]), int(xy[k, 1])), kinds[k])
        at = min(at + size, len(xy))
        assert same_trail(extended, pushed), at
    while len(extended) > 1:
        extended.pop()
        pushed.pop()
        assert same_trail(extended, pushed)


def test_a_copy_is_extended_and_popped_without_changing_the_original() -> None:
    side = 50
    snake = [(x if y % 2 == 0 else side - 1 - x, y) for y in range(side) for x in range(side)]
    original = Trail.from_path(side, side, snake[:10])
    before = Trail.from_path(side, side, snake[:10])
    twin = original.copy()
    twin.reserve(len(snake))
    cells, undo = twin._cells, twin._undo
    for begin in range(10, len(snake), 100):
        twin.extend(snake[begin : begin + 100])
    assert twin._cells is cells and twin._undo is undo  # nothing copied on the way
    assert same_trail(twin, Trail.from_path(side, side, snake))
    assert same_trail(original, before)
    twin.pop()
    original.pop()
    assert same_trail(original, Trail.from_path(side, side, snake[:9]))
