"""What a tool sweeps along a path, and how close the path comes to blocked pixels.

A path is a polyline of floor-metre points (:class:`~ccpp_tui.floor.model.Floor`).
The tool is a disc of the tool width swept along it, so a pixel is swept
when its centre lies within half the tool width of the polyline;
``floor_covered`` is the share of the passable pixels swept.  The robot
touches a blocked pixel when the pixel, taken as a square, comes closer than
the robot radius to the polyline.

Both are exact and vectorised the same way: the polyline is cut into pieces
no longer than the reach, so that the pixels a piece reaches lie in a small
window of ``k x k`` pixels from its lower-left; each of the ``k * k`` window
offsets is then one numpy step over all pieces at once (O(pieces * k^2)).
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from ccpp_tui.floor.model import Floor


def pieces(points: np.ndarray, longest: float) -> tuple[np.ndarray, np.ndarray]:
    """The polyline ``points`` as segments ``(a, b)`` of at most ``longest``, each ``(m, 2)``.

    A polyline of one point is one segment of length 0.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(points) == 1:
        return points, points
    a, b, _ = split_segments(points[:-1], points[1:], longest)
    return a, b


def split_segments(
    starts: np.ndarray, ends: np.ndarray, longest: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Segments ``starts``-``ends`` cut into parts of at most ``longest``: ``(a, b, which)``,
    ``which`` the segment each part is of."""
    lengths = np.hypot(*(ends - starts).T)
    counts = np.maximum(1, np.ceil(lengths / longest)).astype(np.intp)
    which = np.repeat(np.arange(len(starts)), counts)
    # The k-th of n parts of a segment runs from k/n to (k+1)/n of the way.
    part = np.arange(len(which)) - np.repeat(np.cumsum(counts) - counts, counts)
    step = ((ends - starts) / counts[:, None])[which]
    a = starts[which] + step * part[:, None]
    return a, a + step, which


def _distance_to_segments(
    px: np.ndarray, py: np.ndarray, a: np.ndarray, b: np.ndarray
) -> np.ndarray:
    """Distance from points ``(px, py)`` to segments ``a``-``b`` (element-wise)."""
    dx, dy = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    length2 = dx * dx + dy * dy
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((px - a[:, 0]) * dx + (py - a[:, 1]) * dy) / length2
    t = np.where(length2 > 0, np.clip(t, 0.0, 1.0), 0.0)
    distance: np.ndarray = np.hypot(px - (a[:, 0] + t * dx), py - (a[:, 1] + t * dy))
    return distance


def _windows(a: np.ndarray, b: np.ndarray, reach: float) -> tuple[np.ndarray, np.ndarray, int]:
    """Each piece's window corner (lower-left pixel) and the window side, for ``reach`` pixels."""
    low = np.floor(np.minimum(a, b) - reach).astype(np.intp)
    side = math.ceil(float(np.max(np.abs(b - a), initial=0.0)) + 2 * reach) + 2
    return low[:, 0], low[:, 1], side


def window_pixels(
    x0: np.ndarray, y0: np.ndarray, side: int, shape: tuple[int, int]
) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """Each offset of the ``side`` x ``side`` windows from corners ``(x0, y0)``, one at a time:
    ``(column, row, inside, index)``, ``inside`` where the pixel is on the image, ``index``
    its flat index (0 where it is not)."""
    height, width = shape
    for dy in range(side):
        row = y0 + dy
        for dx in range(side):
            column = x0 + dx
            inside = (row >= 0) & (row < height) & (column >= 0) & (column < width)
            yield column, row, inside, np.where(inside, row * width + column, 0)


def swept_pixels(floor: Floor, points: np.ndarray, half_width: float) -> np.ndarray:
    """The ``(height, width)`` mask of pixels whose centre lies within ``half_width`` of the path.

    ``points`` in floor metres, ``half_width`` in metres; row 0 at the bottom.
    """
    return swept_by_paths(floor, [points], half_width)


def swept_by_paths(floor: Floor, paths: list[np.ndarray], half_width: float) -> np.ndarray:
    """The pixels :func:`swept_pixels` marks for any of the polylines ``paths``, in one sweep."""
    height, width = floor.shape
    swept = np.zeros(height * width, dtype=bool)
    if not paths:
        return swept.reshape(height, width)
    reach = half_width / floor.resolution
    parts = [pieces(np.asarray(points) / floor.resolution, max(reach, 1.0)) for points in paths]
    a = np.concatenate([start for start, _ in parts])
    b = np.concatenate([end for _, end in parts])
    x0, y0, side = _windows(a, b, reach)
    for column, row, inside, index in window_pixels(x0, y0, side, floor.shape):
        near = _distance_to_segments(column + 0.5, row + 0.5, a, b) <= reach
        swept[index[inside & near]] = True
    return swept.reshape(height, width)


def floor_covered(floor: Floor, points: np.ndarray, tool_width: float) -> float:
    """The share of the floor's passable pixels swept by a tool ``tool_width`` wide along the path.

    1.0 for a floor without a passable pixel.
    """
    total = floor.free_pixels
    if total == 0:
        return 1.0
    swept = swept_pixels(floor, points, tool_width / 2)
    return int(np.count_nonzero(swept & floor.passable)) / total


def touched_pixels(floor: Floor, points: np.ndarray, radius: float) -> np.ndarray:
    """The mask of blocking pixels whose square comes closer than ``radius`` to the path.

    A pixel exactly at ``radius`` (to a part in 10^9) only touches the robot's
    outline and is not counted, as in the footprint rule.  The space around the image is not
    pixels: :func:`clear_of_border` checks it.
    """
    height, width = floor.shape
    blocking = ~floor.passable.reshape(-1)
    touched = np.zeros(height * width, dtype=bool)
    # A hair less than the radius, as the footprint rule: a cell centre laid exactly at the
    # radius from a wall must not count as a touch through a rounding error of the division.
    reach = radius / floor.resolution * (1 - 1e-9)
    a, b = pieces(np.asarray(points) / floor.resolution, max(reach, 1.0))
    x0, y0, side = _windows(a, b, reach + 1)
    for column, row, inside, index in window_pixels(x0, y0, side, floor.shape):
        candidate = inside & blocking[index]
        if not candidate.any():
            continue
        near = square_distance(column[candidate], row[candidate], a[candidate], b[candidate])
        touched[index[candidate][near < reach]] = True
    return touched.reshape(height, width)


def square_distance(
    column: np.ndarray, row: np.ndarray, a: np.ndarray, b: np.ndarray
) -> np.ndarray:
    """Distance from the unit squares at ``(column, row)`` to segments ``a``-``b``, 0 if they meet.

    Apart, two convex shapes are nearest at a corner of one and a side of the
    other: a square corner to the segment, or a segment end to the square.
    They meet when the segment's box overlaps the square and the square's
    corners are not all on one side of the segment's line.
    """
    corners = [(column + cx, row + cy) for cx in (0, 1) for cy in (0, 1)]
    nearest = np.minimum.reduce([_distance_to_segments(x, y, a, b) for x, y in corners])
    for end in (a, b):
        gap_x = np.maximum(0.0, np.maximum(column - end[:, 0], end[:, 0] - (column + 1)))
        gap_y = np.maximum(0.0, np.maximum(row - end[:, 1], end[:, 1] - (row + 1)))
        nearest = np.minimum(nearest, np.hypot(gap_x, gap_y))
    dx, dy = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    sides = np.stack([(x - a[:, 0]) * dy - (y - a[:, 1]) * dx for x, y in corners])
    straddles = (sides.min(axis=0) <= 0) & (sides.max(axis=0) >= 0)
    overlaps = (
        (np.minimum(a[:, 0], b[:, 0]) <= column + 1)
        & (np.maximum(a[:, 0], b[:, 0]) >= column)
        & (np.minimum(a[:, 1], b[:, 1]) <= row + 1)
        & (np.maximum(a[:, 1], b[:, 1]) >= row)
    )
    return np.where(straddles & overlaps, 0.0, nearest)


def clear_of_border(floor: Floor, points: np.ndarray, radius: float) -> bool:
    """Whether the path keeps ``radius`` from the image's border, when the space around blocks.

    Every point of a polyline lies between its vertices' extremes, so the vertices decide.
    """
    if not floor.outside_blocks:
        return True
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    width, height = floor.size
    return bool(
        np.all(points >= radius)
        and np.all(points[:, 0] <= width - radius)
        and np.all(points[:, 1] <= height - radius)
    )


def near_marked(floor: Floor, marked: np.ndarray, points: np.ndarray, radius: float) -> np.ndarray:
    """For each floor-metre point, whether a ``marked`` pixel's centre lies within ``radius``."""
    flat = marked.reshape(-1)
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2) / floor.resolution
    reach = radius / floor.resolution
    x0, y0, side = _windows(points, points, reach)
    found = np.zeros(len(points), dtype=bool)
    for column, row, inside, index in window_pixels(x0, y0, side, floor.shape):
        candidate = inside & flat[index] & ~found
        gap = np.hypot(column + 0.5 - points[:, 0], row + 0.5 - points[:, 1])
        found |= candidate & (gap <= reach)
    return found
