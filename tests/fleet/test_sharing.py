"""Sharing the cells left: every reachable one to one robot, from where it stands, evenly."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.fleet.sharing import NOBODY, share_out
from ccpp_tui.maps import load_map
from ccpp_tui.maps.grid import Cell, Grid
from tests.fleet.helpers import component, territory_cells
from tests.helpers import MAPS_DIR
from tests.strategies import grids


@given(grids(max_side=16), st.data())
def test_every_cell_left_that_a_robot_reaches_goes_to_one_that_reaches_it(
    grid: Grid, data: st.DataObject
) -> None:
    free = list(grid.free_cells())
    count = data.draw(st.integers(1, min(6, len(free))))
    cells = data.draw(st.lists(st.sampled_from(free), min_size=count, max_size=count, unique=True))
    positions: list[Cell | None] = [
        None if data.draw(st.booleans()) and index else cell for index, cell in enumerate(cells)
    ]
    seed = data.draw(st.integers(0, 2**32 - 1))
    left = (np.random.default_rng(seed).random(grid.blocked.shape) < 0.6) & ~grid.blocked
    labels = share_out(grid, positions, left)
    assert labels.shape == left.shape
    assert (labels[~left] == NOBODY).all()
    reach = [component(grid, cell) if cell is not None else set() for cell in positions]
    anyone: set[Cell] = set().union(*reach)
    for y, x in np.argwhere(left).tolist():
        owner = int(labels[y, x])
        if (x, y) in anyone:
            assert owner != NOBODY and (x, y) in reach[owner], ((x, y), owner)
        else:
            assert owner == NOBODY


def test_robots_side_by_side_split_the_room_into_even_halves() -> None:
    grid = load_map(MAPS_DIR / "room.txt")
    left = ~grid.blocked
    labels = share_out(grid, [(1, 1), (2, 1)], left)
    counts = np.bincount(labels[left])
    assert abs(int(counts[0]) - int(counts[1])) <= 0.05 * left.sum()
    # Halves, not stripes: each share is one piece.
    for number in (0, 1):
        own = territory_cells(labels, number)
        assert component(Grid(~np.isin(labels, [number])), next(iter(own))) == own


def test_a_failed_robot_takes_no_share_and_the_others_even_out() -> None:
    grid = load_map(MAPS_DIR / "room.txt")
    left = ~grid.blocked
    left[:, :10] = False  # covered already
    labels = share_out(grid, [(1, 2), None, (30, 15), (20, 5)], left)
    counts = np.bincount(labels[left], minlength=4)
    assert counts[1] == 0
    shares = counts[[0, 2, 3]]
    assert shares.sum() == left.sum()
    assert shares.max() - shares.min() <= 0.1 * left.sum()
