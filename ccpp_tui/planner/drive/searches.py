"""The improvement pass's searches: distances within a radius, and A* bridges between two cells.

The searches are compiled (:func:`_within`, :func:`_astar`, :func:`_route`);
the improvement pass's kernel calls them, and :class:`Bridges` keeps their
stamps between searches and remembers the bridges for a caller in Python.
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.planner.flat_kernel import push
from ccpp_tui.planner.kernels import inner_kernel, kernel, warm_up


class Stamps:
    """Searches over every passable cell, one origin at a time, and the paths back.

    A reached cell's stamp is the search's base plus 1 plus its distance from
    the origin, so one array serves every search without clearing (as in
    :func:`ccpp_tui.planner.flat_kernel.nearest_uncovered`).
    """

    def __init__(self, passable: bytes | bytearray | np.ndarray, pw: int) -> None:
        #: 1 on each cell a search may pass, as a flat uint8 array
        self.passable = np.frombuffer(bytes(passable), dtype=np.uint8).copy()
        self.pw = pw
        self.stamp = np.zeros(len(self.passable), dtype=np.int64)
        self.next_base = 0
        #: cells reached by the searches so far (the improvement pass's work)
        self.reached = 0

    def route(self, base: int, cell: int) -> list[int]:
        """A shortest path from the search's origin to ``cell``, both included, few turns."""
        path: list[int] = _route(self.stamp, base, cell, self.pw).tolist()
        return path


class Bridges(Stamps):
    """Shortest paths between two cells over every passable cell, one search at a time.

    A* (Hart, Nilsson and Raphael, 1968) with the grid distance to the goal as
    its estimate: every move changes the estimated length ``f`` (moves so far
    plus grid distance left) by 0 or 2, so the open cells sit in two buckets,
    ``f`` and ``f + 2``, and no heap is needed.  The search finishes the
    bucket of the goal's distance, so that every cell on a shortest path holds
    its exact distance from the origin and :meth:`route` walks back the same
    path as after a breadth-first search, in O(cells within the bounding
    region of the shortest paths) instead of O(distance squared).

    The passable cells never change, so :meth:`connect` remembers each
    answer: a later round of the improvement pass asks for many of the same
    bridges again.
    """

    def __init__(self, passable: bytes | bytearray | np.ndarray, pw: int) -> None:
        super().__init__(passable, pw)
        #: (origin, goal) -> the bridge found, or the longest length searched in vain
        self.known: dict[tuple[int, int], list[int] | int] = {}
        # The two buckets' stacks, kept between searches (they grow when full).
        self._buckets = (np.empty(64, dtype=np.int64), np.empty(64, dtype=np.int64))

    def connect(self, origin: int, longest: int, goal: int) -> list[int] | None:
        """A shortest path from ``origin`` to ``goal`` (both included) of at most ``longest`` moves.

        ``None`` when there is none.
        """
        known = self.known.get((origin, goal))
        if isinstance(known, list):
            return known if len(known) <= longest + 1 else None
        if known is not None and known >= longest:
            return None
        base = self.search(origin, longest, goal)
        if base < 0:
            self.known[origin, goal] = longest
            return None
        bridge = self.route(base, goal)
        self.known[origin, goal] = bridge
        return bridge

    def search(self, origin: int, longest: int, goal: int) -> int:
        """Search from ``origin`` to ``goal`` for a path of at most ``longest`` moves.

        Returns the search's base (for :meth:`route`), or -1 when there is no such path.
        """
        base = self.next_base
        self.next_base = base + longest + 4
        found, expanded, current, later = _astar(
            self.passable, self.stamp, *self._buckets, origin, longest, goal, base, self.pw
        )
        self._buckets = (current, later)
        self.reached += expanded
        return base if found else -1


@kernel
def _route(stamp: np.ndarray, base: int, cell: int, pw: int) -> np.ndarray:
    """The walk back of :meth:`Stamps.route`: a stamp lower at each step, straight on if it can."""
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


@kernel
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
    """The two-bucket A* of :meth:`Bridges.search`.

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


@warm_up
def _compile() -> list[int] | None:
    passable = np.ones(25, dtype=np.uint8)
    passable[:5] = passable[-5:] = passable[::5] = passable[4::5] = 0
    bridge = Bridges(passable, 5).connect(6, 4, 18)
    return bridge
