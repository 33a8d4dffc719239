"""The flat map's backtracking search: its shortcut for near targets changes nothing.

:meth:`FlatMap.nearest_uncovered` answers a dead end with an uncovered cell
one or two moves away without its breadth-first levels.  The oracle is the
same search asked to finish the level and take its first uncovered cell
(``choose``), which goes through the levels: the target, the path and the
count of searched cells must agree.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.grid import Grid
from ccpp_tui.planner.flat import COVERED, FlatMap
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
