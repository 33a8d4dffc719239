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
in O(moves), for a plan drawn as an overlay, and :meth:`Trail.extend` adds a
slice of moves in O(slice), for a jump that follows the planner a slice at a
time.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ccpp_tui.maps.grid import Cell
from ccpp_tui.planner import MoveKind
from ccpp_tui.planner.base import Planner
from ccpp_tui.planner.kernels import warm_up
from ccpp_tui.planner.plan import BACK_ARRIVE
from ccpp_tui.ui.drawing.trail_kernel import (
    EAST,
    NONE,
    NORTH,
    SOUTH,
    UNDO_BACKTRACK,
    WEST,
    push_moves,
)

__all__ = ["EAST", "NONE", "NORTH", "SOUTH", "WEST", "Trail", "direction"]

#: (dx, dy) -> direction code; north is y + 1 as everywhere
_DIRECTION_OF_STEP = {(0, 1): NORTH, (0, -1): SOUTH, (1, 0): EAST, (-1, 0): WEST}


def _with_room(array: np.ndarray, needed: int) -> np.ndarray:
    """``array``, or a copy doubled in length (at least ``needed``) when it is shorter."""
    if needed <= len(array):
        return array
    grown = np.zeros(max(needed, 2 * len(array)), dtype=array.dtype)
    grown[: len(array)] = array
    return grown


def direction(source: Cell, target: Cell) -> int:
    """The direction code of a move; :data:`NONE` unless it is one orthogonal step."""
    return _DIRECTION_OF_STEP.get((target[0] - source[0], target[1] - source[1]), NONE)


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
        trail.extend(path, kinds)
        return trail

    def copy(self) -> Trail:
        """A trail of its own, equal to this one (for a worker to extend while this one shows)."""
        twin = Trail.__new__(Trail)
        twin.width, twin.height = self.width, self.height
        twin.exits, twin.visits = self.exits.copy(), self.visits.copy()
        twin.backtrack = self.backtrack.copy()
        twin._cells, twin._length = self._cells.copy(), self._length
        twin._undo = self._undo.copy()
        return twin

    def reserve(self, length: int) -> None:
        """Make room for a path of ``length`` cells: extending it that far copies no array.

        (Doubling a 4096x4096 path's arrays copies tens of megabytes into fresh
        memory, which a jump would otherwise do in the middle of its slices.)
        """
        self._cells = _with_room(self._cells, length)
        self._undo = _with_room(self._undo, length - 1)

    def extend(
        self, path: Sequence[Cell] | np.ndarray, kinds: Sequence[MoveKind] | bytes | None = None
    ) -> None:
        """Push the cells of ``path`` in order, as :meth:`push` one by one would (compiled).

        ``kinds[i]`` says how ``path[i]`` was reached (move codes as bytes, as
        in ``Plan.codes``, or kinds); on an empty trail ``path[0]`` is the
        start.  O(len(path)) work whatever the trail's length, so a long path
        can be followed a slice at a time (a jump that may be stopped between
        two slices has its trail ready at every one).
        """
        xy = np.ascontiguousarray(np.asarray(path, dtype=np.int64).reshape(-1, 2))
        if len(xy) == 0:
            return
        n = self._length
        self._cells = _with_room(self._cells, n + len(xy))
        self._undo = _with_room(self._undo, n + len(xy) - 1)
        if kinds is not None and not isinstance(kinds, bytes):
            kinds = bytes(BACK_ARRIVE if kind is MoveKind.BACKTRACK else 0 for kind in kinds)
        codes = np.frombuffer(kinds or b"", dtype=np.uint8)
        push_moves(
            xy, codes, self.width, n, self.exits.reshape(-1), self.visits.reshape(-1),
            self.backtrack.reshape(-1), self._cells, self._undo,
        )  # fmt: skip
        self._length = n + len(xy)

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
        self._undo[n - 1] = int(self.exits[ly, lx]) | (UNDO_BACKTRACK if backtrack else 0)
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
        self.exits[ly, lx] = undo & (UNDO_BACKTRACK - 1)
        self.backtrack[ly, lx] = bool(undo & UNDO_BACKTRACK)
        return (left, cell)


@warm_up
def _compile() -> Trail:
    trail = Trail.from_path(2, 2, [(0, 0), (1, 0), (1, 1)], bytes(3))
    trail.extend([(0, 1)], bytes(1))
    return trail
