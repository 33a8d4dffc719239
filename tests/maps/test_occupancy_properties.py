"""Property tests of the footprint rule on random images and parameters."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.maps.occupancy import (
    footprint_free,
    free_area_covered,
    grid_shape,
    largest_region_start,
)

#: Slack for the float comparison at exactly the robot radius.
EPSILON = 1e-9


@st.composite
def footprint_cases(
    draw: st.DrawFn, exact_cells: bool = False
) -> tuple[np.ndarray, float, float, bool]:
    """A random blocking mask (row 0 at the bottom), cell size and radius in pixels."""
    height = draw(st.integers(1, 40))
    width = draw(st.integers(1, 40))
    density = draw(st.sampled_from([0.0, 0.01, 0.05, 0.2, 0.5]))
    seed = draw(st.integers(0, 2**32 - 1))
    blocking = np.random.default_rng(seed).random((height, width)) < density
    # exact_cells: eighths of a pixel are exact in binary, so no pixel centre is a rounding
    # away from a cell edge (where a count of centres would depend on the last bit).
    cell_px = draw(st.integers(8, 64)) / 8 if exact_cells else draw(st.floats(1.0, 8.0))
    radius_px = draw(st.floats(0.05, 1.5)) * cell_px
    return blocking, cell_px, radius_px, draw(st.booleans())


def nearest_blocking(blocking: np.ndarray, cx: float, cy: float, outside_blocks: bool) -> float:
    """Distance from ``(cx, cy)`` px to the nearest blocking pixel square, by brute force."""
    ys, xs = np.nonzero(blocking)
    dx = np.maximum(0, np.maximum(xs - cx, cx - (xs + 1)))
    dy = np.maximum(0, np.maximum(ys - cy, cy - (ys + 1)))
    nearest = float(np.hypot(dx, dy).min()) if len(xs) else np.inf
    if outside_blocks:
        height, width = blocking.shape
        nearest = min(nearest, cx, cy, width - cx, height - cy)
    return nearest


@given(footprint_cases())
def test_no_blocking_pixel_comes_within_the_radius_of_a_free_cell(
    case: tuple[np.ndarray, float, float, bool],
) -> None:
    blocking, cell_px, radius_px, outside_blocks = case
    height, width = blocking.shape
    shape = grid_shape((width, height), 1 / cell_px)
    if min(shape) < 1:
        return
    free = footprint_free(blocking, cell_px, radius_px, outside_blocks, shape)
    assert free.shape == (shape[1], shape[0])
    for row in range(shape[1]):
        for column in range(shape[0]):
            gap = nearest_blocking(
                blocking, (column + 0.5) * cell_px, (row + 0.5) * cell_px, outside_blocks
            )
            if free[row, column]:
                assert gap >= radius_px - EPSILON, (column, row, gap)
            else:  # and no cell is blocked without a reason
                assert gap < radius_px + EPSILON, (column, row, gap)


@given(footprint_cases(exact_cells=True))
def test_free_area_covered_is_the_share_of_passable_pixel_centres_in_free_cells(
    case: tuple[np.ndarray, float, float, bool],
) -> None:
    blocking, cell_px, radius_px, outside_blocks = case
    height, width = blocking.shape
    shape = grid_shape((width, height), 1 / cell_px)
    if min(shape) < 1:
        return
    free = footprint_free(blocking, cell_px, radius_px, outside_blocks, shape)
    passable = ~blocking
    ys, xs = np.nonzero(passable)
    column, row = np.floor((xs + 0.5) / cell_px).astype(int), np.floor((ys + 0.5) / cell_px)
    row = row.astype(int)
    inside = (column < shape[0]) & (row < shape[1])
    hits = np.count_nonzero(free[row[inside], column[inside]])
    expected = hits / len(xs) if len(xs) else 1.0
    assert free_area_covered(passable, free, cell_px) == expected


def regions(free: np.ndarray) -> list[set[tuple[int, int]]]:
    """The 4-connected regions of free cells, by a plain flood fill."""
    rows, columns = free.shape
    seen: set[tuple[int, int]] = set()
    found = []
    for y in range(rows):
        for x in range(columns):
            if not free[y, x] or (x, y) in seen:
                continue
            region, stack = {(x, y)}, [(x, y)]
            while stack:
                cx, cy = stack.pop()
                for nx, ny in ((cx + 1, cy), (cx - 1, cy), (cx, cy + 1), (cx, cy - 1)):
                    inside = 0 <= nx < columns and 0 <= ny < rows
                    if inside and free[ny, nx] and (nx, ny) not in region:
                        region.add((nx, ny))
                        stack.append((nx, ny))
            seen |= region
            found.append(region)
    return found


@given(st.integers(1, 25), st.integers(1, 25), st.floats(0.2, 0.8), st.integers(0, 2**32 - 1))
def test_the_start_is_the_lowest_left_cell_of_the_largest_region(
    width: int, height: int, density: float, seed: int
) -> None:
    free = np.random.default_rng(seed).random((height, width)) > density
    if not free.any():
        free[0, 0] = True
    start = largest_region_start(free)
    found = regions(free)
    largest = max(len(region) for region in found)
    # Regions in the order of their lowest, then leftmost cell: the first of the largest wins.
    winner = next(region for region in found if len(region) == largest)
    assert start in winner
    assert start == min(winner, key=lambda cell: (cell[1], cell[0]))


#: A whole 4 x 2 binary PGM, cut and damaged at random below.
GOOD_PGM = b"P5\n4 2\n255\n" + bytes([0, 255, 254, 205, 255, 0, 100, 255])


@given(
    st.integers(0, len(GOOD_PGM)),
    st.lists(st.tuples(st.integers(0, len(GOOD_PGM) - 1), st.integers(0, 255)), max_size=4),
)
def test_a_cut_or_damaged_image_is_a_grid_or_one_map_error(
    cut: int, changes: list[tuple[int, int]]
) -> None:
    import tempfile
    from pathlib import Path

    from ccpp_tui.errors import MapError
    from ccpp_tui.maps.load import load_map
    from ccpp_tui.maps.occupancy import ImportSettings

    data = bytearray(GOOD_PGM)
    for index, value in changes:
        data[index] = value
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "damaged.pgm"
        path.write_bytes(bytes(data[:cut]))
        try:
            load_map(path, ImportSettings(cell_size=0.1, resolution=0.1, unknown_free=True))
        except MapError as error:
            assert "\n" not in str(error) and str(error).startswith(str(path))
