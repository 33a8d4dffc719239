"""Hypothesis strategies for maps, shared by the property tests."""

from __future__ import annotations

from itertools import permutations

import numpy as np
from hypothesis import strategies as st

from ccpp_tui.maps.grid import Cell, Grid

ORDERS = ["".join(p) for p in permutations("NSEW")]


@st.composite
def grids(draw: st.DrawFn, max_side: int = 9) -> Grid:
    """A random map with at least one free cell, obstacles of any density."""
    width = draw(st.integers(1, max_side))
    height = draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4, 0.6]))
    seed = draw(st.integers(0, 2**32 - 1))
    blocked = np.random.default_rng(seed).random((height, width)) < density
    if blocked.all():
        blocked[draw(st.integers(0, height - 1)), draw(st.integers(0, width - 1))] = False
    return Grid(blocked)


@st.composite
def grids_with_start(draw: st.DrawFn, max_side: int = 9) -> tuple[Grid, Cell, str]:
    """A random map, a random free start cell on it, and a random direction order."""
    grid = draw(grids(max_side))
    start = draw(st.sampled_from(list(grid.free_cells())))
    return grid, start, draw(st.sampled_from(ORDERS))
