"""The improvement pass's searches: distances within a radius, and A* bridges between two cells.

Compiled, for the improvement pass's kernel (:mod:`.improve_kernel`), which
keeps their stamp arrays between searches and remembers the bridges.  A
reached cell's stamp is the search's base plus 1 plus its distance from the
origin, so one array serves every search without clearing (as in
:func:`ccpp_tui.planner.flat_kernel.nearest_uncovered`).

* :func:`_within`: breadth-first, every cell within a radius;
* :func:`_astar`: a shortest path between two cells, A* (Hart, Nilsson and
  Raphael, 1968) with the grid distance to the goal as its estimate: every
  move changes the estimated length ``f`` (moves so far plus grid distance
  left) by 0 or 2, so the open cells sit in two buckets, ``f`` and ``f + 2``,
  and no heap is needed.  The search finishes the bucket of the goal's
  distance, so that every cell on a shortest path holds its exact distance
  from the origin and :func:`_route` walks back the same path as after a
  breadth-first search, in O(cells within the bounding region of the
  shortest paths) instead of O(distance squared);
* :func:`_route`: the walk back from a reached cell to the search's origin.
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.planner.flat_kernel import push
from ccpp_tui.planner.kernels import inner_kernel


@inner_kernel
def _route(stamp: np.ndarray, base: int, cell: int, pw: int) -> np.ndarray:
    """A shortest path from the search's origin to ``cell``, both included, few turns.

    Walked back from ``cell``: a stamp lower at each step, straight on if it can.
    """
    length = stamp[cell] - base
    path = np.empty(length, dtype=np.int64)
    path[length - 1] = cell
    step = 0
    for index in range(length - 2, -1, -1):
        down = base + index + 1
        if step != 0 and stamp[cell - step] == down:
            cell -= step
        else:
            for step in (pw, -pw, 1, -1):
                if stamp[cell - step] == down:
                    cell -= step
                    break
        path[index] = cell
    return path


@inner_kernel
def _within(
    passable: np.ndarray,
    stamp: np.ndarray,
    cells: np.ndarray,
    origin: int,
    radius: int,
    base: int,
    pw: int,
) -> int:
    """Breadth-first from ``origin``, every cell within ``radius`` moves, into ``cells``.

    The cells reached are written nearest first (a level at a time, each
    cell's neighbours in N, S, E, W order), their stamps ``base`` plus 1
    plus their distance; returns how many.
    """
    stamp[origin] = base + 1
    cells[0] = origin
    begin = 0
    end = 1
    mark = base + 1
    limit = base + radius + 1
    while end > begin and mark < limit:
        mark += 1
        following = end
        for i in range(begin, end):
            cell = cells[i]
            for step in (pw, -pw, 1, -1):
                c = cell + step
                if passable[c] and stamp[c] <= base:
                    stamp[c] = mark
                    cells[following] = c
                    following += 1
        begin = end
        end = following
    return end


@inner_kernel
def _astar(
    passable: np.ndarray,
    stamp: np.ndarray,
    current: np.ndarray,
    later: np.ndarray,
    origin: int,
    longest: int,
    goal: int,
    base: int,
    pw: int,
) -> tuple[bool, int, np.ndarray, np.ndarray]:
    """The two-bucket A* from ``origin`` to ``goal`` for a path of at most ``longest`` moves.

    ``current`` and ``later`` are the buckets' stacks (popped from the end);
    returns whether the goal was reached within ``longest`` moves, the cells
    expanded, and the stacks (grown, maybe) for the next search.
    """
    goal_row, goal_col = goal // pw, goal % pw
    row, col = origin // pw, origin % pw
    estimate = abs(row - goal_row) + abs(col - goal_col)
    stamp[origin] = base + 1
    current[0] = origin
    in_current = 1
    in_later = 0
    expanded = 0
    while in_current and estimate <= longest:
        while in_current:
            in_current -= 1
            cell = current[in_current]
            moves = stamp[cell] - base
            row, col = cell // pw, cell % pw
            if moves + abs(row - goal_row) + abs(col - goal_col) - 1 != estimate:
                continue  # reached again by a shorter way, and expanded then
            expanded += 1
            mark = base + moves + 1
            # A move towards the goal keeps the estimate: it goes on the current stack.
            for step in (pw, -pw, 1, -1):
                c = cell + step
                if passable[c] and (stamp[c] <= base or stamp[c] > mark):
                    stamp[c] = mark
                    if step == pw:
                        towards = row < goal_row
                    elif step == -pw:
                        towards = row > goal_row
                    elif step == 1:
                        towards = col < goal_col
                    else:
                        towards = col > goal_col
                    if towards:
                        current = push(current, in_current, c)
                        in_current += 1
                    else:
                        later = push(later, in_later, c)
                        in_later += 1
        if base < stamp[goal] <= base + 1 + estimate:
            return True, expanded, current, later
        estimate += 2
        current, later = later, current
        in_current, in_later = in_later, 0
    return False, expanded, current, later
