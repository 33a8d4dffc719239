"""A map as one flat, wall-padded array of cell states, which every path planner plans on.

Every planner beside the paper's walks the same representation: the map with
a one-cell wall border, row by row from the bottom, so that a cell's
neighbours are ``index + offset`` with no bounds checks (north is ``+ width +
2``).  :attr:`FlatMap.initial` holds the states before planning as bytes:
:data:`FREE` (0) for a free cell not yet covered, :data:`COVERED` (1) for
one covered before the plan, :data:`BLOCKED` (2) for obstacles and the
border.  The compiled walks (:mod:`.flat_kernel` and the planners' kernels)
work on :meth:`FlatMap.initial_states`, the same as one int64 array with
:data:`WALL` (-1) for walls, in which they write :data:`COVERED` and the
backtracking searches' stamps.
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner.flat_kernel import BLOCKED, COVERED, FREE, WALL, fill

__all__ = ["BLOCKED", "COVERED", "DIRECTION_STEPS", "FREE", "WALL", "FlatMap"]

#: (dx, dy) of each direction letter; north is y + 1.
DIRECTION_STEPS = {"N": (0, 1), "S": (0, -1), "E": (1, 0), "W": (-1, 0)}


class FlatMap:
    """``grid`` padded with a wall border, as flat state arrays."""

    def __init__(self, grid: Grid, covered: np.ndarray | None = None) -> None:
        """``covered``: an optional (height, width) mask of cells covered before the plan."""
        self.grid = grid
        width, height = grid.size
        self.pw = pw = width + 2
        self.size = pw * (height + 2)
        padded = np.full((height + 2, pw), BLOCKED, dtype=np.uint8)
        inner = padded[1:-1, 1:-1]
        inner[~grid.blocked] = FREE
        if covered is not None:
            inner[np.asarray(covered, dtype=bool) & ~grid.blocked] = COVERED
        self.initial = padded
        #: cells reached by searches so far
        self.searched = 0

    def initial_states(self) -> np.ndarray:
        """The states before planning as a new flat int64 array (:data:`WALL` for walls)."""
        states = self.initial.ravel().astype(np.int64)
        states[states == BLOCKED] = WALL
        return states

    def offset(self, direction: str) -> int:
        dx, dy = DIRECTION_STEPS[direction]
        return dx + dy * self.pw

    def offsets(self, order: str) -> tuple[int, ...]:
        return tuple(self.offset(d) for d in order)

    def index(self, cell: Cell) -> int:
        return (cell[1] + 1) * self.pw + cell[0] + 1

    def cell(self, index: int) -> Cell:
        y, x = divmod(index, self.pw)
        return (x - 1, y - 1)

    def reachable_mask(self, origin: int) -> np.ndarray:
        """The (height, width) mask of free cells 4-connected to ``origin``."""
        mask: np.ndarray = self.reachable_flags(origin).reshape(self.initial.shape)
        return mask[1:-1, 1:-1]

    def reachable_flags(self, origin: int) -> np.ndarray:
        """A flat bool array, True on each passable cell 4-connected to ``origin``."""
        passable = self.initial.ravel() != BLOCKED
        unreached = passable.view(np.uint8).copy()
        fill(unreached, origin, self.pw)
        flags: np.ndarray = passable & (unreached == 0)
        return flags

    def path_xy(self, indices: list[int]) -> np.ndarray:
        """Flat indices as an (n, 2) int array of ``(x, y)``."""
        flat = np.fromiter(indices, dtype=np.intp, count=len(indices))
        y, x = np.divmod(flat, self.pw)
        return np.stack([x - 1, y - 1], axis=1)
