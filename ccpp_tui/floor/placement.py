"""Where the grid lies on the floor, and which of its cells the robot may use.

An imported grid is laid from the image's corner along its rows (today's
placement) unless ``--grid-angle`` or ``--grid-offset`` say otherwise: a
grid turned by an angle, its lines shifted by a part of a cell, or the
placement that covers the most free floor (:func:`best_placement`).

A cell is usable when the robot fits on its centre *and* can drive from it
to the middle of each of its four sides without touching a blocking pixel:
then a move between two usable neighbours (centre, shared side's middle,
centre) keeps the robot radius everywhere, which the centres alone do not
promise (a speck of dirt between two cells can come within the radius of
the move's middle while both centres are clear of it).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ccpp_tui.floor.footprint import footprint_free
from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.sweep import split_segments, square_distance, window_pixels


def segments_clear(floor: Floor, a: np.ndarray, b: np.ndarray, radius: float) -> np.ndarray:
    """Which floor-metre segments ``a``-``b`` (each ``(n, 2)``) keep ``radius`` from blocking.

    Clear: no blocking pixel square closer than ``radius``, and (when the
    space around the image blocks) both ends at least ``radius`` inside it.
    A window of pixels round each segment is tested one offset at a time
    across all segments, only where the pixel blocks.
    """
    res = floor.resolution
    a = np.asarray(a, dtype=np.float64).reshape(-1, 2) / res
    b = np.asarray(b, dtype=np.float64).reshape(-1, 2) / res
    height, width = floor.shape
    blocking = ~floor.passable.reshape(-1)
    # A hair less than the radius: at exactly the radius a pixel only touches the robot's
    # outline (as in the footprint rule), and the division must not make it a touch.
    reach = radius / res * (1 - 1e-9)
    # Long segments in parts of a few radii, so that every window stays small.
    count = len(a)
    a, b, which = split_segments(a, b, max(2 * reach, 4.0))
    clear = np.ones(len(a), dtype=bool)
    if floor.outside_blocks:
        for end in (a, b):
            clear &= (end[:, 0] >= reach) & (end[:, 0] <= width - reach)
            clear &= (end[:, 1] >= reach) & (end[:, 1] <= height - reach)
    low = np.floor(np.minimum(a, b) - reach - 1).astype(np.intp)
    side = math.ceil(float(np.max(np.abs(b - a), initial=0.0)) + 2 * reach) + 3
    for column, row, inside, index in window_pixels(low[:, 0], low[:, 1], side, floor.shape):
        candidate = np.flatnonzero(inside & blocking[index] & clear)
        if len(candidate) == 0:
            continue
        gap = square_distance(column[candidate], row[candidate], a[candidate], b[candidate])
        clear[candidate[gap < reach]] = False
    segment_clear: np.ndarray = np.ones(count, dtype=bool)
    np.logical_and.at(segment_clear, which, clear)
    return segment_clear


CentreOf = Callable[[np.ndarray, np.ndarray], np.ndarray]


def without_touching_moves(
    floor: Floor, free: np.ndarray, centre_of: CentreOf, suspects: np.ndarray
) -> np.ndarray:
    """``free`` with the cells blocked whose half of a move to a free neighbour touches.

    ``free`` is ``(rows, columns)``; ``centre_of(xs, ys)`` gives the ``(n, 2)``
    floor-metre centres of cells; ``suspects`` the cells that may fail (the
    others are known clear).  A move runs from one centre through the middle
    of the shared side to the other; each cell whose half of it comes
    within the robot radius is blocked, so no move left touches.
    """
    kept = free.copy()
    for shift in ((0, 1), (1, 0)):  # east and north neighbours
        dy, dx = shift
        rows, columns = free.shape
        first = free[: rows - dy, : columns - dx] & free[dy:, dx:]
        first &= suspects[: rows - dy, : columns - dx] | suspects[dy:, dx:]
        ys, xs = np.nonzero(first)
        if len(ys) == 0:
            continue
        here = centre_of(xs, ys)
        there = centre_of(xs + dx, ys + dy)
        middle = (here + there) / 2
        radius = floor.robot_radius
        kept[ys, xs] &= segments_clear(floor, here, middle, radius)
        kept[ys + dy, xs + dx] &= segments_clear(floor, middle, there, radius)
    result: np.ndarray = kept
    return result


# -- laying the grid ---------------------------------------------------------

#: Angles ``auto`` tries, in degrees (a square grid repeats every 90): 7.5 degree steps.
AUTO_ANGLES = tuple(7.5 * k for k in range(12))
#: Offsets ``auto`` tries along each grid axis, in cells.
AUTO_OFFSETS = (0.0, 1 / 3, 2 / 3)
#: Candidates whose cells cover less than this share of the floor below the best lose.
AUTO_TIE = 0.001
#: The best candidates by the quick score that are laid exactly, the best of them chosen.
EXACT_TRIES = 3
#: Every this many pixels each way are counted when candidates are scored.
_SCORE_STRIDE = 2


@dataclass(frozen=True)
class Placement:
    """A grid on the floor: its x axis ``angle`` radians from the image's rows, the floor-metre
    ``corner`` of cell (0, 0), and its size in cells."""

    angle: float
    corner: tuple[float, float]
    columns: int
    rows: int
    cell_size: float

    @property
    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        """The grid's x and y axes as unit vectors in floor metres."""
        cos, sin = math.cos(self.angle), math.sin(self.angle)
        return np.array([cos, sin]), np.array([-sin, cos])

    def centres(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """Floor metres of the centres of cells ``(xs, ys)``."""
        u, v = self.axes
        grid = np.column_stack((np.asarray(xs) + 0.5, np.asarray(ys) + 0.5)) * self.cell_size
        centres: np.ndarray = np.asarray(self.corner) + grid[:, :1] * u + grid[:, 1:] * v
        return centres

    def cells_of(self, points: np.ndarray) -> np.ndarray:
        """The ``(n, 2)`` cells ``(x, y)`` floor-metre points fall in (any may be off the grid)."""
        u, v = self.axes
        local = np.asarray(points, dtype=np.float64) - np.asarray(self.corner)
        grid = np.column_stack((local @ u, local @ v)) / self.cell_size
        cells: np.ndarray = np.floor(grid).astype(np.intp)
        return cells


def lay(floor: Floor, cell_size: float, angle: float, offset: tuple[float, float]) -> Placement:
    """The grid at ``angle`` radians whose lines pass ``offset`` metres (along its own axes)
    from the image's corner, just large enough to hold the whole image."""
    cos, sin = math.cos(angle), math.sin(angle)
    width, height = floor.size
    corners = np.array([[0, 0], [width, 0], [0, height], [width, height]], dtype=np.float64)
    along = corners @ np.array([cos, sin])
    across = corners @ np.array([-sin, cos])
    # A hair of slack so that 100 px of 0.05 m make 20 cells of 0.25 m, not 21.
    first_x = math.floor((along.min() - offset[0]) / cell_size + 1e-9)
    first_y = math.floor((across.min() - offset[1]) / cell_size + 1e-9)
    low_x = offset[0] + first_x * cell_size
    low_y = offset[1] + first_y * cell_size
    columns = max(1, math.ceil((along.max() - low_x) / cell_size - 1e-9))
    rows = max(1, math.ceil((across.max() - low_y) / cell_size - 1e-9))
    corner = (low_x * cos - low_y * sin, low_x * sin + low_y * cos)
    return Placement(angle, corner, columns, rows, cell_size)


def free_cells(floor: Floor, placement: Placement) -> np.ndarray:
    """The ``(rows, columns)`` cells the robot may use, row 0 at the bottom: its centre keeps the
    robot radius from every blocking pixel (and the image's border when the space around it
    blocks), and so does its half of every move to a free neighbour."""
    ys, xs = np.mgrid[0 : placement.rows, 0 : placement.columns]
    centres = placement.centres(xs.ravel(), ys.ravel())
    radius = floor.robot_radius
    free = segments_clear(floor, centres, centres, radius).reshape(xs.shape)
    # The pixel round each centre, clear by half a cell more (and a pixel for the pixel's
    # size): the cells that may fail the move test.
    far = pixels_clear(floor, radius + placement.cell_size / 2 + floor.resolution)
    pixel = np.floor(centres / floor.resolution).astype(np.intp)
    height, width = floor.shape
    on_image = (pixel[:, 0] >= 0) & (pixel[:, 0] < width) & (pixel[:, 1] >= 0)
    on_image &= pixel[:, 1] < height
    safe = np.zeros(len(centres), dtype=bool)
    safe[on_image] = far[pixel[on_image, 1], pixel[on_image, 0]]
    suspects = free & ~safe.reshape(xs.shape)
    return without_touching_moves(floor, free, placement.centres, suspects)


def pixels_clear(floor: Floor, radius: float) -> np.ndarray:
    """The mask of pixels whose centre keeps ``radius`` from every blocking pixel (and the
    border when the space around blocks): the footprint rule with a cell a pixel."""
    height, width = floor.shape
    return footprint_free(
        ~floor.passable, 1.0, radius / floor.resolution, floor.outside_blocks, (width, height)
    )


def covered_share(floor: Floor, placement: Placement, free: np.ndarray) -> float:
    """The share of passable pixels whose centre lies in a free cell (1.0 without any)."""
    ys, xs = np.nonzero(floor.passable)
    if len(ys) == 0:
        return 1.0
    centres = (np.column_stack((xs, ys)) + 0.5) * floor.resolution
    return int(np.count_nonzero(_in_free_cells(placement, free, centres))) / len(ys)


def _in_free_cells(placement: Placement, free: np.ndarray, points: np.ndarray) -> np.ndarray:
    cells = placement.cells_of(points)
    rows, columns = free.shape
    on_grid = (cells[:, 0] >= 0) & (cells[:, 0] < columns) & (cells[:, 1] >= 0)
    on_grid &= cells[:, 1] < rows
    inside = np.zeros(len(points), dtype=bool)
    inside[on_grid] = free[cells[on_grid, 1], cells[on_grid, 0]]
    return inside


def best_placement(
    floor: Floor,
    cell_size: float,
    angles: tuple[float, ...] | None = None,
    offsets: tuple[float, float] | None = None,
) -> Placement:
    """The placement whose cells cover the most free floor, ties to the fewest cells (the
    shorter drive), as Fields2Cover's brute-force swath generator tries angles.

    ``angles`` in degrees (default :data:`AUTO_ANGLES`); ``offsets`` fixed metres, or ``None``
    to try :data:`AUTO_OFFSETS` along each axis.  Candidates are scored on every
    :data:`_SCORE_STRIDE`-th pixel each way by whether its cell's centre is clear (the move
    test of :func:`free_cells` left out, and only centres near the limit tested exactly);
    the :data:`EXACT_TRIES` best are then laid exactly and the best of those taken.
    """
    radius = floor.robot_radius
    # A point in a pixel lies at most 0.71 pixels from its centre: a pixel clear by a pixel
    # more than the radius holds only clear points, one not clear by a pixel less none.
    surely = pixels_clear(floor, radius + floor.resolution)
    maybe = pixels_clear(floor, max(0.0, radius - floor.resolution))
    ys, xs = np.nonzero(floor.passable[::_SCORE_STRIDE, ::_SCORE_STRIDE])
    points = (np.column_stack((xs, ys)) * _SCORE_STRIDE + 0.5) * floor.resolution
    height, width = floor.shape
    tries = [
        (math.radians(degrees), offset)
        for degrees in (AUTO_ANGLES if angles is None else angles)
        for offset in (
            [(a * cell_size, b * cell_size) for a in AUTO_OFFSETS for b in AUTO_OFFSETS]
            if offsets is None
            else [offsets]
        )
    ]
    scored = []
    for angle, offset in tries:
        placement = lay(floor, cell_size, angle, offset)
        grid_ys, grid_xs = np.mgrid[0 : placement.rows, 0 : placement.columns]
        centres = placement.centres(grid_xs.ravel(), grid_ys.ravel())
        pixel = np.floor(centres / floor.resolution).astype(np.intp)
        on_image = (pixel[:, 0] >= 0) & (pixel[:, 0] < width) & (pixel[:, 1] >= 0)
        on_image &= pixel[:, 1] < height
        sure = np.zeros(len(centres), dtype=bool)
        sure[on_image] = surely[pixel[on_image, 1], pixel[on_image, 0]]
        unsure = np.zeros(len(centres), dtype=bool)
        unsure[on_image] = maybe[pixel[on_image, 1], pixel[on_image, 0]]
        unsure &= ~sure
        clear = sure
        clear[unsure] = segments_clear(floor, centres[unsure], centres[unsure], radius)
        # Every image point lies on the grid (lay makes it so).
        cells = placement.cells_of(points)
        covered = int(np.count_nonzero(clear[cells[:, 1] * placement.columns + cells[:, 0]]))
        scored.append((covered, int(np.count_nonzero(clear)), placement))
    scored.sort(key=lambda entry: (-entry[0], entry[1]))
    exact = []
    for _, _, placement in scored[:EXACT_TRIES]:
        free = free_cells(floor, placement)
        exact.append(
            (covered_share(floor, placement, free), int(np.count_nonzero(free)), placement)
        )
    best = max(share for share, _, _ in exact)
    tied = [entry for entry in exact if entry[0] >= best - AUTO_TIE]
    return min(tied, key=lambda entry: entry[1])[2]
