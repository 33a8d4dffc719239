"""The footprint rule: which points of a pixel grid a round robot may have its centre on.

A point is clear when no blocking pixel, taken as a square, comes closer
than the robot radius to it (one that only touches the disc does not
count).  :func:`footprint_free` answers it for every centre of a grid of
cells laid from the image's corner, in O(pixels) numpy work; the import
(:mod:`ccpp_tui.maps.occupancy`) cuts cells with it, and
:mod:`~ccpp_tui.floor.placement` tests every pixel's centre with it.
"""

from __future__ import annotations

import numpy as np

#: Pixels of the blocking mask handled at a time, which bounds the temporary arrays to a few
#: tens of MB.
_PIXELS_PER_CHUNK = 1 << 22


def footprint_free(
    blocking: np.ndarray,
    cell_px: float,
    radius_px: float,
    outside_blocks: bool,
    shape: tuple[int, int],
) -> np.ndarray:
    """Which cells the robot fits in: ``(rows, columns)`` bools, row 0 at the bottom.

    ``blocking`` is the ``(height, width)`` mask of pixels the robot must not
    touch, row 0 at the *bottom*.  Lengths are in pixels: cells are
    ``cell_px`` wide and laid from the lower-left corner, the robot is a disc
    of radius ``radius_px`` on a cell's centre.  A cell is free when no
    blocking pixel's square is closer than ``radius_px`` to its centre
    (``outside_blocks``: nor the space around the image).

    For each cell column the horizontal gap from the centre to the nearest
    blocking pixel of a pixel row comes from running maxima and minima of
    the blocking columns (O(pixels)); a cell then takes the least
    ``gap ** 2 + dy ** 2`` over the rows within reach, one row offset at a
    time across all cells at once.
    """
    columns, rows = shape
    width = blocking.shape[1]
    cx = (np.arange(columns) + 0.5) * cell_px
    cy = (np.arange(rows) + 0.5) * cell_px
    pixel_column = np.minimum(np.floor(cx).astype(np.intp), width - 1)
    lowest = np.floor(cy - radius_px).astype(np.intp)
    highest = np.floor(cy + radius_px).astype(np.intp)
    reach = int((highest - lowest).max()) + 1
    limit = radius_px * radius_px
    free = np.ones((rows, columns), dtype=bool)
    rows_per_chunk = max(1, int(_PIXELS_PER_CHUNK // (width * (cell_px + 2 * radius_px + 2))))
    for first in range(0, rows, rows_per_chunk):
        chunk = slice(first, min(rows, first + rows_per_chunk))
        base = int(lowest[chunk][0])
        stop = int(lowest[chunk][-1]) + reach
        gaps = _row_gaps(blocking, base, stop, pixel_column, cx, outside_blocks)
        centre_y = cy[chunk]
        for offset in range(reach):
            pixel_row = lowest[chunk] + offset
            dy = np.maximum(0.0, np.maximum(pixel_row - centre_y, centre_y - (pixel_row + 1)))
            reached = gaps[pixel_row - base] ** 2 + (dy * dy)[:, None] < limit
            free[chunk] &= ~reached
    return free


def _row_gaps(
    blocking: np.ndarray,
    start: int,
    stop: int,
    pixel_column: np.ndarray,
    cx: np.ndarray,
    outside_blocks: bool,
) -> np.ndarray:
    """For pixel rows ``start..stop-1`` (any may lie outside the image) and each cell column,
    the horizontal distance from the cell centre ``cx`` to the nearest blocking pixel square."""
    height, width = blocking.shape
    outside = 0.0 if outside_blocks else np.inf
    gaps = np.full((stop - start, len(cx)), outside)
    inside = slice(max(start, 0), min(stop, height))
    if inside.start >= inside.stop:
        return gaps
    band = blocking[inside]
    index = np.arange(width)
    # Last blocking column at or left of each column (-1: none), first at or right of it (width).
    left = np.maximum.accumulate(np.where(band, index, -1), axis=1)[:, pixel_column]
    right = np.minimum.accumulate(np.where(band, index, width)[:, ::-1], axis=1)[:, ::-1]
    right = right[:, pixel_column]
    # Without a blocking pixel, the gap runs to the image's edge (beyond it: outside).
    to_left = cx - (left + 1)
    to_right = right - cx
    if not outside_blocks:
        to_left = np.where(left < 0, np.inf, to_left)
        to_right = np.where(right >= width, np.inf, to_right)
    gaps[inside.start - start : inside.stop - start] = np.maximum(
        0.0, np.minimum(to_left, to_right)
    )
    return gaps
