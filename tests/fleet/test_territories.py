"""Territories: connected, disjoint, covering the component, each holding its start; balanced."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.fleet import choose_starts, divide, reachable
from ccpp_tui.fleet.territories import SIMPLE
from ccpp_tui.maps import load_map
from ccpp_tui.maps.grid import Cell, Grid
from tests.conftest import movingai_dir
from tests.fleet.helpers import component, is_connected, territory_cells
from tests.helpers import MAPS_DIR
from tests.strategies import grids


@given(grids(max_side=16), st.data())
def test_territories_divide_the_component(grid: Grid, data: st.DataObject) -> None:
    first = data.draw(st.sampled_from(list(grid.free_cells())))
    reach = component(grid, first)
    count = data.draw(st.integers(1, min(10, len(reach))))
    starts = choose_starts(grid, first, count)
    assert len(set(starts)) == count and set(starts) <= reach
    territories = divide(grid, starts)
    union: set[Cell] = set()
    for number, start in enumerate(starts):
        own = territory_cells(territories, number)
        assert start in own and is_connected(own)
        assert not own & union
        union |= own
    assert union == reach
    assert set(map(tuple, np.argwhere(territories == -1)[:, ::-1].tolist())) == (
        {(x, y) for y in range(grid.height) for x in range(grid.width)} - reach
    )


@given(st.integers(4, 24), st.integers(4, 24), st.data())
def test_targets_are_met_on_open_ground(width: int, height: int, data: st.DataObject) -> None:
    open_map = Grid.blank(width, height)
    # Starts far enough apart that none is hemmed in by the others' (which never move).
    count = data.draw(st.integers(1, min(6, width * height // 12)))
    starts = choose_starts(open_map, (0, 0), count)
    sizes = np.bincount(divide(open_map, starts).ravel(), minlength=count)
    # On open ground every territory can give and take cells: within a cell of the share.
    assert sizes.max() - sizes.min() <= 2


@pytest.mark.parametrize("name", ["maze-32-32-2.map", "den520d.map", "Paris_1_256.map"])
def test_even_territories_on_movingai_maps(name: str) -> None:
    folder = movingai_dir()
    if folder is None:
        pytest.skip("the MovingAI maps are not here")
    grid = load_map(folder / name)
    assert grid.effective_start is not None
    starts = choose_starts(grid, grid.effective_start, 8)
    territories = divide(grid, starts)
    sizes = np.bincount(territories[territories >= 0], minlength=8)
    assert sizes.max() - sizes.min() <= 0.02 * sizes.mean()
    for number in range(8):
        assert is_connected(territory_cells(territories, number))


def test_farthest_starts_spread_over_the_room() -> None:
    grid = load_map(MAPS_DIR / "room.txt")
    starts = choose_starts(grid, (1, 2), 3)
    # Robot 1 at the map's start, then the farthest corner, then the farthest from both.
    assert starts == [(1, 2), (38, 18), (38, 1)]


def test_the_simple_point_table() -> None:
    # Bits clockwise from north: N NE E SE S SW W NW.
    north, east, south, north_east = 1, 4, 16, 2
    assert SIMPLE[north]  # an end of the territory
    assert not SIMPLE[0]  # alone: nothing would be left joined to it
    assert not SIMPLE[north | south]  # a corridor: taking it splits the two ends
    assert SIMPLE[north | north_east | east]  # the corner closes round it
    assert not SIMPLE[north | east]
    assert SIMPLE[0xFF & ~north]  # inside but one: all joined round the ring
    grid = Grid.from_rows([".#.", "...", ".#."])
    assert reachable(grid, (0, 0)).all() == (not grid.blocked.any())
