"""The drive planner's reversal pass: stretches driven backwards where that saves turns."""

from __future__ import annotations

import numpy as np

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner.flat import FlatMap
from ccpp_tui.planner.kernels import inner_kernel, kernel, warm_up

#: rounds of :func:`reverse_for_turns`; each takes the reversals that do not overlap
REVERSE_ROUNDS = 2


def reverse_for_turns(path: np.ndarray, pw: int, size: int) -> np.ndarray:
    """``path`` with stretches driven backwards where that saves turns (2-opt on the walk).

    Driving ``path[i+1..j]`` backwards keeps every move and every turn
    inside the stretch, and is possible when ``path[j]`` is next to
    ``path[i]`` and ``path[i+1]`` next to ``path[j+1]`` (or ``j`` ends the
    path): only the turns at the four cells round its ends change.  One
    round (compiled, :func:`reversed_stretches`) over every ``i`` with ``j``
    the first and the last pass of each neighbour of ``path[i]`` (``size``:
    the flat map's cells); of the reversals that save turns, the shortest
    are taken first, where they do not overlap.  Returns ``path`` itself when
    none saves a turn.  ``path``: flat indices, an int64 array.
    """
    if len(path) < 5:
        return path
    reversed_path, changed = reversed_stretches(path, pw, size)
    return reversed_path if changed else path


@inner_kernel
def _quarter_turns(before: int, after: int) -> int:
    """Quarter turns between two steps (flat offsets; 0: no step, and no turn)."""
    if before == after or before == 0 or after == 0:
        return 0
    return 2 if after == -before else 1


@kernel
def reversed_stretches(cells: np.ndarray, pw: int, size: int) -> tuple[np.ndarray, bool]:
    """The round of :func:`reverse_for_turns`: the path, and whether a stretch was reversed.

    The reversals weighed are taken in the order of their ``(i, j)`` cases
    (the neighbour north, south, east, west of ``path[i]``, each with its
    first pass then its last), ``i`` rising; the shortest first, of those the
    one that saves most, ties in that order.
    """
    count = cells.size
    last = count - 1
    # step[k]: the move onto path[k]; 0 before the start and after the end,
    # so that the turns round a stretch that ends the path count none there.
    step = np.zeros(count + 2, dtype=np.int64)
    for k in range(1, count):
        step[k] = cells[k] - cells[k - 1]
    # Where the path first and last passes each cell (-1: never).
    first_pass = np.full(size, -1, dtype=np.int32)
    last_pass = np.full(size, -1, dtype=np.int32)
    for k in range(count):
        last_pass[cells[k]] = k
        first_pass[cells[last - k]] = last - k
    starts = np.empty(64, dtype=np.int64)
    ends_at = np.empty(64, dtype=np.int64)
    keys = np.empty(64, dtype=np.int64)
    found = 0
    for into_j in (pw, -pw, 1, -1):
        for passes in (first_pass, last_pass):
            for i in range(last - 2):
                j = passes[cells[i] + into_j]
                if j <= i + 2:
                    continue
                b = cells[i + 1]
                ends = j == last
                after = cells[last if ends else j + 1]
                distance = abs(after - b)
                if not (ends or distance == 1 or distance == pw):
                    continue
                out_b = 0 if ends else after - b
                old = (
                    _quarter_turns(step[i], step[i + 1])
                    + _quarter_turns(step[i + 1], step[i + 2])
                    + _quarter_turns(step[j], step[j + 1])
                    + _quarter_turns(step[j + 1], step[j + 2])
                )
                new = (
                    _quarter_turns(step[i], into_j)
                    + _quarter_turns(into_j, -step[j])
                    + _quarter_turns(-step[i + 2], out_b)
                    + _quarter_turns(out_b, step[j + 2])
                )
                if old <= new:
                    continue
                if found == starts.size:
                    starts = np.concatenate((starts, np.empty(found, dtype=np.int64)))
                    ends_at = np.concatenate((ends_at, np.empty(found, dtype=np.int64)))
                    keys = np.concatenate((keys, np.empty(found, dtype=np.int64)))
                starts[found] = i
                ends_at[found] = j
                # Shortest first, then the most saved (8 quarter turns at most).
                keys[found] = (j - i) * 16 + 8 - (old - new)
                found += 1
    if found == 0:
        return cells, False
    locked = np.zeros(count + 1, dtype=np.bool_)
    reversed_path = cells.copy()
    for taken in np.argsort(keys[:found], kind="mergesort"):
        before, end = starts[taken], ends_at[taken]
        if locked[before : end + 2].any():
            continue
        locked[before : end + 2] = True
        for i in range(before + 1, end + 1):
            reversed_path[i] = cells[before + 1 + end - i]
    return reversed_path, True


@warm_up
def _compile() -> np.ndarray:
    flat = FlatMap(Grid.from_rows(["....."]))
    path = np.array([flat.index((x, 0)) for x in range(5)], dtype=np.int64)
    return reverse_for_turns(path, flat.pw, flat.size)
