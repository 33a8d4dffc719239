"""Complete 4-connected wavefront coverage: descend a distance transform from the goal.

A. Zelinsky, R. A. Jarvis, J. C. Byrne and S. Yuta, "Planning paths of
complete coverage of an unstructured environment by a mobile robot",
International Conference on Advanced Robotics (1993), as PythonRobotics'
``WavefrontCPP`` plans it: a distance transform spreads from a goal cell, and
the robot starts elsewhere and keeps moving to the unvisited neighbour
farthest from the goal, so it sweeps bands of equal distance and ends at the
goal.  PythonRobotics uses 8 neighbours, jumps back along its path at a dead
end and stops at the goal; here it is made 4-connected and complete:

* the transform is a 4-connected breadth-first distance from the goal, which
  is the uncovered reachable cell farthest from the start (the first in row
  order on a tie), so the descent has the whole map to cover;
* the next cell is the uncovered orthogonal neighbour with the highest
  distance, the first in direction order on a tie;
* at a dead end the robot drives a shortest path over covered cells to the
  nearest uncovered cell, the one with the highest distance on that level
  (section V of Gajjar et al. with the transform as its tie-break);
* the goal is held back until every other reachable cell is covered, then
  taken last.  The farthest cell never cuts others off from the start (any
  cell behind it would be farther), so holding it back strands nothing.

The walk and the distance transforms are compiled (:func:`wavefront_walk`).
Time O(cells + cells searched by the backtracking).
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import flat_kernel
from ccpp_tui.planner.flat import COVERED, FREE, WALL, FlatMap
from ccpp_tui.planner.flat_kernel import distances, nearest_uncovered, new_path, push
from ccpp_tui.planner.kernels import kernel, warm_up
from ccpp_tui.planner.stepping import PathPlanner


class WavefrontPlanner(PathPlanner):
    """Descend the goal's distance transform; backtrack to the nearest uncovered cell."""

    def compute_path(self, flat: FlatMap, origin: int) -> np.ndarray:
        return wavefront_path(flat, origin, self.order)


def wavefront_path(flat: FlatMap, origin: int, order: str) -> np.ndarray:
    """The wavefront's complete path from ``origin``, neighbours tried in ``order`` on a tie."""
    counters = np.zeros(flat_kernel.COUNTERS, dtype=np.int64)
    counters[flat_kernel.BASE] = COVERED + 1
    path = wavefront_walk(
        flat.initial_states(), origin, np.array(flat.offsets(order), dtype=np.int64), flat.pw,
        counters,
    )  # fmt: skip
    flat.searched += int(counters[flat_kernel.SEARCHED])
    return path


@kernel
def wavefront_walk(
    state: np.ndarray, origin: int, offsets: np.ndarray, pw: int, counters: np.ndarray
) -> np.ndarray:
    """The walk of :func:`wavefront_path` on a flat state array, which it covers in place."""
    reached = np.empty(state.size, dtype=np.int64)
    way = np.empty(state.size, dtype=np.int64)
    no_values = np.empty(0, dtype=np.int64)
    distance = np.empty(state.size, dtype=np.int64)
    # The goal: the uncovered cell farthest from the start, the first in row order.
    distances(state, origin, pw, distance, reached)
    goal = origin
    for cell in range(state.size):
        if state[cell] == FREE and distance[cell] > distance[goal]:
            goal = cell
    farthest = distance[goal] if state[goal] == FREE else 0
    distances(state, goal, pw, distance, reached)
    state[origin] = COVERED
    path = new_path(state.size)
    path[0] = origin
    length = 1
    if farthest <= 0:
        return path[:length]
    # Held back as a wall until the rest is covered.
    state[goal] = WALL
    cur = origin
    while True:
        nxt = -1
        best = -1
        for offset in offsets:
            c = cur + offset
            if state[c] == FREE and distance[c] > best:
                nxt = c
                best = distance[c]
        if nxt < 0:
            back = nearest_uncovered(state, cur, pw, distance, reached, way, counters)
            if back == 0:
                break
            for i in range(back - 1):
                path = push(path, length, way[i])
                length += 1
            nxt = way[back - 1]
        state[nxt] = COVERED
        path = push(path, length, nxt)
        length += 1
        cur = nxt
    state[goal] = FREE
    back = nearest_uncovered(state, cur, pw, no_values, reached, way, counters)
    for i in range(back):
        path = push(path, length, way[i])
        length += 1
    return path[:length]


@warm_up
def _compile() -> np.ndarray:
    grid = Grid.from_rows([".#..", "....", "...#"])
    return WavefrontPlanner(grid, (0, 0)).path_xy()
