"""The trail of a coverage path: which way the robot left each cell, and how often it came.

The paper's Figure 5 draws a coverage run as one arrow per cell, pointing to
the next cell, with a double arrow on a cell the robot passed twice.  A
:class:`Trail` keeps exactly that per cell, as numpy arrays a view can slice
a row at a time:

* ``exits[y, x]``: the direction of the latest move out of the cell
  (:data:`NONE`, :data:`NORTH`, :data:`SOUTH`, :data:`EAST`, :data:`WEST`);
* ``visits[y, x]``: how many times the path arrived on it (the start counts once);
* ``backtrack[y, x]``: whether that latest move out was a backtracking move.

:meth:`Trail.push` and :meth:`Trail.pop` follow the planner's ``step()`` and
``step_back()`` in O(1) and return the cells whose look changed, so a view
redraws only those.  :meth:`Trail.from_path` builds a whole trail with numpy
in O(moves), for a jump to the end or a plan drawn as an overlay.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ccpp_tui.grid import Cell
from ccpp_tui.planner import MoveKind
from ccpp_tui.planner.plan import BACK_ARRIVE, BACK_REVISIT
from ccpp_tui.planner.registry import Planner

NONE = 0
NORTH = 1
SOUTH = 2
EAST = 3
WEST = 4

#: (dx, dy) -> direction code; north is y + 1 as everywhere
_DIRECTION_OF_STEP = {(0, 1): NORTH, (0, -1): SOUTH, (1, 0): EAST, (-1, 0): WEST}


def direction(source: Cell, target: Cell) -> int:
    """The direction code of a move; :data:`NONE` unless it is one orthogonal step."""
    return _DIRECTION_OF_STEP.get((target[0] - source[0], target[1] - source[1]), NONE)


class Trail:
    """Per-cell arrows, visit counts and backtrack marks of a path, with exact undo."""

    def __init__(self, width: int, height: int) -> None:
        self.width = width
        self.height = height
        self.exits = np.zeros((height, width), dtype=np.uint8)
        self.visits = np.zeros((height, width), dtype=np.uint32)
        self.backtrack = np.zeros((height, width), dtype=bool)
        self._path: list[Cell] = []
        # For each move, the (exit, backtrack) the cell it left had before it,
        # so that pop() restores an older exit of a revisited cell exactly.
        self._undo: list[tuple[int, bool]] = []

    @classmethod
    def of_planner(cls, planner: Planner) -> Trail:
        """The trail of ``planner``'s path so far (O(moves): a long one is built in a worker)."""
        grid = planner.grid
        # The move codes as bytes (plan.py's code table), not a million MoveKinds.
        plan = planner.plan()
        return cls.from_path(grid.width, grid.height, plan.xy, plan.codes)

    @classmethod
    def from_path(
        cls,
        width: int,
        height: int,
        path: Sequence[Cell] | np.ndarray,
        kinds: Sequence[MoveKind] | bytes | None = None,
    ) -> Trail:
        """The trail of a whole path (``kinds[i]`` says how ``path[i]`` was reached).

        ``kinds`` may be the planner's move codes as bytes (``Plan.codes``)."""
        trail = cls(width, height)
        xy = np.asarray(path, dtype=np.int64).reshape(-1, 2)
        if len(xy) == 0:
            return trail
        flat = xy[:, 1] * width + xy[:, 0]
        trail.visits.ravel()[:] = np.bincount(flat, minlength=width * height)
        trail._path = list(zip(xy[:, 0].tolist(), xy[:, 1].tolist(), strict=True))
        if len(xy) == 1:
            return trail
        step = xy[1:] - xy[:-1]
        dirs = np.zeros(len(step), dtype=np.uint8)
        for (dx, dy), code in _DIRECTION_OF_STEP.items():
            dirs[(step[:, 0] == dx) & (step[:, 1] == dy)] = code
        back = np.zeros(len(step), dtype=bool)
        if isinstance(kinds, bytes):
            codes = np.frombuffer(kinds, dtype=np.uint8)[1:]
            back = (codes == BACK_REVISIT) | (codes == BACK_ARRIVE)
        elif kinds is not None:
            back = np.array([kind is MoveKind.BACKTRACK for kind in kinds[1:]], dtype=bool)
        left = flat[:-1]
        # Each cell shows its latest exit: the last occurrence of it among the
        # cells left (unique over the reversed array finds last occurrences).
        cells, last_from_end = np.unique(left[::-1], return_index=True)
        last = len(left) - 1 - last_from_end
        trail.exits.ravel()[cells] = dirs[last]
        trail.backtrack.ravel()[cells] = back[last]
        # The undo record of move k is the exit its cell had from the previous
        # move that left the same cell: a stable sort groups the moves by cell.
        order = np.argsort(left, kind="stable")
        grouped = left[order]
        same = np.zeros(len(order), dtype=bool)
        same[1:] = grouped[1:] == grouped[:-1]
        previous = np.full(len(order), -1, dtype=np.int64)
        previous[order[1:][same[1:]]] = order[:-1][same[1:]]
        had = previous >= 0
        undo_exit = np.where(had, dirs[previous], NONE)
        undo_back = np.where(had, back[previous], False)
        trail._undo = list(zip(undo_exit.tolist(), undo_back.tolist(), strict=True))
        return trail

    def __len__(self) -> int:
        """Cells on the path so far (moves + 1, or 0 when empty)."""
        return len(self._path)

    @property
    def position(self) -> Cell | None:
        """The last cell of the path."""
        return self._path[-1] if self._path else None

    @property
    def heading(self) -> int:
        """The direction of the last move (:data:`NONE` before the first)."""
        if len(self._path) < 2:
            return NONE
        return direction(self._path[-2], self._path[-1])

    def push(self, cell: Cell, kind: MoveKind = MoveKind.GREEDY) -> tuple[Cell, ...]:
        """Add a move onto ``cell``; return the cells whose look changed."""
        x, y = cell
        self.visits[y, x] += 1
        if not self._path:
            self._path.append(cell)
            return (cell,)
        left = self._path[-1]
        lx, ly = left
        self._undo.append((int(self.exits[ly, lx]), bool(self.backtrack[ly, lx])))
        self.exits[ly, lx] = direction(left, cell)
        self.backtrack[ly, lx] = kind is MoveKind.BACKTRACK
        self._path.append(cell)
        return (left, cell)

    def pop(self) -> tuple[Cell, ...]:
        """Undo the last move; return the cells whose look changed."""
        if not self._path:
            return ()
        cell = self._path.pop()
        x, y = cell
        self.visits[y, x] -= 1
        if not self._path:
            return (cell,)
        left = self._path[-1]
        lx, ly = left
        self.exits[ly, lx], self.backtrack[ly, lx] = self._undo.pop()
        return (left, cell)
