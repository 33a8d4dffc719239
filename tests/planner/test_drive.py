"""The drive planner's parts that make it quick: each bound and shortcut holds.

The improvement pass skips detours and bridges by lower bounds on their cost
(:func:`fewest_turns`), and looks again only at trips near the last round's
changes (:func:`blocks_near`); the sweeps are compared by
:func:`path_seconds`.  Each is checked here against a count from scratch,
and the pass itself on random maps: every cell stays on the path, which stays
4-connected and never takes longer to drive.
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from numba import types
from numba.typed import Dict

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner.drive import (
    SWEEPS,
    drive_cost,
    improve,
    lane_sweep,
    path_seconds,
    reverse_for_turns,
)
from ccpp_tui.planner.drive.costs import blocks_near, blocks_spanned, fewest_turns
from ccpp_tui.planner.drive.improve_kernel import _COUNTERS, _REACHED, _connect
from ccpp_tui.planner.flat import FREE, FlatMap
from ccpp_tui.planner.metrics import RobotModel, count_turns
from ccpp_tui.planner.registry import plan_with
from tests.strategies import grids_with_start

#: a padded width wide enough that the walks below never wrap a row
PW = 1000
ORIGIN = 500 * PW + 500
HEADINGS = (PW, -PW, 1, -1)

walks = st.lists(st.sampled_from(HEADINGS), min_size=1, max_size=30)


def walk_cells(steps: list[int], origin: int = ORIGIN) -> list[int]:
    cells = [origin]
    for step in steps:
        cells.append(cells[-1] + step)
    return cells


def turns_along(cells: list[int]) -> int:
    """Quarter turns along ``cells``, counted from scratch (a reversal is two)."""
    turns = 0
    for (a, b), (_, c) in pairwise(pairwise(cells)):
        before, after = b - a, c - b
        turns += 0 if before == after else 2 if before == -after else 1
    return turns


@given(
    steps=walks,
    entry=st.sampled_from((0, *HEADINGS)),
    leave=st.sampled_from((0, *HEADINGS)),
)
def test_fewest_turns_is_at_most_the_turns_of_any_path(steps, entry, leave) -> None:
    cells = walk_cells(steps)
    goal = cells[-1]
    driven = ([ORIGIN - entry] if entry else []) + cells + ([goal + leave] if leave else [])
    assert fewest_turns(entry, ORIGIN, goal, leave, PW) <= turns_along(driven)


def test_fewest_turns_counts_the_turns_a_bridge_cannot_avoid() -> None:
    # North-east with no heading given: one turn; entered and left heading
    # east, with a row to climb: two (up and back to east).
    assert fewest_turns(0, ORIGIN, ORIGIN + 3 * PW + 2, 0, PW) == 1
    assert fewest_turns(1, ORIGIN, ORIGIN + 3 * PW + 2, 1, PW) == 2
    assert fewest_turns(1, ORIGIN, ORIGIN + 5, 1, PW) == 0


@given(steps=walks, turn_seconds=st.sampled_from((0.0, 0.5, 1.0, 4.0)))
def test_path_seconds_counts_turns_as_the_robot_model_does(steps, turn_seconds) -> None:
    robot = RobotModel(turn_seconds=turn_seconds)
    cells = walk_cells(steps)
    y, x = np.divmod(np.asarray(cells), PW)
    xy = np.stack([x, y], axis=1)
    expected = robot.drive_seconds(len(cells) - 1, count_turns(xy))
    assert path_seconds(cells, robot) == expected
    assert drive_cost(np.array(cells), robot.cell_size / robot.speed, turn_seconds) == expected


@given(
    changed=st.lists(st.tuples(st.integers(1, 60), st.integers(1, 60)), min_size=1, max_size=8),
    offset=st.tuples(st.integers(-12, 12), st.integers(-12, 12)),
    margin=st.integers(1, 12),
)
def test_every_cell_within_the_margin_of_a_change_is_in_a_near_block(
    changed, offset, margin
) -> None:
    pw, rows = 64, 64
    near = blocks_near(np.array([y * pw + x for y, x in changed]), pw, rows, margin)
    y, x = changed[0][0] + offset[0], changed[0][1] + offset[1]
    moves = abs(offset[0]) + abs(offset[1])
    if 0 <= y < rows and 0 <= x < pw and moves <= margin:
        assert near[y // 4, x // 4] <= blocks_spanned(moves)


@given(case=grids_with_start(max_side=14), turn_seconds=st.sampled_from((0.2, 1.0, 4.0)))
def test_the_improvement_pass_keeps_every_cell_and_never_drives_longer(case, turn_seconds) -> None:
    grid, start, _ = case
    robot = RobotModel(turn_seconds=turn_seconds)
    flat = FlatMap(grid)
    origin = flat.index(start)
    free = flat.initial == FREE
    to_cover = int(np.count_nonzero(free)) - 1
    for sweep in SWEEPS:
        path, covered = lane_sweep(flat, origin, sweep, to_cover)
        assert covered == len(set(path)) - 1
        improved = improve(flat, path, robot)
        assert improved[0] == origin
        assert set(improved) == set(path)
        assert all(abs(b - a) in (1, flat.pw) for a, b in pairwise(improved))
        assert path_seconds(improved, robot) <= path_seconds(path, robot)


class Bridges:
    """The improvement pass's remembered bridges (:func:`_connect`), one search at a time."""

    def __init__(self, passable: bytearray, pw: int) -> None:
        self.passable = np.frombuffer(bytes(passable), dtype=np.uint8).copy()
        self.pw = pw
        self.stamp = np.zeros(len(passable), dtype=np.int32)
        self.buckets = (np.empty(2, dtype=np.int64), np.empty(2, dtype=np.int64))
        self.known = Dict.empty(key_type=types.int64, value_type=types.int64)
        self.pool = np.empty(2, dtype=np.int64)  # grown as bridges come
        self.pool_length = 0
        self.counters = np.zeros(_COUNTERS, dtype=np.int64)

    def connect(self, origin: int, longest: int, goal: int) -> list[int] | None:
        at, self.pool, self.pool_length, self.buckets = _connect(
            self.passable, self.stamp, self.buckets, self.known, self.pool, self.pool_length,
            origin, longest, goal, self.pw, len(self.passable), self.counters,
        )  # fmt: skip
        return None if at < 0 else self.pool[at : at + self.pool[at - 1]].tolist()


def test_a_remembered_bridge_is_given_only_within_the_length_asked_for() -> None:
    # A 6x3 room (padded to 8x5) with a wall across the middle row but at its east end.
    pw = 8
    passable = bytearray(pw * 5)
    for y in (1, 2, 3):
        for x in range(1, 7):
            passable[y * pw + x] = 1
    for x in range(1, 6):
        passable[2 * pw + x] = 0
    bridges = Bridges(passable, pw)
    origin, goal = 1 * pw + 1, 3 * pw + 1  # the west ends of the bottom and top rows
    assert bridges.connect(origin, 11, goal) is None  # the way round is 12 moves
    searched = bridges.counters[_REACHED]
    assert bridges.connect(origin, 11, goal) is None
    assert bridges.counters[_REACHED] == searched  # remembered: not searched again
    bridge = bridges.connect(origin, 12, goal)
    assert bridge is not None and len(bridge) == 13
    assert bridge[0] == origin and bridge[-1] == goal
    assert all(passable[cell] for cell in bridge)
    assert all(abs(b - a) in (1, pw) for a, b in pairwise(bridge))
    searched = bridges.counters[_REACHED]
    assert bridges.connect(origin, 20, goal) == bridge
    assert bridges.connect(origin, 11, goal) is None
    assert bridges.counters[_REACHED] == searched


def test_a_path_the_improvement_pass_leaves_ending_in_revisits_is_cut_short() -> None:
    # Found by the property tests: a round's bridge runs over the last
    # sweep's cells, so the path ended in revisits and the next round failed.
    rows = ["....#..", ".......", ".......", "..##.#.", ".......", ".......", "....#.."]
    grid = Grid(np.array([[c == "#" for c in row] for row in rows]))
    plan = plan_with("drive", grid, (2, 4), "NSEW")
    assert set(plan.path) == {
        (x, y) for y, row in enumerate(rows) for x, c in enumerate(row) if c == "."
    }
    assert plan.path.index(plan.path[-1]) == len(plan.path) - 1  # the last move covers a cell


@given(
    case=grids_with_start(max_side=16),
    turn_seconds=st.sampled_from((0.0, 0.2, 1.0, 4.0)),
    speed=st.sampled_from((0.1, 0.2, 1.0)),
)
def test_the_drive_planner_never_drives_longer_than_a_complete_peer(
    case, turn_seconds, speed
) -> None:
    """On any map, for any robot and direction order: complete, and no longer than the others."""
    grid, start, order = case
    robot = RobotModel(speed=speed, turn_seconds=turn_seconds)
    drive = plan_with("drive", grid, start, order, robot).stats
    assert drive.coverage == 1.0
    for peer in ("ccost", "boustrophedon", "wavefront"):
        other = plan_with(peer, grid, start, order, robot).stats
        assert drive.drive_seconds <= other.drive_seconds


def test_on_a_narrow_cluttered_strip_the_drive_planner_beats_the_wavefront() -> None:
    """A 5x76 strip, 16% of it small obstacles: lanes alone drove 8% longer than the wavefront."""
    from ccpp_tui.bench.suite import small_obstacles

    grid = small_obstacles(5, 76, 0.155, 1)
    reachable = FlatMap(grid).reachable_mask(FlatMap(grid).index((0, 0)))
    assert int(np.count_nonzero(reachable)) > 200
    robot = RobotModel()
    drive = plan_with("drive", grid, robot=robot).stats
    wavefront = plan_with("wavefront", grid, robot=robot).stats
    assert drive.drive_seconds < wavefront.drive_seconds


@given(case=grids_with_start(max_side=14), turn_seconds=st.sampled_from((0.2, 1.0, 4.0)))
def test_driving_stretches_backwards_keeps_every_move_and_saves_turns(case, turn_seconds) -> None:
    grid, start, _ = case
    flat = FlatMap(grid)
    origin = flat.index(start)
    for baseline in ("boustrophedon", "wavefront", "ccost"):
        path = np.array([flat.index(cell) for cell in plan_with(baseline, grid, start).path])
        reversed_path = reverse_for_turns(path, flat.pw, flat.size)
        assert reversed_path[0] == origin
        assert sorted(reversed_path) == sorted(path)
        assert all(abs(b - a) in (1, flat.pw) for a, b in pairwise(reversed_path))
        if reversed_path is not path:  # the same path when no reversal saves a turn
            assert turns_along(reversed_path) < turns_along(path)


def test_an_improvement_round_that_leaves_no_trip_ends_the_pass() -> None:
    """On a 4x6 room the wavefront's path (order SENW) has one trip; the first
    round folds it away, and the next round once failed on a path with none."""
    grid = Grid(np.zeros((6, 4), dtype=bool), (0, 0))
    flat = FlatMap(grid)
    path = [flat.index(cell) for cell in plan_with("wavefront", grid, (0, 0), "SENW").path]
    robot = RobotModel(turn_seconds=4.0)
    improved = improve(flat, path, robot)
    assert set(improved) == set(path)
    assert path_seconds(improved, robot) < path_seconds(path, robot)


@given(
    case=grids_with_start(max_side=10),
    baseline=st.sampled_from(("boustrophedon", "wavefront")),
    turn_seconds=st.sampled_from((0.2, 1.0, 4.0)),
)
def test_the_improvement_pass_takes_any_baseline_path(case, baseline, turn_seconds) -> None:
    grid, start, order = case
    robot = RobotModel(turn_seconds=turn_seconds)
    flat = FlatMap(grid)
    path = [flat.index(cell) for cell in plan_with(baseline, grid, start, order).path]
    improved = improve(flat, path, robot)
    assert improved[0] == path[0]
    assert set(improved) == set(path)
    assert all(abs(b - a) in (1, flat.pw) for a, b in pairwise(improved))
    assert path_seconds(improved, robot) <= path_seconds(path, robot)


def test_replanning_from_a_covered_cell_with_the_drive_planner() -> None:
    """A replan starts where the robot stands, on covered ground; its first move
    onto an uncovered cell once read as the end of a backtrack, and the
    improvement pass then failed on an arrival without a trip."""
    from ccpp_tui.maps.load import load_map
    from ccpp_tui.planner.registry import create
    from tests.helpers import MAPS_DIR

    grid = load_map(MAPS_DIR / "room.txt")
    free = np.argwhere(~grid.blocked)
    covered = np.zeros(grid.blocked.shape, dtype=bool)
    covered[tuple(free[:300].T)] = True
    start = (int(free[299][1]), int(free[299][0]))
    planner = create("drive", grid, start, "NSEW", RobotModel(), covered)
    planner.run()
    assert planner.covered_count == planner.reachable_count() == len(free)


def test_a_first_move_from_a_covered_origin_is_greedy() -> None:
    from ccpp_tui.planner.plan import BACK_ARRIVE, BACK_REVISIT, GREEDY, START
    from ccpp_tui.planner.stepping import move_codes

    precovered = np.array([True, False, False, True])
    codes = move_codes(np.array([0, 1, 2, 3, 2]), precovered)
    assert list(codes) == [START, GREEDY, GREEDY, BACK_REVISIT, BACK_REVISIT]
    codes = move_codes(np.array([0, 3, 1, 2]), np.array([True, False, False, True]))
    assert list(codes) == [START, BACK_REVISIT, BACK_ARRIVE, GREEDY]


def test_a_search_past_the_stamps_range_starts_again_on_a_cleared_array() -> None:
    # The improvement pass's stamps are int32: a base that would pass their
    # range clears them and starts from 0, which reads as every cell unreached.
    from ccpp_tui.planner.drive.improve_kernel import _STAMP_LIMIT, _next_base

    stamp = np.full(8, 7, dtype=np.int32)
    counters = np.array([_STAMP_LIMIT - 20, 5, 0, 0], dtype=np.int64)
    assert _next_base(stamp, counters, 0, 13) == _STAMP_LIMIT - 20
    assert counters[0] == _STAMP_LIMIT - 7 and stamp.tolist() == [7] * 8
    assert _next_base(stamp, counters, 0, 13) == 0
    assert counters[0] == 13 and stamp.tolist() == [0] * 8
    assert _next_base(stamp, counters, 1, 3) == 5 and counters[1] == 8
