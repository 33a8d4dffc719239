"""The drive planner's reversal pass: stretches driven backwards where that saves turns."""

from __future__ import annotations

import numpy as np

#: the most (i, j) pairs :func:`reverse_for_turns` weighs in one set of array operations
REVERSE_BLOCK = 1 << 20

#: rounds of :func:`reverse_for_turns`; each takes the reversals that do not overlap
REVERSE_ROUNDS = 2


def _quarter_turns(before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """Quarter turns between steps, element by element (flat offsets; 0: no step)."""
    turned = np.asarray((before != after) & (before != 0) & (after != 0))
    quarters: np.ndarray = turned.astype(np.int8) + (turned & (after == -before))
    return quarters


def reverse_for_turns(path: list[int], pw: int, size: int) -> list[int]:
    """``path`` with stretches driven backwards where that saves turns (2-opt on the walk).

    Driving ``path[i+1..j]`` backwards keeps every move and every turn
    inside the stretch, and is possible when ``path[j]`` is next to
    ``path[i]`` and ``path[i+1]`` next to ``path[j+1]`` (or ``j`` ends the
    path): only the turns at the four cells round its ends change.  One
    round, in numpy, over every ``i`` with ``j`` the first and the last pass
    of each neighbour of ``path[i]`` (``size``: the flat map's cells); of
    the reversals that save turns, the shortest are taken first, where they
    do not overlap.  Returns ``path`` itself when none saves a turn.
    """
    count = len(path)
    last = count - 1
    if count < 5:
        return path
    # int32 (a flat map holds under 2**31 cells): the arrays below are a few
    # times the path's length, and half the bytes make them quicker.
    cells = np.asarray(path, dtype=np.int32)
    # step[k]: the move onto path[k]; 0 before the start and after the end,
    # so that the turns round a stretch that ends the path count none there.
    step = np.zeros(count + 2, dtype=np.int32)
    step[1:count] = np.diff(cells)
    # Where the path first and last passes each cell (-1: never).
    first_pass = np.full(size, -1, dtype=np.int32)
    first_pass[cells[::-1]] = np.arange(last, -1, -1, dtype=np.int32)
    last_pass = np.full(size, -1, dtype=np.int32)
    last_pass[cells] = np.arange(count, dtype=np.int32)
    # Every (i, j): j the first or the last pass of a neighbour of path[i],
    # as many of the eight (neighbour, pass) cases at once as keep the arrays
    # within REVERSE_BLOCK entries (numpy's cost per call rules short paths).
    cases = [(offset, passes) for offset in (pw, -pw, 1, -1) for passes in (first_pass, last_pass)]
    everywhere = np.arange(last - 2, dtype=np.int32)
    together = max(1, REVERSE_BLOCK // len(everywhere))
    found: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    for first in range(0, len(cases), together):
        group = cases[first : first + together]
        j = np.concatenate([passes[cells[:-3] + offset] for offset, passes in group])
        i = np.tile(everywhere, len(group))
        offsets = np.array([offset for offset, _ in group], dtype=np.int32)
        into_j = np.repeat(offsets, len(everywhere))
        ok = j > i + 2
        i, j, into_j = i[ok], j[ok], into_j[ok]
        b = cells[i + 1]
        after = cells[np.minimum(j + 1, last)]
        ends = j == last
        distance = np.abs(after - b)
        ok = ends | (distance == 1) | (distance == pw)
        i, j, into_j, b, after, ends = i[ok], j[ok], into_j[ok], b[ok], after[ok], ends[ok]
        out_b = np.where(ends, 0, after - b)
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
        keep = old > new
        found.append((i[keep], j[keep], (old - new)[keep]))
    starts = np.concatenate([starts for starts, _, _ in found])
    if not starts.size:
        return path
    ends_at = np.concatenate([ends for _, ends, _ in found])
    saved = np.concatenate([gains for _, _, gains in found])
    shortest = np.lexsort((-saved, ends_at - starts))
    locked = bytearray(count + 1)
    reversed_path = path[:]
    for before, end in zip(starts[shortest].tolist(), ends_at[shortest].tolist(), strict=True):
        if locked[before : end + 2].count(1):
            continue
        locked[before : end + 2] = b"\x01" * (end + 2 - before)
        reversed_path[before + 1 : end + 1] = path[before + 1 : end + 1][::-1]
    return reversed_path
