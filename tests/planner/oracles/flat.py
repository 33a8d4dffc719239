"""The flat map and its searches as they were before they were compiled: the tests' oracle.

The pure-Python :class:`FlatMap` (a list of states, with numpy levels for
wide searches) that the boustrophedon, wavefront and spiral-STC oracles
beside it plan on.  :func:`python_flat` makes one for a product planner's
map, and :func:`planned_on` hands its search count back.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import flat as compiled_flat

FREE = 0
COVERED = 1
BLOCKED = 2  # a wall in the byte mirror
WALL = -1  # a wall in the state list

#: a search level this wide goes on in numpy (below it, Python is quicker)
WIDE_LEVEL = 160

#: (dx, dy) of each direction letter; north is y + 1.
DIRECTION_STEPS = {"N": (0, 1), "S": (0, -1), "E": (1, 0), "W": (-1, 0)}


class FlatMap:
    """``grid`` padded with a wall border, as a flat list of states."""

    def __init__(self, grid: Grid, covered: np.ndarray | None = None) -> None:
        """``covered``: an optional (height, width) mask of cells covered before the plan."""
        self.grid = grid
        width, height = grid.size
        self.pw = pw = width + 2
        self.size = pw * (height + 2)
        padded = np.full((height + 2, pw), BLOCKED, dtype=np.uint8)
        inner = padded[1:-1, 1:-1]
        inner[~grid.blocked] = FREE
        if covered is not None:
            inner[np.asarray(covered, dtype=bool) & ~grid.blocked] = COVERED
        self.initial = padded
        #: the current states; planners write COVERED into it
        self.state: list[int] = self._state_list()
        #: the states again as bytes, which numpy reads in place; planners
        #: write COVERED into both
        self.mirror = bytearray(padded.tobytes())
        # Search marks are above every COVERED value planners write.
        self._next_base = COVERED + 1
        self._wide_stamp: np.ndarray | None = None
        self._mirror_array: np.ndarray | None = None
        #: cells reached by searches so far
        self.searched = 0
        # The states before planning, kept from the first restore() on.
        self._before: list[int] | None = None

    def restore(self) -> None:
        """Every cell back to its state before planning (for a planner that tries several paths)."""
        if self._before is None:
            self._before = self._state_list()
        self.state[:] = self._before
        self.mirror[:] = self.initial.tobytes()

    def _state_list(self) -> list[int]:
        initial = self.initial.ravel().astype(np.int64)
        initial[initial == BLOCKED] = WALL
        state: list[int] = initial.tolist()
        return state

    def offset(self, direction: str) -> int:
        dx, dy = DIRECTION_STEPS[direction]
        return dx + dy * self.pw

    def offsets(self, order: str) -> tuple[int, ...]:
        return tuple(self.offset(d) for d in order)

    def index(self, cell: Cell) -> int:
        return (cell[1] + 1) * self.pw + cell[0] + 1

    def cell(self, index: int) -> Cell:
        y, x = divmod(index, self.pw)
        return (x - 1, y - 1)

    def reachable_mask(self, origin: int) -> np.ndarray:
        """The (height, width) mask of free cells 4-connected to ``origin``."""
        return np.frombuffer(self.reachable_flags(origin), dtype=bool).reshape(self.initial.shape)[
            1:-1, 1:-1
        ]

    def reachable_flags(self, origin: int) -> bytearray:
        """A flat bytearray, 1 on each passable cell 4-connected to ``origin``."""
        state = self.initial.ravel()
        open_ = bytearray((state != BLOCKED).tobytes())
        seen = bytearray(self.size)
        seen[origin] = 1
        open_[origin] = 0
        stack = [origin]
        pw = self.pw
        while stack:
            cell = stack.pop()
            for n in (cell + pw, cell - pw, cell + 1, cell - 1):
                if open_[n]:
                    open_[n] = 0
                    seen[n] = 1
                    stack.append(n)
        return seen

    def distances(self, origin: int) -> list[int]:
        """4-connected breadth-first distance of every cell from ``origin``; -1 if not reached."""
        distance, frontier, level = self._narrow_distances(origin)
        if not frontier:
            return distance
        wide: list[int] = self._wide_distances(distance, frontier, level).tolist()
        return wide

    def distance_array(self, origin: int) -> np.ndarray:
        """:meth:`distances` as a numpy array."""
        distance, frontier, level = self._narrow_distances(origin)
        if not frontier:
            return np.array(distance, dtype=np.int64)
        return self._wide_distances(distance, frontier, level)

    def _narrow_distances(self, origin: int) -> tuple[list[int], list[int], int]:
        """The distances' levels in Python while they are narrower than :data:`WIDE_LEVEL`.

        Returns the distances so far, the last level (empty when the search
        is over) and its number.
        """
        state = self.state
        distance = [-1] * self.size
        distance[origin] = 0
        frontier = [origin]
        pw = self.pw
        level = 0
        while frontier and len(frontier) < WIDE_LEVEL:
            level += 1
            following: list[int] = []
            push = following.append
            for cell in frontier:
                for n in (cell + pw, cell - pw, cell + 1, cell - 1):
                    if distance[n] < 0 and state[n] != WALL:
                        distance[n] = level
                        push(n)
            frontier = following
        return distance, frontier, level

    def _wide_distances(self, distance: list[int], frontier: list[int], level: int) -> np.ndarray:
        """The rest of the distances' levels in numpy, from ``frontier`` at ``level``."""
        reached = np.array(distance, dtype=np.int64)
        passable = np.frombuffer(self.mirror, dtype=np.uint8) != BLOCKED
        offsets = np.array([self.pw, -self.pw, 1, -1], dtype=np.intp)
        front = np.array(frontier, dtype=np.intp)
        while front.size:
            level += 1
            around = (front[:, None] + offsets).ravel()
            front = np.unique(around[(reached[around] < 0) & passable[around]])
            reached[front] = level
        return reached

    def nearest_uncovered(
        self, origin: int, choose: Callable[[list[int]], int] | None = None
    ) -> list[int]:
        """Section V: a shortest path over covered cells to the nearest uncovered one.

        Breadth-first from ``origin`` over covered cells, neighbours in
        ``NSEW`` order.  Without ``choose`` the first uncovered cell found is
        the target; with it, the level on which uncovered cells turn up is
        finished and ``choose`` picks among them.  Returns the path from the
        cell after ``origin`` to the target, or ``[]`` when no uncovered cell
        is reachable.  The path is walked back from the target a level at a
        time, straight on where it can be, so it is a shortest path with few
        turns.  Costs O(cells reached), which are added to :attr:`searched`.

        A reached covered cell's state becomes the search's base number plus
        its level, so one write marks it and the next search's higher base
        forgets it.  Most
        searches are a few short levels, quickest in Python (one or two,
        the commonest, without levels: :meth:`_near_uncovered`); once a level is
        :data:`WIDE_LEVEL` cells wide the rest runs in numpy on the
        :attr:`mirror` of the states, with the stamps in a numpy array.
        """
        state = self.state
        n, s, e, w = self.pw, -self.pw, 1, -1
        if choose is None:
            near = self._near_uncovered(origin)
            if near:
                return near
        base = self._next_base
        state[origin] = base + 1
        frontier = [origin]
        levels = [frontier]
        level = 1
        found: list[int] = []
        hit = found.append
        wide = False
        while frontier and not found:
            if len(frontier) >= WIDE_LEVEL:
                wide = True
                level, found = self._search_wide(levels, base, choose is not None)
                break
            level += 1
            self.searched += len(frontier)
            following: list[int] = []
            levels.append(following)
            push = following.append
            mark = base + level
            # Unrolled by direction: a loop over the four takes twice as long.
            # A covered entry at most ``base`` is not reached yet; 0 is free.
            for cell in frontier:
                c = cell + n
                v = state[c]
                if v > 0:
                    if v <= base:
                        state[c] = mark
                        push(c)
                elif v == 0:
                    hit(c)
                c = cell + s
                v = state[c]
                if v > 0:
                    if v <= base:
                        state[c] = mark
                        push(c)
                elif v == 0:
                    hit(c)
                c = cell + e
                v = state[c]
                if v > 0:
                    if v <= base:
                        state[c] = mark
                        push(c)
                elif v == 0:
                    hit(c)
                c = cell + w
                v = state[c]
                if v > 0:
                    if v <= base:
                        state[c] = mark
                        push(c)
                elif v == 0:
                    hit(c)
                if found and choose is None:
                    break
            frontier = following
        self._next_base = base + level + 2
        if not found:
            return []
        target = found[0] if choose is None else choose(found)
        return self._walk_back(target, base, level, wide)

    def _near_uncovered(self, origin: int) -> list[int]:
        """:meth:`nearest_uncovered` when an uncovered cell is one or two moves away, else ``[]``.

        Most dead ends have one two moves away.  The same target and path as
        the breadth-first search, without marks: the first uncovered cell in
        the search's order (the origin's neighbours in ``NSEW`` order, then
        theirs), reached from the first of its neighbours next to the origin
        that the walk back tries.
        """
        state = self.state
        pw = self.pw
        around = (origin + pw, origin - pw, origin + 1, origin - 1)
        for cell in around:
            if state[cell] == FREE:
                self.searched += 1
                return [cell]
        for step in around:
            if state[step] > 0:
                for cell in (step + pw, step - pw, step + 1, step - 1):
                    if state[cell] == FREE:
                        # As the search counts: the origin, then its covered neighbours.
                        self.searched += 1 + sum(1 for c in around if state[c] > 0)
                        for via in (cell - pw, cell + pw, cell - 1, cell + 1):
                            if via in around and state[via] > 0:
                                return [via, cell]
        return []

    def _search_wide(
        self, levels: list[list[int]], base: int, whole_level: bool
    ) -> tuple[int, list[int]]:
        """The rest of :meth:`nearest_uncovered` in numpy; returns the last level and the hits."""
        if self._wide_stamp is None:
            self._wide_stamp = np.zeros(self.size, dtype=np.int64)
            self._mirror_array = np.frombuffer(self.mirror, dtype=np.uint8)
        wide_stamp = self._wide_stamp
        mirror = self._mirror_array
        assert mirror is not None  # made with the stamps
        for number, cells in enumerate(levels, start=1):
            wide_stamp[np.array(cells, dtype=np.intp)] = base + number
        level = len(levels)
        front = np.array(levels[-1], dtype=np.intp)
        offsets = np.array([self.pw, -self.pw, 1, -1], dtype=np.intp)
        while front.size:
            self.searched += front.size
            level += 1
            around = (front[:, None] + offsets).ravel()
            around = around[(wide_stamp[around] <= base) & (mirror[around] <= COVERED)]
            if around.size == 0:
                return level, []
            free = mirror[around] == FREE
            if free.any():
                hits = around[free]
                return level, (hits.tolist() if whole_level else [int(hits[0])])
            wide_stamp[around] = base + level
            front = np.unique(around)
        return level, []

    def _walk_back(self, target: int, base: int, level: int, wide: bool) -> list[int]:
        """The path from the origin's successor to ``target``, a level lower at each step."""
        stamp = self.state
        wide_stamp = self._wide_stamp if wide else None
        path = [target]
        cell = target
        step = 0
        steps = (self.pw, -self.pw, 1, -1)
        for down in range(base + level - 1, base + 1, -1):
            if step and (
                stamp[cell - step] == down
                or (wide_stamp is not None and wide_stamp[cell - step] == down)
            ):
                cell -= step
            else:
                for step in steps:
                    before = cell - step
                    if stamp[before] == down or (
                        wide_stamp is not None and wide_stamp[before] == down
                    ):
                        cell = before
                        break
            path.append(cell)
        path.reverse()
        return path

    def path_xy(self, indices: list[int]) -> np.ndarray:
        """Flat indices as an (n, 2) int array of ``(x, y)``."""
        flat = np.fromiter(indices, dtype=np.intp, count=len(indices))
        y, x = np.divmod(flat, self.pw)
        return np.stack([x - 1, y - 1], axis=1)


def planned_on(
    plan_path: Callable[[FlatMap, int, str], list[int]],
) -> Callable[[compiled_flat.FlatMap, int, str], list[int]]:
    """``plan_path`` on a pure-Python copy of a product map, its search count handed back."""

    def on_product_map(flat: compiled_flat.FlatMap, origin: int, order: str) -> list[int]:
        covered = (flat.initial == COVERED)[1:-1, 1:-1]
        python = FlatMap(flat.grid, covered)
        path = plan_path(python, origin, order)
        flat.searched += python.searched
        return path

    return on_product_map
