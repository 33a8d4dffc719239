"""The boustrophedon planner before it was compiled (the tests' oracle).

Boustrophedon coverage with breadth-first backtracking, a BA*-style baseline.

After H. H. Viet, V.-H. Dang, M. N. U. Laskar and T. Chung, "BA*: an online
complete coverage algorithm for cleaning robots", Applied Intelligence 39
(2013), reduced to a known grid: the robot moves to the first uncovered
orthogonal neighbour in direction order (``NSEW``: north first, so it sweeps
north-south lanes and steps east between them); at a dead end it drives the
shortest 4-connected path over covered cells to the nearest uncovered cell
(breadth-first, the first found on the nearest level) and sweeps on from
there.  Complete: every cell reachable from the start is covered.

Time O(cells + cells searched by the backtracking).
"""

from __future__ import annotations

from ccpp_tui.planner import flat as compiled_flat
from ccpp_tui.planner.stepping import PathPlanner
from tests.planner.oracles.flat import COVERED, FREE, FlatMap, planned_on


class PythonBoustrophedonPlanner(PathPlanner):
    """First uncovered neighbour in direction order; BFS to the nearest at a dead end."""

    def compute_path(self, flat: compiled_flat.FlatMap, origin: int) -> list[int]:
        return planned_on(boustrophedon_path)(flat, origin, self.order)


def boustrophedon_path(flat: FlatMap, origin: int, order: str) -> list[int]:
    """The boustrophedon's complete path from ``origin``, neighbours tried in ``order``."""
    state = flat.state
    mirror = flat.mirror
    o0, o1, o2, o3 = flat.offsets(order)
    state[origin] = COVERED
    mirror[origin] = COVERED
    path = [origin]
    add = path.append
    cur = origin
    while True:
        # Unrolled: this runs once per covered cell.
        if state[cur + o0] == FREE:
            cur += o0
        elif state[cur + o1] == FREE:
            cur += o1
        elif state[cur + o2] == FREE:
            cur += o2
        elif state[cur + o3] == FREE:
            cur += o3
        else:
            back = flat.nearest_uncovered(cur)
            if not back:
                return path
            path.extend(back)
            cur = back[-1]
            state[cur] = COVERED
            mirror[cur] = COVERED
            continue
        state[cur] = COVERED
        mirror[cur] = COVERED
        add(cur)
