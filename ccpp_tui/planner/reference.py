"""The paper's planner written the straightforward way: a per-cell Python loop.

Gajjar et al., "Complete Coverage Path Planning Algorithm for Known 2D
Environment" (IEEE RTEICT 2017), sections II-V, coded as one would from the
paper: a 2D list of C-costs indexed ``[y][x]``, ``(x, y)`` tuples, a bounds
check on every neighbour, and a ``collections.deque`` breadth-first search
with a parent dictionary for backtracking.

It exists for two reasons.  It is the correctness oracle for the optimised
:class:`ccpp_tui.planner.CCostPlanner` (it shares none of its code, so the
two agreeing on a path means something), and it is the honest baseline of
``ccpp-tui bench``'s "times faster than a straightforward loop" ratio.

It follows the same rules, tie-breaks included: the greedy move takes the
uncovered orthogonal neighbour of highest C-cost, first in direction order on
a tie; a backtrack follows the first-found shortest path through covered
cells to the nearest uncovered cell, the highest-cost one at that distance,
first found on a tie.  Time O(cells + cells searched), like the fast planner,
with a larger constant.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner.base import DEFAULT_ORDER, check_order
from ccpp_tui.planner.plan import MoveKind

#: (dx, dy) of each direction letter; north is y + 1.
DIRECTION_STEPS = {"N": (0, 1), "S": (0, -1), "E": (1, 0), "W": (-1, 0)}

#: the 8 neighbours of a cell (section II)
RING = [(dx, dy) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dx or dy]


@dataclass(frozen=True)
class ReferencePlan:
    """The path and how each cell of it was reached."""

    path: list[Cell]
    kinds: list[MoveKind]


def reference_plan(
    grid: Grid, start: Cell | None = None, order: str = DEFAULT_ORDER
) -> ReferencePlan:
    """Plan complete coverage of ``grid`` cell by cell; see the module docstring."""
    width, height = grid.size
    blocked = grid.blocked.tolist()
    start = grid.effective_start if start is None else start
    if start is None or not grid.is_free(*start):
        raise ValueError(f"start {start} is not a free cell of the map")
    steps = [DIRECTION_STEPS[letter] for letter in check_order(order)]

    def is_free(x: int, y: int) -> bool:
        return 0 <= x < width and 0 <= y < height and not blocked[y][x]

    # Section II: a free cell's cost counts its 8 neighbours that are walls.
    cost = [[0] * width for _ in range(height)]
    for y in range(height):
        for x in range(width):
            if is_free(x, y):
                cost[y][x] = sum(1 for dx, dy in RING if not is_free(x + dx, y + dy))
    covered = [[False] * width for _ in range(height)]

    def cover(x: int, y: int) -> None:
        # Equation 1: each neighbour now has one uncovered neighbour fewer.
        covered[y][x] = True
        for dx, dy in RING:
            if 0 <= x + dx < width and 0 <= y + dy < height:
                cost[y + dy][x + dx] += 1

    def is_uncovered(x: int, y: int) -> bool:
        return is_free(x, y) and not covered[y][x]

    def greedy_next(x: int, y: int) -> Cell | None:
        # Section IV: the highest-cost uncovered neighbour, first in order on a tie.
        best: Cell | None = None
        for dx, dy in steps:
            nx, ny = x + dx, y + dy
            if is_uncovered(nx, ny) and (best is None or cost[ny][nx] > cost[best[1]][best[0]]):
                best = (nx, ny)
        return best

    def backtrack_path(origin: Cell) -> list[Cell]:
        # Section V: breadth-first through covered cells; the whole level on
        # which the first uncovered cell turns up is searched, then the
        # highest-cost uncovered cell of that level wins.
        parent: dict[Cell, Cell] = {origin: origin}
        distance = {origin: 0}
        frontier = deque([origin])
        target: Cell | None = None
        target_distance = -1
        while frontier:
            cell = frontier.popleft()
            if target is not None and distance[cell] > target_distance:
                break
            for dx, dy in steps:
                nxt = (cell[0] + dx, cell[1] + dy)
                if nxt in parent or not is_free(*nxt):
                    continue
                parent[nxt] = cell
                distance[nxt] = distance[cell] + 1
                if covered[nxt[1]][nxt[0]]:
                    frontier.append(nxt)
                elif target is None or cost[nxt[1]][nxt[0]] > cost[target[1]][target[0]]:
                    target = nxt
                    target_distance = distance[cell]
        if target is None:
            return []
        way = [target]
        while parent[way[-1]] != origin:
            way.append(parent[way[-1]])
        return way[::-1]

    path = [start]
    kinds = [MoveKind.START]
    cover(*start)
    while True:
        nxt = greedy_next(*path[-1])
        if nxt is not None:
            path.append(nxt)
            kinds.append(MoveKind.GREEDY)
            cover(*nxt)
            continue
        way = backtrack_path(path[-1])
        if not way:
            return ReferencePlan(path, kinds)
        path.extend(way)
        kinds.extend([MoveKind.BACKTRACK] * len(way))
        cover(*way[-1])
