"""The flat map's backtracking search: its shortcut for near targets changes nothing.

:meth:`FlatMap.nearest_uncovered` answers a dead end with an uncovered cell
one or two moves away without its breadth-first levels.  The oracle is the
same search asked to finish the level and take its first uncovered cell
(``choose``), which goes through the levels: the target, the path and the
count of searched cells must agree.
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner.flat import COVERED, WALL, WIDE_LEVEL, FlatMap
from tests.strategies import grids


@given(
    grid=grids(max_side=10), seed=st.integers(0, 2**32 - 1), share=st.sampled_from([0.3, 0.7, 0.95])
)
def test_the_near_shortcut_finds_what_the_levels_find(grid, seed, share) -> None:
    rng = np.random.default_rng(seed)
    covered = (rng.random(grid.blocked.shape) < share) & ~grid.blocked
    if not covered.any():
        return
    quick, levels = FlatMap(grid, covered), FlatMap(grid, covered)
    ys, xs = np.nonzero(covered)
    pick = int(rng.integers(len(ys)))
    origin = quick.index((int(xs[pick]), int(ys[pick])))
    found = quick.nearest_uncovered(origin)
    assert found == levels.nearest_uncovered(origin, lambda hits: hits[0])
    assert quick.searched == levels.searched


def test_an_uncovered_cell_two_moves_away_is_reached_by_the_first_way_walked_back() -> None:
    # A covered row of three with the origin in the middle, and above it a
    # covered cell between two uncovered ones.  The search finds the east one
    # from the origin's north neighbour, but the walk back tries the target's
    # south side first: east, then north.
    blocked = np.zeros((2, 3), dtype=bool)
    covered = np.array([[True, True, True], [False, True, False]])
    flat = FlatMap(Grid(blocked), covered)
    origin = flat.index((1, 0))
    path = flat.nearest_uncovered(origin)
    assert [flat.cell(cell) for cell in path] == [(2, 0), (2, 1)]


@given(grid=grids(max_side=10), seed=st.integers(0, 2**32 - 1))
def test_restore_brings_back_the_states_before_planning_every_time(grid, seed) -> None:
    rng = np.random.default_rng(seed)
    covered = (rng.random(grid.blocked.shape) < 0.3) & ~grid.blocked
    flat = FlatMap(grid, covered)
    before, mirror = list(flat.state), bytes(flat.mirror)
    free = [index for index, state in enumerate(before) if state == 0]
    for _ in range(2):
        for index in free[::2]:
            flat.state[index] = COVERED
            flat.mirror[index] = COVERED
        if free:
            flat.nearest_uncovered(free[0])
        flat.restore()
        assert flat.state == before
        assert bytes(flat.mirror) == mirror


def plain_distances(flat: FlatMap, origin: int) -> list[int]:
    """Breadth-first distances from ``origin`` over every cell that is not a wall, one queue."""
    from collections import deque

    distance = [-1] * flat.size
    distance[origin] = 0
    queue = deque([origin])
    while queue:
        cell = queue.popleft()
        for n in (cell + flat.pw, cell - flat.pw, cell + 1, cell - 1):
            if distance[n] < 0 and flat.state[n] != WALL:
                distance[n] = distance[cell] + 1
                queue.append(n)
    return distance


@given(grid=grids(max_side=12), pick=st.integers(0, 10**6))
def test_distances_are_the_breadth_first_distances(grid, pick) -> None:
    flat = FlatMap(grid)
    free = list(grid.free_cells())
    origin = flat.index(free[pick % len(free)])
    assert flat.distances(origin) == plain_distances(flat, origin)


@pytest.mark.parametrize("seed", range(4))
def test_distances_over_wide_levels_are_the_breadth_first_distances(seed) -> None:
    """Maps large enough that the levels grow past WIDE_LEVEL and go on in numpy."""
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
    # Some level is WIDE_LEVEL cells wide: the search went on in numpy.
    assert max(Counter(d for d in expected if d > 0).values()) >= WIDE_LEVEL
    assert flat.distances(origin) == expected
