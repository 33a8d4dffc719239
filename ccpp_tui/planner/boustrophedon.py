"""Boustrophedon coverage with breadth-first backtracking, a BA*-style baseline.

After H. H. Viet, V.-H. Dang, M. N. U. Laskar and T. Chung, "BA*: an online
complete coverage algorithm for cleaning robots", Applied Intelligence 39
(2013), reduced to a known grid: the robot moves to the first uncovered
orthogonal neighbour in direction order (``NSEW``: north first, so it sweeps
north-south lanes and steps east between them); at a dead end it drives the
shortest 4-connected path over covered cells to the nearest uncovered cell
(breadth-first, the first found on the nearest level) and sweeps on from
there.  Complete: every cell reachable from the start is covered.

The walk is compiled (:func:`boustrophedon_walk`).  Time O(cells + cells
searched by the backtracking).
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import flat_kernel
from ccpp_tui.planner.flat import COVERED, FREE, FlatMap
from ccpp_tui.planner.flat_kernel import nearest_uncovered, new_path, push
from ccpp_tui.planner.kernels import kernel, warm_up
from ccpp_tui.planner.stepping import PathPlanner


class BoustrophedonPlanner(PathPlanner):
    """First uncovered neighbour in direction order; BFS to the nearest at a dead end."""

    def compute_path(self, flat: FlatMap, origin: int) -> np.ndarray:
        return boustrophedon_path(flat, origin, self.order)


def boustrophedon_path(flat: FlatMap, origin: int, order: str) -> np.ndarray:
    """The boustrophedon's complete path from ``origin``, neighbours tried in ``order``."""
    counters = np.zeros(flat_kernel.COUNTERS, dtype=np.int64)
    counters[flat_kernel.BASE] = COVERED + 1
    path = boustrophedon_walk(
        flat.initial_states(), origin, np.array(flat.offsets(order), dtype=np.int64), flat.pw,
        counters,
    )  # fmt: skip
    flat.searched += int(counters[flat_kernel.SEARCHED])
    return path


@kernel
def boustrophedon_walk(
    state: np.ndarray, origin: int, offsets: np.ndarray, pw: int, counters: np.ndarray
) -> np.ndarray:
    """The walk of :func:`boustrophedon_path` on a flat state array, which it covers in place."""
    path = new_path(state.size)
    reached = np.empty(state.size, dtype=np.int64)
    way = np.empty(state.size, dtype=np.int64)
    no_values = np.empty(0, dtype=np.int64)
    state[origin] = COVERED
    path[0] = origin
    length = 1
    cur = origin
    while True:
        nxt = -1
        for offset in offsets:
            if state[cur + offset] == FREE:
                nxt = cur + offset
                break
        if nxt < 0:
            back = nearest_uncovered(state, cur, pw, no_values, reached, way, counters)
            if back == 0:
                return path[:length]
            for i in range(back - 1):
                path = push(path, length, way[i])
                length += 1
            nxt = way[back - 1]
        state[nxt] = COVERED
        path = push(path, length, nxt)
        length += 1
        cur = nxt


@warm_up
def _compile() -> np.ndarray:
    grid = Grid.from_rows([".#..", "....", "...#"])
    return BoustrophedonPlanner(grid, (0, 0)).path_xy()
