"""The map model: a known 2D grid of free and obstacle cells.

Coordinates follow the figures of Gajjar et al.: ``x`` is the column from the
left and ``y`` the row from the bottom, both from 0.  The boolean array
``blocked`` is indexed ``blocked[y, x]``, so row 0 of the array is the bottom
row of the map (the *last* line of a text map file).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from ccpp_tui.floor.model import Floor

Cell = tuple[int, int]

#: The largest width or height a map may have.  4096x4096 is 16.7 M cells,
#: about the most the planner's flat arrays handle in a few hundred MB.
MAX_SIDE = 4096


@dataclass(frozen=True)
class MapFrame:
    """Where a grid lies in a map's metric frame (ROS ``map``, say).

    ``origin_x``, ``origin_y`` and ``yaw`` are the pose of the lower-left
    corner of cell (0, 0), as a ROS map YAML's ``origin: [x, y, yaw]`` is of
    its lower-left pixel; the grid's x axis points along ``yaw``.  Cells are
    squares of ``cell_size`` metres.  ``free_area_covered`` is the fraction
    of the source image's free area that the free cells covered when the map
    was imported (``None`` when not measured).  ``floor`` is the image's
    pixels under the grid, for the edge passes and ``floor_covered``
    (``None`` for a grid that was not cut from an image).  ``angle`` is the
    grid's turn from the image's rows in degrees (``--grid-angle``), already
    part of ``yaw``.
    """

    origin_x: float
    origin_y: float
    yaw: float
    cell_size: float
    free_area_covered: float | None = None
    floor: Floor | None = field(default=None, compare=False, repr=False)
    angle: float = 0.0

    def centres(self, cells: np.ndarray) -> np.ndarray:
        """Map-frame ``(x, y)`` metres of the centres of ``(n, 2)`` grid cells ``(x, y)``."""
        return self.points(np.asarray(cells, dtype=np.float64) + 0.5)

    def points(self, grid_xy: np.ndarray) -> np.ndarray:
        """Map-frame metres of ``(n, 2)`` points in cell units (``(0, 0)`` is the grid's corner)."""
        local = np.asarray(grid_xy, dtype=np.float64) * self.cell_size
        cos, sin = math.cos(self.yaw), math.sin(self.yaw)
        x = self.origin_x + local[:, 0] * cos - local[:, 1] * sin
        y = self.origin_y + local[:, 0] * sin + local[:, 1] * cos
        return np.column_stack((x, y))

    def headings(self, steps: np.ndarray) -> np.ndarray:
        """Map-frame yaw in radians, in (-pi, pi], of ``(n, 2)`` grid steps ``(dx, dy)``."""
        steps = np.asarray(steps, dtype=np.float64).reshape(-1, 2)
        yaw = np.arctan2(steps[:, 1], steps[:, 0]) + self.yaw
        # atan2 of the rotated unit vector folds the sum back into (-pi, pi].
        return np.arctan2(np.sin(yaw), np.cos(yaw))

    def to_json(self) -> dict[str, object]:
        """``{"origin": [x, y, yaw], "cell_size": m, "angle": degrees}``, as ``plan --json``
        reports it (``angle`` only for a grid cut from an image)."""
        data: dict[str, object] = {
            "origin": [self.origin_x, self.origin_y, self.yaw],
            "cell_size": self.cell_size,
        }
        if self.floor is not None:
            data["angle"] = self.angle
        return data


@dataclass(eq=False)
class Grid:
    """A rectangular map: obstacle mask, optional explicit start, comments.

    ``start`` is the start cell written in the file (``S``) or set by the
    user; when it is ``None`` the planner starts on :meth:`default_start`.
    ``comments`` are the map file's comment lines (without the leading
    ``;``), kept so that an edit-and-save does not lose them.  ``frame`` is
    the metric frame of a map imported from an occupancy image (``None``
    for the text formats, which hold none).
    """

    blocked: np.ndarray
    start: Cell | None = None
    comments: list[str] = field(default_factory=list)
    frame: MapFrame | None = None

    def __post_init__(self) -> None:
        self.blocked = np.asarray(self.blocked, dtype=bool)
        if self.blocked.ndim != 2 or 0 in self.blocked.shape:
            raise ValueError(
                f"blocked must be a non-empty 2D array, got shape {self.blocked.shape}"
            )

    @classmethod
    def blank(cls, width: int, height: int) -> Grid:
        """An all-free map of the given size."""
        return cls(np.zeros((height, width), dtype=bool))

    @classmethod
    def from_rows(cls, rows: list[str], start: Cell | None = None) -> Grid:
        """Build a map from rows written top line first, ``#`` for an obstacle.

        A convenience for tests and scripts: ``Grid.from_rows(["..#", "..."])``.
        An ``S`` in the rows sets the start.
        """
        height = len(rows)
        blocked = np.array([[ch == "#" for ch in row] for row in reversed(rows)], dtype=bool)
        for line_index, row in enumerate(rows):
            column = row.find("S")
            if column >= 0:
                start = (column, height - 1 - line_index)
        return cls(blocked, start)

    @property
    def width(self) -> int:
        return int(self.blocked.shape[1])

    @property
    def height(self) -> int:
        return int(self.blocked.shape[0])

    @property
    def size(self) -> tuple[int, int]:
        """``(width, height)``."""
        return self.width, self.height

    def in_bounds(self, x: int, y: int) -> bool:
        return 0 <= x < self.width and 0 <= y < self.height

    def is_free(self, x: int, y: int) -> bool:
        """True for a free cell inside the map; outside the map counts as wall."""
        return self.in_bounds(x, y) and not self.blocked[y, x]

    @property
    def free_count(self) -> int:
        return int(self.blocked.size - np.count_nonzero(self.blocked))

    def free_cells(self) -> Iterator[Cell]:
        """Free cells in row-major order from the bottom-left."""
        ys, xs = np.nonzero(~self.blocked)
        for y, x in zip(ys.tolist(), xs.tolist(), strict=True):
            yield (x, y)

    def default_start(self) -> Cell | None:
        """The lowest, then leftmost, free cell; ``None`` if there is none."""
        # The first False in C order, without listing every free cell (which
        # took seconds on a 4096x4096 map at each mode change).
        first = int(np.argmin(self.blocked, axis=None)) if self.blocked.size else 0
        if not self.blocked.size or self.blocked.flat[first]:
            return None
        y, x = divmod(first, self.blocked.shape[1])
        return (x, y)

    @property
    def effective_start(self) -> Cell | None:
        """The explicit start if it is a free cell, else the default start."""
        if self.start is not None and self.is_free(*self.start):
            return self.start
        return self.default_start()

    def copy(self) -> Grid:
        return Grid(self.blocked.copy(), self.start, list(self.comments), self.frame)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Grid):
            return NotImplemented
        return (
            self.blocked.shape == other.blocked.shape
            and bool(np.array_equal(self.blocked, other.blocked))
            and self.start == other.start
        )

    def __repr__(self) -> str:
        return f"Grid({self.width}x{self.height}, free={self.free_count}, start={self.start})"
