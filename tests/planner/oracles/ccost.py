"""The C-cost planner as it was before its loops were compiled: the tests' oracle.

The pure-Python planner of Gajjar et al. (IEEE RTEICT 2017) that
:class:`ccpp_tui.planner.ccost.CCostPlanner` compiles: a flat list of
``cost + 16 * state`` entries, its move loop unrolled, the two-away answer,
the fenced breadth-first search and its numpy levels.  The compiled planner
must plan the same path, cell for cell, with the same kinds and statistics
(and search the same cells); see tests/planner/test_compiled_ccost.py.
"""

from __future__ import annotations

import time
from array import array
from collections.abc import Callable
from itertools import chain

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner.base import DEFAULT_ORDER, GridViews, check_order
from ccpp_tui.planner.base import count_neighbours as _count_neighbours
from ccpp_tui.planner.metrics import PlanStats, RobotModel, count_turns
from ccpp_tui.planner.plan import (
    _KIND_OF_CODE,
    BACK_ARRIVE,
    BACK_REVISIT,
    GREEDY,
    START,
    Move,
    MoveKind,
    Plan,
    PlannerState,
    kinds_of,
)

# Cell states, as :meth:`CCostPlanner.row_covered` reports them.
FREE = 0
COVERED = 1
BLOCKED = 2

# A flat ``_cells`` entry is ``cost + 16 * state``: free cells are below 16,
# covered ones from 16 to 31, blocked ones from 32 to 47.  Covering a cell
# adds _COVER_TAG; its neighbours' costs rise by adding 1.
_COST_MASK = 15
_COVER_TAG = 16
_FREE_LIMIT = 16  # entries below this are free and uncovered; below 32, passable
# A search adds _SEARCH_MARKS[d] (d the index of the direction it arrived by)
# to a passable entry, or _ORIGIN_MARK to the origin: 64 and more is "reached",
# ``(entry >> 5) - 2`` gives d back, and ``entry & 31`` undoes the mark.
_SEARCH_MARKS = (64, 96, 128, 160)
_ORIGIN_MARK = 192
_UNMARK = 31
# A search level this wide goes on in numpy (below it, Python is quicker),
# which marks reached cells in the state mirror by adding _WIDE_REACHED.
_WIDE_LEVEL = 160
_WIDE_REACHED = 4
_NO_CLAIM = np.iinfo(np.intp).max
# A search that finds no uncovered cell within this many levels is fenced in
# from then on (_breadth_first); it looks for the nearest uncovered cells in
# a square of at least _FRONTIER_RADIUS around its origin.  Ten levels: from
# 6 to 14 the random 10%-obstacle maps plan alike, fewer pay for more fences.
_NEAR_LEVELS = 10
_FRONTIER_RADIUS = 24
# The fence's first bound on the distance, over its L1 lower bound: on the
# random 10%-obstacle maps it holds for 55 fenced searches in 56 at
# 1000x1000 and 43 in 44 at 2000x2000.  A slack of 2 holds for 13 in 14; its
# narrower boxes save 4% of the cells searched at 1000x1000, but its second
# tries cost 10% more at 2000x2000.
_BOUND_SLACK = 4
# A fenced entry: _FENCE added in ``_cells`` (no longer below 32, passable),
# and while numpy levels run, _FENCED in the state mirror (above COVERED).
_FENCE = 256
_FENCED = 8

# What the move loop reads in one go (see reset()): cells, states, path,
# path.append, kinds.append, backtrack queue, the four direction offsets, the ring.
_LoopState = tuple[
    list[int],
    bytearray,
    "array[int]",
    Callable[[int], None],
    Callable[[int], None],
    list[int],
    int,
    int,
    int,
    int,
    tuple[int, ...],
]

# bytes.translate table: a flat cell entry (no search marks) -> its state.
_STATE_OF_ENTRY = bytes(min(entry >> 4, 255) for entry in range(256))

# Builds a Move without the keyword handling of Move.__new__.
_new_tuple = tuple.__new__


class PythonCCostPlanner(GridViews):
    """The paper's planner as a state machine over one map.

    The start cell is covered on construction (move 0).  Then :meth:`step`
    makes one move, :meth:`step_back` undoes one, :meth:`run` goes to the end.
    """

    def __init__(
        self,
        grid: Grid,
        start: Cell | None = None,
        order: str = DEFAULT_ORDER,
        covered: np.ndarray | None = None,
    ) -> None:
        """Plan ``grid`` from ``start`` (default: the map's start).

        ``covered`` is an optional (height, width) bool mask of cells already
        covered, for replanning part-way through a run: they count in the
        C-costs as covered, may be driven over, and are never targets.
        """
        start = grid.effective_start if start is None else start
        if start is None or not grid.is_free(*start):
            raise ValueError(f"start {start} is not a free cell of the map")
        self.grid = grid
        self.start: Cell = start
        self.order = check_order(order)
        width, height = grid.size
        self._pw = pw = width + 2
        step_of = {"N": pw, "S": -pw, "E": 1, "W": -1}
        self._order_offsets = tuple(step_of[d] for d in self.order)
        #: the 8 neighbours: SW, S, SE, W, E, NW, N, NE
        self._ring = (-pw - 1, -pw, -pw + 1, -1, 1, pw - 1, pw, pw + 1)

        padded = np.ones((height + 2, pw), dtype=bool)
        padded[1:-1, 1:-1] = grid.blocked
        state = np.where(padded, BLOCKED, FREE).astype(np.uint8)
        if covered is not None:
            state[1:-1, 1:-1][np.asarray(covered, dtype=bool) & ~grid.blocked] = COVERED
        # Section II: a free cell's cost counts its blocked 8-neighbours
        # (outside the map included, thanks to the padding); equation 1 adds
        # the covered ones.
        cost = np.zeros(padded.shape, dtype=np.intp)
        cost[1:-1, 1:-1] = _count_neighbours(state != FREE)
        cost += _COVER_TAG * state
        self._initial_cells: list[int] = cost.ravel().tolist()
        self._initial_state = state.tobytes()
        self._offsets_array = np.array(self._order_offsets, dtype=np.intp)
        # Arrival directions and first-claim scratch of the numpy search levels.
        self._arrived: np.ndarray | None = None
        self._claim: np.ndarray | None = None
        self._initial_covered = int(np.count_nonzero(state == COVERED))
        self._free_count = grid.free_count
        #: cells expanded by backtracking searches since construction
        self.searched = 0
        #: seconds spent in those searches
        self.search_seconds = 0.0
        self._reachable: int | None = None
        self._run_seconds = 0.0
        self.reset()

    # -- state -------------------------------------------------------------

    def reset(self) -> None:
        """Back to move 0: only the start (and any pre-covered cells) covered."""
        self._cells = list(self._initial_cells)
        # The states alone, mirrored in bytes that numpy can read in place.
        self._state = bytearray(self._initial_state)
        self._state_array = np.frombuffer(self._state, dtype=np.uint8)
        self._queue: list[int] = []
        self._done = False
        self._covered = self._initial_covered
        start = self._index(self.start)
        # Packed, 8 bytes a move (a list holds a 32-byte int object per move).
        self._path = array("q", [start])
        self._kinds = bytearray([START])
        if self._cells[start] < _FREE_LIMIT:
            self._cover(start)
        # Covered cells that the moves did not cover; revisits count against it.
        self._base_covered = self._covered
        o0, o1, o2, o3 = self._order_offsets
        self._loop_state: _LoopState = (
            self._cells,
            self._state,
            self._path,
            self._path.append,
            self._kinds.append,
            self._queue,
            o0,
            o1,
            o2,
            o3,
            self._ring,
        )

    @property
    def state(self) -> PlannerState:
        if self._done:
            return PlannerState.DONE
        return PlannerState.BACKTRACKING if self._queue else PlannerState.COVERING

    @property
    def done(self) -> bool:
        return self._done

    @property
    def steps(self) -> int:
        """Moves made so far (the start is move 0)."""
        return len(self._path) - 1

    @property
    def position(self) -> Cell:
        return self._cell(self._path[-1])

    @property
    def last_move(self) -> Move:
        return self._move_at(len(self._path) - 1)

    @property
    def covered_count(self) -> int:
        return self._covered

    def move_at(self, step: int) -> Move:
        """Move number ``step`` of the path so far."""
        if not 0 <= step < len(self._path):
            raise IndexError(step)
        return self._move_at(step)

    def cost(self, x: int, y: int) -> int | None:
        """The C-cost of cell (x, y) now; ``None`` (infinite) for an obstacle."""
        entry = self._cells[(y + 1) * self._pw + x + 1]
        return None if entry >> 4 == BLOCKED else entry & _COST_MASK

    def is_covered(self, x: int, y: int) -> bool:
        return self._cells[(y + 1) * self._pw + x + 1] >> 4 == COVERED

    def row_costs(self, y: int, x0: int = 0, x1: int | None = None) -> list[int]:
        """C-costs of row ``y``, columns ``x0`` to ``x1`` (exclusive); ignore obstacle entries."""
        base = (y + 1) * self._pw + 1
        row = self._cells[base + x0 : base + (self.grid.width if x1 is None else x1)]
        return [entry & _COST_MASK for entry in row]

    def row_covered(self, y: int, x0: int = 0, x1: int | None = None) -> bytes:
        """Covered flags (1) of row ``y`` from ``x0`` to ``x1``; 0 free, 2 obstacle."""
        base = (y + 1) * self._pw + 1
        row = self._cells[base + x0 : base + (self.grid.width if x1 is None else x1)]
        return bytes(row).translate(_STATE_OF_ENTRY)

    def path_codes(self) -> bytes:
        """How each cell of the path so far was reached, as plan.py's move codes."""
        return bytes(self._kinds)

    def path_kinds(self) -> list[MoveKind]:
        return kinds_of(self.path_codes())

    def reachable_count(self) -> int:
        """Free cells reachable from the start (flood fill, cached)."""
        if self._done:
            return self._covered
        if self._reachable is None:
            # Passable at move 0 and not yet seen: 1; the fill zeroes what it reaches.
            open_ = bytearray(np.frombuffer(self._initial_state, dtype=np.uint8) != BLOCKED)
            origin = self._index(self.start)
            open_[origin] = 0
            stack = [origin]
            reached = 1
            o0, o1, o2, o3 = self._order_offsets
            while stack:
                cell = stack.pop()
                for n in (cell + o0, cell + o1, cell + o2, cell + o3):
                    if open_[n]:
                        open_[n] = 0
                        reached += 1
                        stack.append(n)
            self._reachable = reached
        return self._reachable

    # -- moving ------------------------------------------------------------

    def step(self) -> Move | None:
        """Make one move and return it, or ``None`` when coverage is done."""
        if self._advance(1) == 0:
            return None
        return self._move_at(len(self._path) - 1)

    def step_back(self) -> Move | None:
        """Undo the last move and return it, or ``None`` at move 0.

        Exact: afterwards every C-cost equals its value before that move.
        """
        if len(self._path) == 1:
            return None
        undone = self._move_at(len(self._path) - 1)
        cell = self._path.pop()
        code = self._kinds.pop()
        if code != GREEDY and self._kinds[-1] == BACK_REVISIT:
            # Still inside the same backtrack path: put the cell back in front.
            self._queue.append(cell)
        else:
            # Back to where the path was chosen: it is chosen again when needed.
            self._queue.clear()
        if code != BACK_REVISIT:
            self._uncover(cell)
        self._done = False
        return undone

    def advance(self, moves: int) -> int:
        """Make up to ``moves`` moves at batch speed; return how many were made.

        For callers that plan in slices (to stay cancellable) and need no
        :class:`Move` per step.
        """
        return self._advance(moves) if moves > 0 else 0

    def run(self, max_moves: int | None = None) -> Plan:
        """Run to the end (or ``max_moves`` more moves) and return the plan."""
        began = time.perf_counter()
        self._advance(-1 if max_moves is None else max_moves)
        self._run_seconds = time.perf_counter() - began
        return self.plan()

    def backtrack_starts(self) -> list[int]:
        """Move numbers at which the backtracking episodes so far begin.

        Every episode opens with a revisit (a dead end has no uncovered
        orthogonal neighbour), so an episode begins at each revisit that does
        not follow another revisit; back-to-back episodes are told apart.
        """
        codes = np.frombuffer(bytes(self._kinds), dtype=np.uint8)
        revisit = codes == BACK_REVISIT
        begins = revisit.copy()
        begins[1:] &= ~revisit[:-1]
        starts: list[int] = np.flatnonzero(begins).tolist()
        return starts

    def path_xy(self) -> np.ndarray:
        """The path so far as an (moves + 1, 2) int array of ``(x, y)``."""
        indices = np.frombuffer(self._path, dtype=np.int64)
        y, x = np.divmod(indices, self._pw)
        xy = np.empty((len(indices), 2), dtype=np.intp)
        np.subtract(x, 1, out=xy[:, 0])
        np.subtract(y, 1, out=xy[:, 1])
        return xy

    def stats(self, seconds: float | None = None, robot: RobotModel | None = None) -> PlanStats:
        """Metrics of the path so far; O(moves) numpy work, no Python loop."""
        return self._stats(self.path_xy(), seconds, robot)

    def plan(self, seconds: float | None = None, robot: RobotModel | None = None) -> Plan:
        """The path so far with its metrics."""
        xy = self.path_xy()
        return Plan(
            width=self.grid.width,
            height=self.grid.height,
            start=self.start,
            order=self.order,
            xy=xy,
            codes=self.path_codes(),
            unreachable=self._unreachable_cells() if self._done else [],
            stats=self._stats(xy, seconds, robot),
            searched=self.searched,
        )

    # -- internals ---------------------------------------------------------

    def _index(self, cell: Cell) -> int:
        return (cell[1] + 1) * self._pw + cell[0] + 1

    def _cell(self, index: int) -> Cell:
        y, x = divmod(index, self._pw)
        return (x - 1, y - 1)

    def _move_at(self, step: int) -> Move:
        code = self._kinds[step]
        y, x = divmod(self._path[step], self._pw)
        return _new_tuple(Move, (step, (x - 1, y - 1), _KIND_OF_CODE[code], code == BACK_REVISIT))

    def _stats(self, xy: np.ndarray, seconds: float | None, robot: RobotModel | None) -> PlanStats:
        robot = robot or RobotModel()
        moves = len(self._path) - 1
        turns = count_turns(xy)
        reachable = self.reachable_count()
        return PlanStats(
            moves=moves,
            covered=self._covered,
            reachable=reachable,
            unreachable=self._free_count - reachable,
            coverage=self._covered / reachable,
            revisits=moves - (self._covered - self._base_covered),
            turns=turns,
            backtracks=self._kinds.count(BACK_ARRIVE),
            seconds=self._run_seconds if seconds is None else seconds,
            drive_seconds=robot.drive_seconds(moves, turns),
        )

    def _entries(self) -> np.ndarray:
        """The inner (height, width) block of the flat cell entries, as an array."""
        height, width = self.grid.height, self.grid.width
        entries = np.array(self._cells, dtype=np.intp)
        return entries.reshape(height + 2, width + 2)[1:-1, 1:-1]

    def _unreachable_cells(self) -> list[Cell]:
        if self._covered == self._free_count:
            return []
        # The state mirror, not the entries: no list of every cell to convert.
        states = self._state_array.reshape(self.grid.height + 2, self._pw)
        ys, xs = np.nonzero(states[1:-1, 1:-1] == FREE)
        return list(zip(xs.tolist(), ys.tolist(), strict=True))

    def _cover(self, index: int) -> None:
        cells = self._cells
        cells[index] += _COVER_TAG
        self._state[index] = COVERED
        self._covered += 1
        for offset in self._ring:
            cells[index + offset] += 1

    def _uncover(self, index: int) -> None:
        cells = self._cells
        cells[index] -= _COVER_TAG
        self._state[index] = FREE
        self._covered -= 1
        for offset in self._ring:
            cells[index + offset] -= 1

    def _advance(self, limit: int) -> int:
        """Make up to ``limit`` moves (all, if negative); return how many were made.

        This is the planner's only move loop; it is written flat, with
        locals and unrolled neighbour tests, because it runs once per cell.
        It writes 16 and 32 where it means _FREE_LIMIT / _COVER_TAG and the
        passable limit, as does :meth:`_search`: a literal is a constant load,
        a module name a dictionary lookup, and these tests run several times
        per cell.
        """
        if self._done:
            return 0
        # One attribute read for all the loop's state: step() calls this per move.
        cells, state, path, add_to_path, add_kind, queue, o0, o1, o2, o3, ring = self._loop_state
        sw, s, se, w, e, nw, n, ne = ring
        cur = path[-1]
        made = 0
        revisits = 0
        while made != limit:
            if queue:
                nxt = queue.pop()
                if queue:
                    # Over covered ground: only the position changes.
                    add_to_path(nxt)
                    add_kind(BACK_REVISIT)
                    revisits += 1
                    cur = nxt
                    made += 1
                    continue
                add_kind(BACK_ARRIVE)
            else:
                # Section IV: the uncovered orthogonal neighbour of highest
                # C-cost (an entry below 16 is free and is its cost); strict
                # ">" keeps the first in direction order.
                nxt = -1
                best = -1
                c = cur + o0
                v = cells[c]
                if v < 16:
                    nxt = c
                    best = v
                c = cur + o1
                v = cells[c]
                if v < 16 and v > best:
                    nxt = c
                    best = v
                c = cur + o2
                v = cells[c]
                if v < 16 and v > best:
                    nxt = c
                    best = v
                c = cur + o3
                v = cells[c]
                if v < 16 and v > best:
                    nxt = c
                if nxt < 0:
                    # A dead end; nothing left to cover needs no search.
                    covered = self._covered + made - revisits
                    if covered == self._free_count or not self._search(cur):
                        self._done = True
                        break
                    continue
                add_kind(GREEDY)
            add_to_path(nxt)
            # Equation 1: the new cell is covered, each neighbour's cost rises.
            cells[nxt] += 16
            state[nxt] = COVERED
            cells[nxt + sw] += 1
            cells[nxt + s] += 1
            cells[nxt + se] += 1
            cells[nxt + w] += 1
            cells[nxt + e] += 1
            cells[nxt + nw] += 1
            cells[nxt + n] += 1
            cells[nxt + ne] += 1
            cur = nxt
            made += 1
        self._covered += made - revisits
        return made

    def _search(self, origin: int) -> bool:
        """Section V: queue the shortest path to the nearest uncovered cell.

        Breadth-first through covered cells, one level at a time; the level
        on which uncovered cells turn up is finished, and its highest-cost
        one, first found on a tie, is the target.  Returns False when no
        uncovered cell is reachable.  Most searches end within a few levels;
        one that goes past _NEAR_LEVELS goes on inside a fence.
        """
        began = time.perf_counter()
        distance = self._two_away(origin) or self._breadth_first(origin, _NEAR_LEVELS, 0)
        self.search_seconds += time.perf_counter() - began
        return distance > 0

    def _two_away(self, origin: int) -> int:
        """The search's answer when an uncovered cell is two moves away: 2, or 0 for none.

        Four dead ends in five on cluttered maps are answered so (a dead end
        has no uncovered neighbour: the nearest is two or more away).  The
        two levels are taken in the search's order, neighbours' neighbours
        in direction order, and the first highest-cost cell kept; a cell
        met twice is met first from its search parent, so no marks are
        needed.
        """
        cells = self._cells
        o0, o1, o2, o3 = self._order_offsets
        best = target = via = -1
        expanded = 1
        for step in (origin + o0, origin + o1, origin + o2, origin + o3):
            if cells[step] < 32:  # passable, so covered
                expanded += 1
                for cell in (step + o0, step + o1, step + o2, step + o3):
                    v = cells[cell]
                    if v < 16 and v > best:
                        best, target, via = v, cell, step
        if target < 0:
            return 0
        self.searched += expanded
        self._queue += (target, via)
        return 2

    def _breadth_first(self, origin: int, fence_level: int, bound: int) -> int:
        """The search of :meth:`_search`, fenced in from level ``fence_level`` on (-1: never).

        Queues the path to the target and returns its length, 0 for none.

        A plain search to distance D reaches every covered cell within D,
        about 2 D^2 of them, but the path can only use cells on a shortest
        path to an uncovered cell u at distance D.  For any bound >= D such
        a cell lies in the bounding box of the origin and u grown by
        (bound - |origin - u|_1) / 2 on each side (a path through x is at
        least |origin - x|_1 + |x - u|_1 long), and u is beside a covered
        cell (the one it is reached from).  With an obstacle here and there
        D is within a few cells of the L1 distance to the nearest such u,
        so the box holding those boxes is a narrow band (:meth:`_fence`).

        From ``fence_level`` on, the search keeps to that box: the level
        drops its cells outside, and the passable ring around the box is
        fenced off.  Every shortest path from the origin to a cell it needs
        stays in the box, so those cells are reached at their true levels,
        in the same order and from the same parents as without the fence: a
        target found within the bound is the plain search's, by the same
        path.  ``bound`` is the bound to fence for; 0 takes the L1 distance
        to the nearest uncovered cell plus _BOUND_SLACK.  Beyond the bound a
        target found is a real path, whose length is an exact bound for a
        second search.  Nothing found means the way leaves the box: the
        search runs again with twice the estimated bound, then unfenced (a
        maze, where distances are far above L1 ones, ends up there).

        Costs O(cells searched), which are added to :attr:`searched`: each
        reached entry is marked once and unmarked once.  Most searches are a
        few short levels, cheapest in Python; once a level is wide (a long
        way back over covered ground) the rest runs level by level in numpy,
        see :meth:`_search_wide`.
        """
        cells = self._cells
        o0, o1, o2, o3 = self._order_offsets
        m0, m1, m2, m3 = _SEARCH_MARKS
        cells[origin] += _ORIGIN_MARK
        frontier = [origin]
        marked = [frontier]
        reached_free: list[int] = []
        found_free = reached_free.append
        searched = 0
        target = -1
        wide = False
        estimated = not bound
        fence: list[int] | None = None
        level = 0
        while frontier:
            if level == fence_level:
                fenced = self._fence(origin, level, bound)
                if fenced is None:
                    break
                fence, bound, (low, high, left, right) = fenced
                pw = self._pw
                frontier = [c for c in frontier if low <= c < high and left <= c % pw <= right]
                if not frontier:
                    break
            if len(frontier) >= _WIDE_LEVEL:
                wide = True
                if fence is not None:
                    # Only the numpy levels read the state mirror.
                    self._state_array[fence] += _FENCED
                target, wide_searched = self._search_wide(frontier, marked)
                searched += wide_searched
                break
            level += 1
            searched += len(frontier)
            following: list[int] = []
            marked.append(following)
            push = following.append
            # Unrolled by direction: a loop over the four takes twice as long
            # per searched cell.  Below 32 is passable and unmarked; covered
            # cells (16 to 31) make the next level, free ones are targets.
            for cell in frontier:
                c = cell + o0
                v = cells[c]
                if v < 32:
                    cells[c] = v + m0
                    push(c) if v >= 16 else found_free(c)
                c = cell + o1
                v = cells[c]
                if v < 32:
                    cells[c] = v + m1
                    push(c) if v >= 16 else found_free(c)
                c = cell + o2
                v = cells[c]
                if v < 32:
                    cells[c] = v + m2
                    push(c) if v >= 16 else found_free(c)
                c = cell + o3
                v = cells[c]
                if v < 32:
                    cells[c] = v + m3
                    push(c) if v >= 16 else found_free(c)
            if reached_free:
                # The highest C-cost (an entry's low bits) wins; max() keeps the first.
                target = max(reached_free, key=lambda c: cells[c] & _COST_MASK)
                break
            frontier = following
        queue = self._queue
        if target >= 0:
            # Walk the marks back from the target; the queue is popped from the end.
            offsets = self._order_offsets
            arrived = self._arrived
            cell = target
            while cell != origin:
                queue.append(cell)
                v = cells[cell]
                # Cells the numpy levels reached carry no mark in ``cells``.
                direction = (v >> 5) - 2 if v >= 64 or not wide else int(arrived[cell])  # type: ignore[index]
                cell -= offsets[direction]
        marked.append(reached_free)
        for level_cells in marked:
            for c in level_cells:
                cells[c] &= _UNMARK
        self.searched += searched
        distance = len(queue)
        if fence is None:
            return distance
        for c in fence:
            cells[c] -= _FENCE
        if wide:
            self._state_array[fence] -= _FENCED
        if 0 < distance <= bound:
            return distance
        queue.clear()
        if distance:
            return self._breadth_first(origin, 0, distance)
        if estimated:
            return self._breadth_first(origin, 0, 2 * bound)
        return self._breadth_first(origin, -1, 0)

    def _fence(
        self, origin: int, level: int, bound: int
    ) -> tuple[list[int], int, tuple[int, int, int, int]] | None:
        """Fence in a search from ``origin`` that found nothing in ``level`` levels.

        See :meth:`_breadth_first`: the box that holds, for each uncovered
        cell u beside a covered one within L1 distance ``bound``, the box of
        the origin and u grown by (bound - |origin - u|_1) / 2.  A ``bound``
        of 0 becomes the L1 distance to the nearest u plus _BOUND_SLACK (at
        least ``level + 1``, which the search has shown).  The passable
        entries of the ring around the box get _FENCE added in ``_cells``,
        which no search passes (numpy levels add _FENCED in the state mirror
        when they start).  Returns the
        fence, the bound, and the box as flat indices from ``low`` to
        ``high`` (exclusive) and columns ``left`` to ``right``; None when no
        uncovered cell is beside a covered one, so none is reachable.
        """
        radius = max(bound, _FRONTIER_RADIUS)
        while True:
            distances, dys, dxs, whole_map = self._frontier_near(origin, radius)
            if distances.size:
                nearest = int(distances.min())
                if nearest <= radius or whole_map:
                    break
            elif whole_map:
                return None
            radius *= 2
        if not bound:
            bound = max(nearest + _BOUND_SLACK, level + 1)
            if bound > radius and not whole_map:
                distances, dys, dxs, _ = self._frontier_near(origin, bound)
        near = distances <= bound
        top = bottom = left = right = 0
        for distance, dy, dx in zip(
            distances[near].tolist(), dys[near].tolist(), dxs[near].tolist(), strict=True
        ):
            grow = (bound - distance) // 2
            top = min(top, dy - grow, -grow)
            bottom = max(bottom, dy + grow, grow)
            left = min(left, dx - grow, -grow)
            right = max(right, dx + grow, grow)
        pw = self._pw
        y, x = divmod(origin, pw)
        # The box keeps off the map's wall border, so the ring stays on the map.
        y0 = max(y + top, 1)
        y1 = min(y + bottom, len(self._cells) // pw - 2)
        x0 = max(x + left, 1)
        x1 = min(x + right, pw - 2)
        ring = chain(
            range((y0 - 1) * pw + x0 - 1, (y0 - 1) * pw + x1 + 2),
            range((y1 + 1) * pw + x0 - 1, (y1 + 1) * pw + x1 + 2),
            range(y0 * pw + x0 - 1, (y1 + 1) * pw, pw),
            range(y0 * pw + x1 + 1, (y1 + 1) * pw, pw),
        )
        cells = self._cells
        fence = [cell for cell in ring if cells[cell] < 32]
        for cell in fence:
            cells[cell] += _FENCE
        return fence, bound, (y0 * pw, (y1 + 1) * pw, x0, x1)

    def _frontier_near(
        self, origin: int, radius: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
        """The uncovered cells beside covered ones in the square of ``radius`` around ``origin``.

        That square holds every cell within L1 distance ``radius``.  Returns
        their L1 distances from the origin, their rows and columns relative
        to it, and whether the square holds the whole map.  A few numpy
        operations on the state mirror.
        """
        y, x = divmod(origin, self._pw)
        rows = self._state_array.reshape(-1, self._pw)
        top, left = max(y - radius - 1, 0), max(x - radius - 1, 0)
        # One cell more on each side, for the neighbours of the square's rim.
        window = rows[top : y + radius + 2, left : x + radius + 2]
        covered = window == COVERED
        beside = covered[:-2, 1:-1] | covered[2:, 1:-1]
        beside |= covered[1:-1, :-2]
        beside |= covered[1:-1, 2:]
        beside &= window[1:-1, 1:-1] == FREE
        dys, dxs = np.nonzero(beside)
        dys += top + 1 - y
        dxs += left + 1 - x
        return np.abs(dys) + np.abs(dxs), dys, dxs, window.shape == rows.shape

    def _search_wide(self, frontier: list[int], marked: list[list[int]]) -> tuple[int, int]:
        """The rest of :meth:`_breadth_first`, a few numpy array operations per level.

        The same breadth-first order: a level's neighbours are taken cell by
        cell in direction order, and the first to reach a cell is its parent
        (``np.minimum.at`` keeps the first position per cell).  Reached cells
        get _WIDE_REACHED added in the ``_state`` mirror, taken off again at
        the end; their arrival direction is kept in ``_arrived``.  Returns
        the target (-1 for none) and the cells searched.
        """
        size = len(self._cells)
        if self._arrived is None:
            self._arrived = np.zeros(size, dtype=np.uint8)
            self._claim = np.full(size, _NO_CLAIM, dtype=np.intp)
        arrived = self._arrived
        claim = self._claim
        assert claim is not None  # made together with _arrived
        state = self._state_array
        offsets = self._offsets_array
        reached = [np.fromiter(chain.from_iterable(marked), dtype=np.intp)]
        state[reached[0]] += _WIDE_REACHED
        level_cells = np.array(frontier, dtype=np.intp)
        searched = 0
        target = -1
        while level_cells.size:
            searched += level_cells.size
            around = (level_cells[:, None] + offsets).ravel()
            around_state = state[around]
            fresh = np.flatnonzero(around_state <= COVERED)
            found = around[fresh]
            np.minimum.at(claim, found, fresh)
            first = claim[found] == fresh
            claim[found] = _NO_CLAIM
            fresh = fresh[first]
            found = found[first]
            found_state = around_state[fresh]  # FREE (0) or COVERED (1)
            state[found] = found_state + _WIDE_REACHED
            reached.append(found)
            arrived[found] = fresh & 3
            level_cells = found[found_state.view(bool)]
            if level_cells.size != found.size:
                # An uncovered entry is its C-cost; max() keeps the first of the highest.
                uncovered = found[found_state == FREE].tolist()
                target = max(uncovered, key=self._cells.__getitem__)
                break
        state[np.concatenate(reached)] -= _WIDE_REACHED
        return target, searched
