"""The compiled shared searches against the pure-Python ones they replaced.

The oracle is tests/planner/oracles/flat.py, the flat map's searches as they
were: :func:`~ccpp_tui.planner.flat_kernel.nearest_uncovered` must find the
same target by the same path and count the same cells searched, with the
first target found and with the whole level's best one, and
:func:`~ccpp_tui.planner.flat_kernel.distances` must give the breadth-first
distances, over narrow and over wide levels.
"""

from __future__ import annotations

from collections import Counter, deque

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import flat_kernel
from ccpp_tui.planner.flat import WALL, FlatMap
from ccpp_tui.planner.flat_kernel import WIDE_LEVEL
from tests.planner.oracles import flat as python_flat
from tests.strategies import grids


def compiled_search(
    states: np.ndarray, flat: FlatMap, origin: int, values: np.ndarray, counters: np.ndarray
) -> list[int]:
    way = np.empty(flat.size, dtype=np.int64)
    length = flat_kernel.nearest_uncovered(
        states, origin, flat.pw, values, np.empty(flat.size, dtype=np.int64), way, counters
    )
    found: list[int] = way[:length].tolist()
    return found


@given(
    grid=grids(max_side=24),
    seed=st.integers(0, 2**32 - 1),
    share=st.sampled_from([0.3, 0.7, 0.95]),
    whole_level=st.booleans(),
)
def test_searches_find_what_the_python_searches_found(grid, seed, share, whole_level) -> None:
    rng = np.random.default_rng(seed)
    covered = (rng.random(grid.blocked.shape) < share) & ~grid.blocked
    if not covered.any():
        return
    flat, python = FlatMap(grid, covered), python_flat.FlatMap(grid, covered)
    values = rng.integers(0, 5, flat.size) if whole_level else np.empty(0, dtype=np.int64)
    choose = (lambda hits: max(hits, key=values.__getitem__)) if whole_level else None
    states = flat.initial_states()
    counters = np.array([python_flat.COVERED + 1, 0], dtype=np.int64)
    ys, xs = np.nonzero(covered)
    for pick in rng.integers(len(ys), size=3).tolist():
        # Searches one after another on the same states: stamps of one are forgotten by the next.
        origin = flat.index((int(xs[pick]), int(ys[pick])))
        found = compiled_search(states, flat, origin, values, counters)
        assert found == python.nearest_uncovered(origin, choose)
        assert counters[flat_kernel.SEARCHED] == python.searched
        if found:
            states[found[-1]] = python.state[found[-1]] = python_flat.COVERED
            python.mirror[found[-1]] = python_flat.COVERED


def test_an_uncovered_cell_two_moves_away_is_reached_by_the_first_way_walked_back() -> None:
    # A covered row of three with the origin in the middle, and above it a
    # covered cell between two uncovered ones.  The search finds the east one
    # from the origin's north neighbour, but the walk back tries the target's
    # south side first: east, then north.
    blocked = np.zeros((2, 3), dtype=bool)
    covered = np.array([[True, True, True], [False, True, False]])
    flat = FlatMap(Grid(blocked), covered)
    counters = np.array([2, 0], dtype=np.int64)
    path = compiled_search(
        flat.initial_states(), flat, flat.index((1, 0)), np.empty(0, np.int64), counters
    )
    assert [flat.cell(cell) for cell in path] == [(2, 0), (2, 1)]


def test_wide_levels_are_taken_in_index_order_as_before() -> None:
    # Covered ground with 10% obstacles and six uncovered cells: the levels
    # grow past WIDE_LEVEL before two uncovered cells turn up on one level,
    # and which is found first depends on the order the level is taken in
    # (this seed is one where discovery order would find the other).
    rng = np.random.default_rng(263)
    grid = Grid(rng.random((120, 120)) < 0.1)
    covered = ~grid.blocked
    for _ in range(6):
        covered[rng.integers(120), rng.integers(120)] = False
    covered[60, 60] = True
    flat, python = FlatMap(grid, covered), python_flat.FlatMap(grid, covered)
    origin = flat.index((60, 60))
    counters = np.array([2, 0], dtype=np.int64)
    found = compiled_search(flat.initial_states(), flat, origin, np.empty(0, np.int64), counters)
    assert found == python.nearest_uncovered(origin)
    assert counters[flat_kernel.SEARCHED] == python.searched


def plain_distances(flat: FlatMap, origin: int) -> list[int]:
    """Breadth-first distances from ``origin`` over every cell that is not a wall, one queue."""
    states = flat.initial_states()
    distance = [-1] * flat.size
    distance[origin] = 0
    queue = deque([origin])
    while queue:
        cell = queue.popleft()
        for n in (cell + flat.pw, cell - flat.pw, cell + 1, cell - 1):
            if distance[n] < 0 and states[n] != WALL:
                distance[n] = distance[cell] + 1
                queue.append(n)
    return distance


def compiled_distances(flat: FlatMap, origin: int) -> list[int]:
    out = np.empty(flat.size, dtype=np.int64)
    flat_kernel.distances(flat.initial_states(), origin, flat.pw, out, np.empty_like(out))
    distance: list[int] = out.tolist()
    return distance


@given(grid=grids(max_side=12), pick=st.integers(0, 10**6))
def test_distances_are_the_breadth_first_distances(grid, pick) -> None:
    flat = FlatMap(grid)
    free = list(grid.free_cells())
    origin = flat.index(free[pick % len(free)])
    assert compiled_distances(flat, origin) == plain_distances(flat, origin)


@pytest.mark.parametrize("seed", range(4))
def test_distances_over_wide_levels_are_the_breadth_first_distances(seed) -> None:
    rng = np.random.default_rng(seed)
    side = 120 + 30 * seed
    blocked = rng.random((side, side + 7)) < (0.0, 0.1, 0.2, 0.3)[seed]
    blocked[side // 4, :] = True  # a wall across with one gap
    blocked[side // 4, side // 3] = False
    middle = side // 2
    blocked[middle - 1 : middle + 2, middle - 1 : middle + 2] = False
    flat = FlatMap(Grid(blocked, (middle, middle)))
    origin = flat.index((middle, middle))
    expected = plain_distances(flat, origin)
    assert max(Counter(d for d in expected if d > 0).values()) >= WIDE_LEVEL
    assert compiled_distances(flat, origin) == expected
