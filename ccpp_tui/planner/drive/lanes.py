"""The drive planner's lane sweeps: keep the heading, pockets first, lanes turned with corridors."""

from __future__ import annotations

import numpy as np

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import flat_kernel
from ccpp_tui.planner.flat import COVERED, FREE, FlatMap
from ccpp_tui.planner.flat_kernel import nearest_uncovered, new_path, push
from ccpp_tui.planner.kernels import inner_kernel, kernel, warm_up

#: the sweeps tried, as (lane directions, crossing directions, lanes per
#: corridor): the directions in order of preference; a sweep with lanes per
#: corridor turns its lanes, at each lane's end, along the longer of the two
#: uncovered runs through the cell
SWEEPS = (
    ("SN", "WE", False),
    ("EW", "NS", False),
    ("NS", "EW", True),
)


def lane_sweep(
    flat: FlatMap, origin: int, sweep: tuple[str, str, bool], to_cover: int
) -> tuple[np.ndarray, int]:
    """One complete coverage path from ``origin`` with the lanes of ``sweep`` (see the module).

    ``to_cover``: the cells the path will have covered beside the origin once
    it is complete if known, or more (the free cells: then the sweep searches
    for one more when it has covered all it can reach); returns the path and
    the cells it covered beside the origin.
    """
    lanes, crossing, per_corridor = sweep
    counters = np.zeros(flat_kernel.COUNTERS, dtype=np.int64)
    counters[flat_kernel.BASE] = COVERED + 1
    path, covered = lane_walk(
        flat.initial_states(),
        origin,
        np.array(flat.offsets(lanes + crossing), dtype=np.int64),
        np.array(flat.offsets(crossing + lanes), dtype=np.int64),
        per_corridor,
        to_cover,
        flat.pw,
        counters,
    )
    flat.searched += int(counters[flat_kernel.SEARCHED])
    # A copy: the walk's array has room to spare.
    return path.copy(), int(covered)


@kernel
def lane_walk(
    state: np.ndarray,
    origin: int,
    lane_offsets: np.ndarray,
    turned_offsets: np.ndarray,
    per_corridor: bool,
    to_cover: int,
    pw: int,
    counters: np.ndarray,
) -> tuple[np.ndarray, int]:
    """The walk of :func:`lane_sweep` on a flat state array, which it covers in place.

    ``lane_offsets``: the two lane directions, then the two crossing ones;
    ``turned_offsets`` the same for lanes turned with a corridor.
    """
    a0, a1, p0, p1 = lane_offsets[0], lane_offsets[1], lane_offsets[2], lane_offsets[3]
    t0, t1, t2, t3 = turned_offsets[0], turned_offsets[1], turned_offsets[2], turned_offsets[3]
    n, s, e, w = pw, -pw, 1, -1
    reached = np.empty(state.size, dtype=np.int64)
    way = np.empty(state.size, dtype=np.int64)
    no_values = np.empty(0, dtype=np.int64)
    state[origin] = COVERED
    path = new_path(state.size)
    path[0] = origin
    length = 1
    cur = origin
    covered = 0
    heading = 0
    while True:
        if heading in (a0, a1):
            # Along a lane, straight on while no side cell is a pocket, as the
            # rules below would (the cell ahead is the heading, the one behind
            # covered, so neither is a pocket; a side cell's fourth neighbour
            # is the current cell).  Most moves are made here.
            ahead = cur + heading
            while state[ahead] == FREE:
                c = cur + p0
                if state[c] == FREE and state[c + p0] and state[c + a0] and state[c + a1]:
                    break
                c = cur + p1
                if state[c] == FREE and state[c + p1] and state[c + a0] and state[c + a1]:
                    break
                cur = ahead
                state[cur] = COVERED
                path = push(path, length, cur)
                length += 1
                covered += 1
                ahead = cur + heading
        # Pockets first: a free neighbour walled in on all four sides (states
        # other than FREE are non-zero).
        nxt = 0
        for step in (a0, a1, p0, p1):
            c = cur + step
            if (
                state[c] == FREE
                and step != heading
                and state[c + n]
                and state[c + s]
                and state[c + e]
                and state[c + w]
            ):
                nxt = step
                break
        if nxt == 0:
            if (heading in (a0, a1)) and state[cur + heading] == FREE:
                nxt = heading
            elif per_corridor and _run(state, cur, p0) + _run(state, cur, p1) > _run(
                state, cur, a0
            ) + _run(state, cur, a1):
                # A lane ends where the corridor turns: turn the lanes with it.
                a0, a1, p0, p1, t0, t1, t2, t3 = t0, t1, t2, t3, a0, a1, p0, p1
                nxt = a0 if state[cur + a0] == FREE else a1
            elif state[cur + a0] == FREE:
                nxt = a0
            elif state[cur + a1] == FREE:
                nxt = a1
            else:
                open0 = state[cur + p0] == FREE
                open1 = state[cur + p1] == FREE
                if open0 and open1:
                    # Across to the side that closes off more (section IV).
                    cost0 = _closed(state, cur + p0, pw)
                    cost1 = _closed(state, cur + p1, pw)
                    if cost0 == cost1 and (heading in (p0, p1)):
                        nxt = heading
                    else:
                        nxt = p0 if cost0 >= cost1 else p1
                elif open0:
                    nxt = p0
                elif open1:
                    nxt = p1
                else:
                    if covered == to_cover:
                        return path[:length], covered
                    back = nearest_uncovered(state, cur, pw, no_values, reached, way, counters)
                    if back == 0:
                        return path[:length], covered
                    for i in range(back - 1):
                        path = push(path, length, way[i])
                        length += 1
                    if back > 1:
                        cur = way[back - 2]
                    nxt = way[back - 1] - cur
        heading = nxt
        cur += nxt
        state[cur] = COVERED
        path = push(path, length, cur)
        length += 1
        covered += 1


@inner_kernel
def _run(state: np.ndarray, cell: int, step: int) -> int:
    """Uncovered cells in a row from ``cell`` (not counted) in the direction ``step``."""
    count = 0
    cell += step
    while state[cell] == FREE:
        count += 1
        cell += step
    return count


@inner_kernel
def _closed(state: np.ndarray, cell: int, pw: int) -> int:
    """Section II's C-cost of ``cell``: its 8 neighbours that are walls or covered."""
    closed = 0
    for offset in (-pw - 1, -pw, -pw + 1, -1, 1, pw - 1, pw, pw + 1):
        if state[cell + offset]:
            closed += 1
    return closed


@warm_up
def _compile() -> list[np.ndarray]:
    grid = Grid.from_rows(["....#", ".#...", "....."])
    return [
        lane_sweep(FlatMap(grid), FlatMap(grid).index((0, 0)), sweep, 99)[0] for sweep in SWEEPS
    ]
