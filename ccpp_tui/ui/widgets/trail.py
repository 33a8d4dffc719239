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
from ccpp_tui.planner.plan import BACK_ARRIVE, BACK_REVISIT, step_indices, step_table
from ccpp_tui.planner.registry import Planner

NONE = 0
NORTH = 1
SOUTH = 2
EAST = 3
WEST = 4

#: (dx, dy) -> direction code; north is y + 1 as everywhere
_DIRECTION_OF_STEP = {(0, 1): NORTH, (0, -1): SOUTH, (1, 0): EAST, (-1, 0): WEST}


_DIRECTION_BY_STEP = step_table(_DIRECTION_OF_STEP, NONE)
#: moves whose directions are worked out at a time: a few MB of temporaries, reused,
#: where whole-path ones are gigabytes of fresh memory on a 4096x4096 map (seconds)
_DIRECTIONS_AT_ONCE = 1 << 18


def _directions_along(xy: np.ndarray) -> np.ndarray:
    """The direction code of each move of path ``xy`` (:data:`NONE` unless one cell)."""
    dirs = np.empty(len(xy) - 1, dtype=np.uint8)
    for begin in range(0, len(dirs), _DIRECTIONS_AT_ONCE):
        index, _ = step_indices(xy[begin : begin + _DIRECTIONS_AT_ONCE + 1])
        dirs[begin : begin + len(index)] = _DIRECTION_BY_STEP[index]
    return dirs


def direction(source: Cell, target: Cell) -> int:
    """The direction code of a move; :data:`NONE` unless it is one orthogonal step."""
    return _DIRECTION_OF_STEP.get((target[0] - source[0], target[1] - source[1]), NONE)


#: an undo record's backtrack flag, beside the exit code (0 to 4) in the low bits
_UNDO_BACKTRACK = 8
#: moves a new trail has room for before its arrays grow (doubling)
_FIRST_ROOM = 1024


class Trail:
    """Per-cell arrows, visit counts and backtrack marks of a path, with exact undo.

    The path and its undo records are numpy arrays (flat cell indices, one
    byte a move), grown by doubling: a 4096x4096 run's 16.5 million moves
    are some 80 MB of plain numbers, where Python lists of tuples would be
    gigabytes of objects for the cyclic garbage collector to walk (a stall of
    seconds on whichever thread it interrupts) and to free one by one.
    """

    def __init__(self, width: int, height: int) -> None:
        self.width = width
        self.height = height
        self.exits = np.zeros((height, width), dtype=np.uint8)
        self.visits = np.zeros((height, width), dtype=np.uint32)
        self.backtrack = np.zeros((height, width), dtype=bool)
        index = np.int32 if width * height < 2**31 else np.int64
        #: ``_cells[:_length]``: the path's cells as flat indices ``y * width + x``
        self._cells = np.zeros(_FIRST_ROOM, dtype=index)
        self._length = 0
        # For each move k (from _cells[k] to _cells[k + 1]), the exit and
        # backtrack mark the cell it left had before it (exit | 8 * backtrack),
        # so that pop() restores an older exit of a revisited cell exactly.
        self._undo = np.zeros(_FIRST_ROOM, dtype=np.uint8)

    @classmethod
    def of_planner(cls, planner: Planner) -> Trail:
        """The trail of ``planner``'s path so far (O(moves): a long one is built in a worker)."""
        grid = planner.grid
        # The packed path and move codes (plan.py's code table), not a million MoveKinds,
        # and not plan(): its metrics take seconds on a 4096x4096 map and go unused here.
        return cls.from_path(grid.width, grid.height, planner.path_xy(), planner.path_codes())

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
        trail._cells = flat.astype(trail._cells.dtype)
        trail._length = len(flat)
        if len(flat) * 8 < width * height:
            # A short path on a big map (move 0 of a 4096x4096 one): counting
            # into a whole map's worth of int64 would cost more than the path.
            np.add.at(trail.visits.ravel(), flat, 1)
        else:
            trail.visits.ravel()[:] = np.bincount(flat, minlength=width * height)
        if len(xy) == 1:
            return trail
        dirs = _directions_along(xy)
        back = np.zeros(len(dirs), dtype=bool)
        if isinstance(kinds, bytes):
            codes = np.frombuffer(kinds, dtype=np.uint8)[1:]
            back = (codes == BACK_REVISIT) | (codes == BACK_ARRIVE)
        elif kinds is not None:
            back = np.array([kind is MoveKind.BACKTRACK for kind in kinds[1:]], dtype=bool)
        left = flat[:-1]
        exits, backtrack = trail.exits.ravel(), trail.backtrack.ravel()
        # Most cells are left once: their exit is that move's and their undo record NONE.
        # Only the moves out of cells left again need grouping by cell (a sort of those).
        once = (trail.visits.ravel()[left] - (left == flat[-1])) == 1
        exits[left[once]] = dirs[once]
        backtrack[left[once]] = back[once]
        again = np.flatnonzero(~once)
        order = again[np.argsort(left[again], kind="stable")]
        grouped = left[order]
        same = grouped[1:] == grouped[:-1]
        # Each cell shows its latest exit: the last move of its group.
        last_of_group = np.ones(len(order), dtype=bool)
        last_of_group[:-1] = ~same
        latest = order[last_of_group]
        exits[left[latest]] = dirs[latest]
        backtrack[left[latest]] = back[latest]
        # The undo record of move k is the exit its cell had from the previous
        # move that left the same cell (the one before it in its group).
        later, earlier = order[1:][same], order[:-1][same]
        trail._undo = np.zeros(len(left), dtype=np.uint8)
        trail._undo[later] = dirs[earlier] | (back[earlier] * np.uint8(_UNDO_BACKTRACK))
        return trail

    def __len__(self) -> int:
        """Cells on the path so far (moves + 1, or 0 when empty)."""
        return self._length

    def _cell(self, k: int) -> Cell:
        y, x = divmod(int(self._cells[k]), self.width)
        return (x, y)

    @property
    def position(self) -> Cell | None:
        """The last cell of the path."""
        return self._cell(self._length - 1) if self._length else None

    @property
    def heading(self) -> int:
        """The direction of the last move (:data:`NONE` before the first)."""
        if self._length < 2:
            return NONE
        return direction(self._cell(self._length - 2), self._cell(self._length - 1))

    def push(self, cell: Cell, kind: MoveKind = MoveKind.GREEDY) -> tuple[Cell, ...]:
        """Add a move onto ``cell``; return the cells whose look changed."""
        x, y = cell
        self.visits[y, x] += 1
        n = self._length
        if n == len(self._cells):
            self._cells = np.concatenate([self._cells, np.zeros_like(self._cells)])
        self._cells[n] = y * self.width + x
        self._length = n + 1
        if n == 0:
            return (cell,)
        left = self._cell(n - 1)
        lx, ly = left
        if n - 1 == len(self._undo):
            self._undo = np.concatenate([self._undo, np.zeros_like(self._undo)])
        backtrack = bool(self.backtrack[ly, lx])
        self._undo[n - 1] = int(self.exits[ly, lx]) | (_UNDO_BACKTRACK if backtrack else 0)
        self.exits[ly, lx] = direction(left, cell)
        self.backtrack[ly, lx] = kind is MoveKind.BACKTRACK
        return (left, cell)

    def pop(self) -> tuple[Cell, ...]:
        """Undo the last move; return the cells whose look changed."""
        n = self._length
        if n == 0:
            return ()
        cell = self._cell(n - 1)
        x, y = cell
        self.visits[y, x] -= 1
        self._length = n - 1
        if n == 1:
            return (cell,)
        left = self._cell(n - 2)
        lx, ly = left
        undo = int(self._undo[n - 2])
        self.exits[ly, lx] = undo & (_UNDO_BACKTRACK - 1)
        self.backtrack[ly, lx] = bool(undo & _UNDO_BACKTRACK)
        return (left, cell)
