"""The wavefront planner before it was compiled (the tests' oracle).

Complete 4-connected wavefront coverage: descend a distance transform from the goal.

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

Time O(cells + cells searched by the backtracking).
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.planner import flat as compiled_flat
from ccpp_tui.planner.stepping import PathPlanner
from tests.planner.oracles.flat import BLOCKED, COVERED, FREE, WALL, FlatMap, planned_on


class PythonWavefrontPlanner(PathPlanner):
    """Descend the goal's distance transform; backtrack to the nearest uncovered cell."""

    def compute_path(self, flat: compiled_flat.FlatMap, origin: int) -> list[int]:
        return planned_on(wavefront_path)(flat, origin, self.order)


def wavefront_path(flat: FlatMap, origin: int, order: str) -> list[int]:
    """The wavefront's complete path from ``origin``, neighbours tried in ``order`` on a tie."""
    state = flat.state
    mirror = flat.mirror
    from_start = flat.distance_array(origin)
    uncovered = np.where(np.frombuffer(mirror, dtype=np.uint8) == FREE, from_start, -1)
    goal = int(np.argmax(uncovered))  # the first farthest in row order
    distance = flat.distances(goal)
    o0, o1, o2, o3 = flat.offsets(order)
    state[origin] = COVERED
    mirror[origin] = COVERED
    path = [origin]
    if uncovered[goal] <= 0:
        return path
    # Held back as a wall until the rest is covered.
    state[goal] = WALL
    mirror[goal] = BLOCKED
    cur = origin
    highest = distance.__getitem__
    while True:
        nxt = -1
        best = -1
        for c in (cur + o0, cur + o1, cur + o2, cur + o3):
            if state[c] == FREE and distance[c] > best:
                nxt = c
                best = distance[c]
        if nxt < 0:
            back = flat.nearest_uncovered(cur, lambda found: max(found, key=highest))
            if not back:
                break
            path.extend(back[:-1])
            nxt = back[-1]
        state[nxt] = COVERED
        mirror[nxt] = COVERED
        path.append(nxt)
        cur = nxt
    state[goal] = FREE
    mirror[goal] = FREE
    path.extend(flat.nearest_uncovered(cur))
    return path
