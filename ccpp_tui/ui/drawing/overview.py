"""The map view's overview zoom: one glyph per ``b x b`` block of cells, numpy throughout.

:func:`block_size` picks the smallest block that fits the whole map into a
view; :func:`block_row_codes` gives one look code (as in
:mod:`~ccpp_tui.ui.drawing.look`) per block of one row of blocks.  A
block shows its most important state, in this order:

1. the robot (a fleet's robots, each in its colour), 2. the cursor (drawn
over whatever the block shows), 3. the start, then the most informative
layer any cell of the block is in: a shape preview, a discovered obstacle,
off the plan, reported covered, covered by the planner's trail or a fleet's
robots, on the planned path, an obstacle; else free.  A fleet's block takes
the colour of the highest-numbered robot owning a cell of it.

A block is ``b`` cells across and ``TALL * b`` (two blocks' width) down: a
terminal's character is about twice as tall as it is wide, so that the
overview keeps the map's shape (a square room stays square).  Screen line
``r`` of the overview is block row ``r``: map rows ``height - 1 - r * 2b``
down to ``height - (r + 1) * 2b`` (y up, as the view).
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.ui.drawing.look import (
    COVERED,
    CURSOR,
    LAYER_SHIFT,
    OBSTACLE,
    ON_PLAN,
    PLANNED_SHIFT,
    ROBOT_SHIFT,
    START,
    TEAM_SHIFT,
    TEAMS,
    Layer,
    team_of,
)
from ccpp_tui.ui.drawing.overlays import Marker, Overlays
from ccpp_tui.ui.drawing.trail import Trail

#: a block's rows per column: a character is about twice as tall as it is wide
TALL = 2

# Bits of a cell's state (one uint8 per cell, OR-reduced over a block).
_OBSTACLE = 1
_PLANNED = 2
_COVERED = 4
_LAYER_BITS = 3  # Layer's five bits go to bits 3-7

# From the most important state down: (bit, the look code a block shows for it).
_PRIORITY = (
    (Layer.PREVIEW << _LAYER_BITS, Layer.PREVIEW << LAYER_SHIFT),
    (Layer.DISCOVERED << _LAYER_BITS, OBSTACLE | Layer.DISCOVERED << LAYER_SHIFT),
    (Layer.OFF_PLAN << _LAYER_BITS, Layer.OFF_PLAN << LAYER_SHIFT),
    (Layer.REPORTED << _LAYER_BITS, Layer.REPORTED << LAYER_SHIFT),
    (_COVERED, COVERED),
    (Layer.COVERED << _LAYER_BITS, COVERED),
    (_PLANNED, ON_PLAN << PLANNED_SHIFT),
    (_OBSTACLE, OBSTACLE),
)


def block_size(width: int, height: int, view_width: int, view_height: int) -> int:
    """The smallest block width ``b`` (its height is ``TALL * b``) with which a
    ``width x height`` map fits the view."""
    rows = TALL * max(1, view_height)
    return max(1, -(-width // max(1, view_width)), -(-height // rows))


def blocks_of(grid: Grid, b: int) -> tuple[int, int]:
    """How many blocks ``b`` wide cover the map: (columns, rows)."""
    return -(-grid.width // b), -(-grid.height // (TALL * b))


def block_rows(grid: Grid, b: int, r: int) -> tuple[int, int]:
    """The map rows ``y0 <= y < y1`` of block row ``r``."""
    y1 = grid.height - r * TALL * b
    return max(0, y1 - TALL * b), y1


def block_of(grid: Grid, b: int, cell: Cell) -> tuple[int, int]:
    """The (column, row) of the block that holds ``cell``."""
    return cell[0] // b, (grid.height - 1 - cell[1]) // (TALL * b)


def block_row_codes(
    grid: Grid,
    b: int,
    r: int,
    trail: Trail | None,
    planned: Trail | None,
    overlays: Overlays,
    robot: Marker | None,
    cursor: Cell,
) -> np.ndarray:
    """The look codes of every block of block row ``r`` (see the module docstring)."""
    y0, y1 = block_rows(grid, b, r)
    # Down the block's rows first (whole-row reductions, no temporaries), then across.
    bits = np.bitwise_or.reduce(overlays.layers[y0:y1], axis=0) << np.uint8(_LAYER_BITS)
    bits |= grid.blocked[y0:y1].any(axis=0).view(np.uint8)
    if planned is not None:
        bits |= (planned.visits[y0:y1].max(axis=0) > 0).view(np.uint8) << np.uint8(1)
    if trail is not None:
        bits |= (trail.visits[y0:y1].max(axis=0) > 0).view(np.uint8) << np.uint8(2)
    columns, _ = blocks_of(grid, b)
    bits = np.pad(bits, (0, columns * b - grid.width))
    reduced = np.bitwise_or.reduce(bits.reshape(columns, b), axis=1)
    codes = np.zeros(columns, dtype=np.uint32)
    for bit, look in reversed(_PRIORITY):
        codes[(reduced & bit) != 0] = look
    if overlays.owners is not None:
        owner = np.pad(overlays.owners[y0:y1].max(axis=0), (0, columns * b - grid.width))
        owner = owner.reshape(columns, b).max(axis=1).astype(np.int64)
        teams = np.where(owner > 0, (owner - 1) % TEAMS + 1, 0).astype(np.uint32)
        codes |= np.where(codes & OBSTACLE, 0, teams) << TEAM_SHIFT
    start = grid.start
    if start is not None and y0 <= start[1] < y1:
        codes[start[0] // b] = START
    if robot is not None:
        (rx, ry), heading = robot
        if y0 <= ry < y1:
            codes[rx // b] = COVERED | (1 + heading) << ROBOT_SHIFT
    for number, ((rx, ry), heading) in enumerate(overlays.robots, start=1):
        if y0 <= ry < y1:
            codes[rx // b] = COVERED | (1 + heading) << ROBOT_SHIFT | team_of(number) << TEAM_SHIFT
    cx, cy = cursor
    if y0 <= cy < y1:
        codes[cx // b] |= CURSOR
    return codes
