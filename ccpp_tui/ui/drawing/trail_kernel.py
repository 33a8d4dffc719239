"""The trail's compiled loop: a slice of moves pushed one after another.

:meth:`~ccpp_tui.ui.drawing.trail.Trail.extend` calls it for a whole plan
(Monitor mode's trail, a plan drawn as an overlay) and for each slice of a
jump, where whole-array numpy had to sort the moves by cell to work out each
undo record: 1.6 s for a 4096x4096 plan's 16.8 million moves.
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.planner.kernels import kernel
from ccpp_tui.planner.plan import BACK_ARRIVE, BACK_REVISIT

NONE = 0
NORTH = 1
SOUTH = 2
EAST = 3
WEST = 4
#: an undo record's backtrack flag, beside the exit code (0 to 4) in the low bits
UNDO_BACKTRACK = 8


@kernel
def push_moves(
    xy: np.ndarray,
    codes: np.ndarray,
    width: int,
    length: int,
    exits: np.ndarray,
    visits: np.ndarray,
    backtrack: np.ndarray,
    cells: np.ndarray,
    undo: np.ndarray,
) -> None:
    """Push the ``(x, y)`` rows of ``xy`` onto a trail of ``length`` cells, as ``Trail.push``.

    ``codes[i]`` is the move code ``xy[i]`` was reached by (empty: none was a
    backtrack); ``exits``, ``visits`` and ``backtrack`` are the trail's
    per-cell arrays, flat; ``cells`` and ``undo`` have room for the moves.
    On an empty trail ``xy[0]`` is the start.
    """
    previous = cells[length - 1] if length > 0 else -1
    px, py = (previous % width, previous // width) if previous >= 0 else (0, 0)
    for i in range(len(xy)):
        x, y = xy[i, 0], xy[i, 1]
        cell = y * width + x
        cells[length + i] = cell
        visits[cell] += 1
        if previous >= 0:
            dx, dy = x - px, y - py
            way = NONE
            if dx == 0 and dy == 1:
                way = NORTH
            elif dx == 0 and dy == -1:
                way = SOUTH
            elif dx == 1 and dy == 0:
                way = EAST
            elif dx == -1 and dy == 0:
                way = WEST
            back = codes.size > 0 and (codes[i] == BACK_REVISIT or codes[i] == BACK_ARRIVE)
            # The exit and mark the cell had before this move, for pop() to restore.
            undo[length + i - 1] = exits[previous] | (UNDO_BACKTRACK if backtrack[previous] else 0)
            exits[previous] = way
            backtrack[previous] = back
        previous, px, py = cell, x, y
