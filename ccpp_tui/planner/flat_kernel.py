"""Compiled searches over a flat, wall-padded state array, shared by the path planners.

The states are those of :mod:`ccpp_tui.planner.flat` as one int64 array:
:data:`WALL` (-1) for obstacles and the border, :data:`FREE` (0) for a cell
not yet covered, and 1 or more for a covered one (planners write
:data:`COVERED`; a search overwrites it with its stamps).  North is
``+ pw``, ``pw`` the padded width.

* :func:`nearest_uncovered`: section V of Gajjar et al., the shortest path
  over covered cells to the nearest uncovered one, as
  :meth:`~ccpp_tui.planner.flat.FlatMap.nearest_uncovered` plans it;
* :func:`distances`: the 4-connected breadth-first distance transform;
* :func:`fill`: the flood fill that counts the cells reachable from one;
* :func:`path_xy`: a path of flat indices as ``(x, y)`` rows.

Paths grow in arrays of their own (:func:`new_path`, :func:`push`), doubled
when full.
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.planner.base import BLOCKED, COVERED, FREE
from ccpp_tui.planner.kernels import inner_kernel, kernel

__all__ = ["BLOCKED", "COVERED", "FREE", "WALL", "distances", "fill", "nearest_uncovered"]

WALL = -1  # a wall in the int64 states (BLOCKED, 2, in the byte states)

#: the search's direction order (N, S, E, W) whatever the planner's order
#: (as the searches before compiling); from a level of this many cells on, the levels
#: after it are taken in index order, as the numpy levels of the planners
#: before compiling took them, so that the first-found targets stay the same
WIDE_LEVEL = 160

# What nearest_uncovered() reads and writes in its ``counters`` array.
BASE = 0  # the next search's first stamp
SEARCHED = 1  # cells expanded by the searches so far
COUNTERS = 2


@inner_kernel
def push(path: np.ndarray, length: int, cell: int) -> np.ndarray:
    """``path`` with ``cell`` at ``length``: the same array, or one twice as long when full."""
    if length == path.size:
        grown = np.empty(2 * path.size, dtype=path.dtype)
        copy_run(grown, 0, path, 0, length)
        path = grown
    path[length] = cell
    return path


@inner_kernel
def copy_run(target: np.ndarray, at: int, source: np.ndarray, start: int, count: int) -> None:
    """``target[at : at + count] = source[start : start + count]``, written as a loop.

    A slice assignment between arrays makes numba compile the message of its
    shape check (number formatting and string joins): some 2.6 s of each
    process's first compile, for a check the callers' arithmetic makes moot.
    """
    for i in range(count):
        target[at + i] = source[start + i]


@inner_kernel
def new_path(size: int) -> np.ndarray:
    """Room for a complete path over a state array of ``size`` entries, for :func:`push`.

    A quarter more than the entries: a complete plan revisits some cells,
    and a path that outgrows its room costs a copy twice its size.
    """
    return np.empty(max(16, size + size // 4), dtype=np.int64)


@inner_kernel
def nearest_uncovered(
    state: np.ndarray,
    origin: int,
    pw: int,
    values: np.ndarray,
    reached: np.ndarray,
    way: np.ndarray,
    counters: np.ndarray,
) -> int:
    """A shortest path over covered cells from ``origin`` to the nearest uncovered cell.

    Breadth-first from ``origin``, neighbours in N, S, E, W order.  With an
    empty ``values`` the first uncovered cell found is the target; else the
    level on which uncovered cells turn up is finished, and the one with the
    highest ``values`` entry, first found on a tie, is the target.  Writes
    the path from the cell after ``origin`` to the target into ``way`` and
    returns its length (0: no uncovered cell is reachable).

    A reached covered cell's state becomes the search's base number plus its
    level (``counters[BASE]``), so one write marks it and the next search's
    higher base forgets it.  The path is walked back from the target a level
    lower at each step, straight on where it can be, else the first of N, S,
    E, W: a shortest path with few turns.  ``reached`` (one entry per cell)
    holds the levels.  Costs O(cells reached), which are added to
    ``counters[SEARCHED]``.  A level in index order gives the next one in
    order by a merge (:func:`_expand_in_order`), the one before it by a sort.
    """
    whole_level = values.size > 0
    base = counters[BASE]
    steps = (pw, -pw, 1, -1)
    state[origin] = base + 1
    reached[0] = origin
    begin = 0
    end = 1
    level = 1
    target = -1
    best = -1
    wide = False
    searched = 0
    while end > begin and target < 0:
        in_order = wide  # the level was put in index order
        if end - begin >= WIDE_LEVEL:
            wide = True
        level += 1
        searched += end - begin
        mark = base + level
        if in_order and 4 * (end - begin + 1) <= way.size:
            target, following = _expand_in_order(
                state, reached, way, begin, end, pw, base, mark, values, best
            )
            if target >= 0:
                break
            begin, end = end, following
            continue
        following = end
        for i in range(begin, end):
            cell = reached[i]
            for step in steps:
                c = cell + step
                v = state[c]
                if v > 0:
                    if v <= base:
                        state[c] = mark
                        reached[following] = c
                        following += 1
                elif v == FREE:
                    if not whole_level:
                        target = c
                        break
                    if target < 0 or values[c] > best:
                        best = values[c]
                        target = c
            if target >= 0 and not whole_level:
                break
        if wide:
            reached[end:following].sort()
        begin = end
        end = following
    counters[BASE] = base + level + 2
    counters[SEARCHED] += searched
    if target < 0:
        return 0
    # Walk back: from the target's level down to the origin's neighbours.
    length = level - 1
    way[length - 1] = target
    cell = target
    step = 0
    for index in range(length - 2, -1, -1):
        down = base + index + 2
        if step != 0 and state[cell - step] == down:
            cell -= step
        else:
            for step in steps:
                if state[cell - step] == down:
                    cell -= step
                    break
        way[index] = cell
    return length


@inner_kernel
def _expand_in_order(
    state: np.ndarray,
    reached: np.ndarray,
    way: np.ndarray,
    begin: int,
    end: int,
    pw: int,
    base: int,
    mark: int,
    values: np.ndarray,
    best: int,
) -> tuple[int, int]:
    """One level of :func:`nearest_uncovered` from a level in index order, the next in order too.

    The level's cells, ascending, reach ascending cells in each direction: the
    four runs are gathered in ``way`` (free until the walk back), each in a
    quarter of it, and merged after ``end``, which costs less than sorting.
    Returns the target (-1 for none: then the next level is complete) and the
    next level's end; a target found stops the level where the search would.
    """
    room = (end - begin) + 1
    heads = np.empty(4, dtype=np.int64)
    for d in range(4):
        heads[d] = d * room
    whole_level = values.size > 0
    target = -1
    for i in range(begin, end):
        cell = reached[i]
        for d in range(4):
            c = cell + (pw, -pw, 1, -1)[d]
            v = state[c]
            if v > 0:
                if v <= base:
                    state[c] = mark
                    way[heads[d]] = c
                    heads[d] += 1
            elif v == FREE:
                if not whole_level:
                    return c, end
                if target < 0 or values[c] > best:
                    best = values[c]
                    target = c
    if target >= 0:
        return target, end
    # Merge the four runs, each closed by an entry above every cell.
    n, s, e, w = 0, room, 2 * room, 3 * room
    following = end
    for d in range(4):
        following += heads[d] - d * room
        way[heads[d]] = state.size
    for out in range(end, following):
        a = way[n]
        b = way[s]
        x = way[e]
        y = way[w]
        if a < b:
            if x < y:
                if a < x:
                    reached[out] = a
                    n += 1
                else:
                    reached[out] = x
                    e += 1
            elif a < y:
                reached[out] = a
                n += 1
            else:
                reached[out] = y
                w += 1
        elif x < y:
            if b < x:
                reached[out] = b
                s += 1
            else:
                reached[out] = x
                e += 1
        elif b < y:
            reached[out] = b
            s += 1
        else:
            reached[out] = y
            w += 1
    return -1, following


@kernel
def distances(state: np.ndarray, origin: int, pw: int, out: np.ndarray, queue: np.ndarray) -> None:
    """Fill ``out`` with each cell's 4-connected distance from ``origin`` over non-walls.

    -1 for cells not reached; ``queue`` holds one entry per cell.
    """
    out[:] = -1
    out[origin] = 0
    queue[0] = origin
    head = 0
    tail = 1
    while head < tail:
        cell = queue[head]
        head += 1
        for step in (pw, -pw, 1, -1):
            n = cell + step
            if out[n] < 0 and state[n] != WALL:
                out[n] = out[cell] + 1
                queue[tail] = n
                tail += 1


@kernel
def fill(open_: np.ndarray, origin: int, pw: int) -> int:
    """Clear the flags of ``open_`` 4-connected to ``origin`` (included); return how many."""
    stack = np.empty(open_.size, dtype=np.int64)
    open_[origin] = 0
    stack[0] = origin
    top = 1
    reached = 1
    while top:
        top -= 1
        cell = stack[top]
        for step in (pw, -pw, 1, -1):
            n = cell + step
            if open_[n]:
                open_[n] = 0
                reached += 1
                stack[top] = n
                top += 1
    return reached


@kernel
def path_xy(path: np.ndarray, length: int, pw: int) -> np.ndarray:
    """The first ``length`` flat indices of ``path`` as an (length, 2) array of ``(x, y)``."""
    xy = np.empty((length, 2), dtype=np.int64)
    for i in range(length):
        xy[i, 0] = path[i] % pw - 1
        xy[i, 1] = path[i] // pw - 1
    return xy
