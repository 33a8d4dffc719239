"""What stretches of a path cost to drive, and the bounds the improvement pass skips moves by.

All compiled, for the kernel of :mod:`.improve_kernel` (and
:func:`path_turns` for the planner's choice of path): turns between two
steps, the turns along a path, the drive time of a stretch or of a leg, the
fewest turns any path between two cells makes, and the blocks near the cells
a round changed.
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.planner.kernels import inner_kernel, kernel

#: the side of the blocks in which the pass remembers where a round changed the path
CHANGE_BLOCK = 4


@inner_kernel
def quarter_turns(before: int, after: int) -> int:
    """Quarter turns from the step ``before`` to the step ``after`` (0: no step before)."""
    if before == 0 or before == after:
        return 0
    return 2 if after == -before else 1


@inner_kernel
def drive_cost(cells: np.ndarray, move_seconds: float, turn_seconds: float) -> float:
    """Seconds to drive along ``cells`` (flat indices), counting the turns between its moves."""
    turns = 0
    heading = 0
    for k in range(1, cells.size):
        step = cells[k] - cells[k - 1]
        turns += quarter_turns(heading, step)
        heading = step
    return (cells.size - 1) * move_seconds + turns * turn_seconds


@kernel
def path_turns(cells: np.ndarray) -> int:
    """The turns along ``cells`` as count_turns counts them: 1 a changed step, 2 a reversed one.

    One pass, for the drive planner's choice among paths of millions of moves.
    """
    turns = 0
    for k in range(2, cells.size):
        before = cells[k - 1] - cells[k - 2]
        after = cells[k] - cells[k - 1]
        if after != before:
            turns += 1
        if after == -before:
            turns += 1
    return turns


@inner_kernel
def fewest_turns(entry: int, origin: int, goal: int, leave: int, pw: int) -> int:
    """A lower bound on the quarter turns of any path from ``origin`` to ``goal``.

    The path is entered with the step ``entry`` and left with ``leave``
    (flat offsets; 0 for none), and it must step in the direction of each
    axis the displacement has: every heading it takes beside the first costs
    a turn, and leaving in the entry's heading after another costs one more.
    """
    row = goal // pw - origin // pw
    col = goal % pw - origin % pw
    vertical = 0 if row == 0 else (pw if row > 0 else -pw)
    across = 0 if col == 0 else (1 if col > 0 else -1)
    # The distinct headings among entry, leave and the two axes'.
    headings = 0
    if entry != 0:
        headings += 1
    if leave != 0 and leave != entry:
        headings += 1
    if vertical != 0 and vertical != entry and vertical != leave:
        headings += 1
    if across != 0 and across != entry and across != leave:
        headings += 1
    if headings == 0:
        return 0
    return headings - 1 + (1 if entry != 0 and entry == leave and headings > 1 else 0)


@inner_kernel
def blocks_spanned(moves: int) -> int:
    """The most blocks apart two cells ``moves`` apart can be."""
    return (moves + CHANGE_BLOCK - 1) // CHANGE_BLOCK


@inner_kernel
def blocks_near(cells: np.ndarray, pw: int, rows: int, margin: int) -> np.ndarray:
    """How far each block of :data:`CHANGE_BLOCK` cells a side is from ``cells``, in blocks.

    Returns an array over the map's blocks (a cell's block is its row and
    column // the side) of the block distance (the larger of the row and
    column differences) to the nearest block holding one of ``cells``, up to
    the blocks ``margin`` moves span; farther blocks hold one more.
    """
    side = CHANGE_BLOCK
    farthest = blocks_spanned(margin)
    block_rows, block_cols = rows // side + 1, pw // side + 1
    hot = np.zeros((block_rows, block_cols), dtype=np.bool_)
    for cell in cells:
        hot[cell // pw // side, cell % pw // side] = True
    level = np.full((block_rows, block_cols), farthest + 1, dtype=np.int8)
    for y in range(block_rows):
        for x in range(block_cols):
            if not hot[y, x]:
                continue
            for near_y in range(max(y - farthest, 0), min(y + farthest + 1, block_rows)):
                for near_x in range(max(x - farthest, 0), min(x + farthest + 1, block_cols)):
                    distance = max(abs(near_y - y), abs(near_x - x))
                    if distance < level[near_y, near_x]:
                        level[near_y, near_x] = distance
    return level


@inner_kernel
def stretch(turned: np.ndarray, i: int, j: int, move_seconds: float, turn_seconds: float) -> float:
    """Seconds to drive path[i..j], ``turned[k]`` the turns made at or before cell k."""
    if j <= i:
        return 0.0
    seconds: float = (j - i) * move_seconds + (turned[j - 1] - turned[i]) * turn_seconds
    return seconds


@inner_kernel
def leg(head: int, route: np.ndarray, backwards: bool, tail: int) -> tuple[int, int, int, int]:
    """Moves, turns, first step and last step along ``head``, ``route``, ``tail``.

    ``route`` is walked backwards if so asked; ``head`` and ``tail`` are
    cells before and after it, -1 for none.
    """
    length = route.size + (head >= 0) + (tail >= 0)
    turns = 0
    heading = 0
    first = 0
    previous = head
    for k in range(length):
        if head >= 0 and k == 0:
            continue
        index = k - (head >= 0)
        if index < route.size:
            cell = route[route.size - 1 - index] if backwards else route[index]
        else:
            cell = tail
        if previous >= 0:
            step = cell - previous
            if first == 0:
                first = step
            turns += quarter_turns(heading, step)
            heading = step
        previous = cell
    return length - 1, turns, first, heading


@inner_kernel
def joining_turns(
    out_last: int,
    back_first: int,
    sweep_moves: int,
    first_step: int,
    last_step: int,
) -> int:
    """The turns where a leg out meets a sweep (of ``sweep_moves``) and the sweep a leg back."""
    if sweep_moves == 0:
        return quarter_turns(out_last, back_first)
    return quarter_turns(out_last, first_step) + quarter_turns(last_step, back_first)
