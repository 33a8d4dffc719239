"""The C-cost complete coverage planner of Gajjar, Bhadani, Dutta and Rastogi.

"Complete Coverage Path Planning Algorithm for Known 2D Environment"
(IEEE RTEICT 2017).  The robot covers a known grid one footprint per cell:

* **Initial cost** (section II, Figure 1): a free cell's C-cost is the number
  of its 8 neighbours that are outside the map or obstacles.  A corner cell
  with 3 open neighbours costs 5.
* **Covering** (section III, equation 1, ``C = S - U``): covering a cell adds
  1 to the C-cost of each of its 8 neighbours, so a cell's cost is always
  8 minus the number of its free, uncovered neighbours.
* **Next cell** (section IV): among the 4 orthogonal neighbours that are free
  and uncovered, move to the one with the highest C-cost; ties go to the
  first in the direction order (``NSEW`` by default, north is ``y + 1``).
  The paper asks for a cost "less than 8"; read literally that would strand a
  pocket cell whose neighbours are all covered, so every uncovered neighbour
  is a candidate, and a cost-8 pocket (the highest cost) is taken first.
* **Backtracking** (section V): at a dead end the robot follows a shortest
  4-connected path through covered cells to the nearest uncovered cell.
  With unit step costs and unknown goals A* reduces to a breadth-first
  search; it runs level by level, and among the uncovered cells of the
  nearest level the highest C-cost wins, then the first found in direction
  order.  Each search costs O(cells it searched): it marks each cell it
  reaches once and clears the mark once.  A search that finds nothing in
  its first levels keeps to a narrow box towards the nearest uncovered cells
  from then on, fenced so that it finds the same target by the same path
  (see ``ccost_kernel._breadth_first``); on cluttered maps that cuts the
  cells searched four- to five-fold.

The planner is one explicit state machine: :meth:`CCostPlanner.step`
advances one move (for the UI), :meth:`CCostPlanner.run` runs to the end
(for the CLI and the benchmarks), and both go through the same loop,
:meth:`CCostPlanner._advance`, which calls the compiled move loop.
:meth:`CCostPlanner.step_back` undoes one move in O(1): only the 8
neighbours of a first visit change cost.

Internally the map is one flat numpy array of small ints, padded with a
one-cell wall border so that a neighbour is ``index + offset`` with no
bounds checks.  Each entry is ``cost + 16 * state``: the C-cost in bits 0-3
(at most 8) and the state (free, covered, blocked) in bits 4-5, so the hot
loop reads one entry per neighbour; a byte array mirrors the states.  The
move loop and the searches are compiled (:mod:`.ccost_kernel`); a search
marks the cells it reaches in the higher bits of the same entries and
clears the marks before it returns.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import ccost_kernel as compiled
from ccpp_tui.planner.base import (
    BLOCKED,
    COST_MASK,
    COVER_TAG,
    COVERED,
    DEFAULT_ORDER,
    FREE,
    GridViews,
    check_order,
)
from ccpp_tui.planner.ccost_kernel import FREE_LIMIT
from ccpp_tui.planner.flat_kernel import fill, path_xy
from ccpp_tui.planner.kernels import entry_point, warm_up
from ccpp_tui.planner.metrics import PlanStats, RobotModel, count_turns
from ccpp_tui.planner.plan import (
    _KIND_OF_CODE,
    BACK_ARRIVE,
    BACK_REVISIT,
    START,
    Move,
    Plan,
    PlannerState,
)

# A search that finds no uncovered cell within this many levels is fenced in
# from then on (see ccost_kernel._breadth_first); it looks for the nearest
# uncovered cells in a square of at least _FRONTIER_RADIUS around its origin.
# Ten levels: from 6 to 14 the random 10%-obstacle maps plan alike, fewer pay
# for more fences.
_NEAR_LEVELS = 10
_FRONTIER_RADIUS = 24
# The fence's first bound on the distance, over its L1 lower bound: on the
# random 10%-obstacle maps it holds for 55 fenced searches in 56 at
# 1000x1000 and 43 in 44 at 2000x2000.  A slack of 2 holds for 13 in 14; its
# narrower boxes save 4% of the cells searched at 1000x1000, but its second
# tries cost 10% more at 2000x2000.
_BOUND_SLACK = 4

# The first room for the path, in moves per free cell (a plan revisits some);
# it doubles when full.
_PATH_ROOM = 1.25

# Builds a Move without the keyword handling of Move.__new__.
_new_tuple = tuple.__new__

_PATH_FULL = compiled.PATH_FULL

#: the compiled step and its arguments, then the compiled step back and its arguments
_Stepping = tuple[
    Callable[..., int], tuple[np.ndarray, ...], Callable[..., int], tuple[np.ndarray, ...]
]


class CCostPlanner(GridViews):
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
        #: what the kernels read and write besides the map (see ccost_kernel)
        self._control = control = np.zeros(compiled.CONTROL_SIZE, dtype=np.intp)
        step_of = {"N": pw, "S": -pw, "E": 1, "W": -1}
        control[compiled.OFFSETS : compiled.OFFSETS + 4] = [step_of[d] for d in self.order]
        #: the 8 neighbours: SW, S, SE, W, E, NW, N, NE
        self._ring = control[compiled.RING : compiled.RING + 8]
        self._ring[:] = [-pw - 1, -pw, -pw + 1, -1, 1, pw - 1, pw, pw + 1]
        #: the search settings, a view of ``_control``
        self._settings = control[compiled.SETTINGS : compiled.SETTINGS + 3]
        self._settings[:] = (_NEAR_LEVELS, _BOUND_SLACK, _FRONTIER_RADIUS)
        control[compiled.PADDED_WIDTH] = pw

        padded = np.ones((height + 2, pw), dtype=bool)
        padded[1:-1, 1:-1] = grid.blocked
        state = np.where(padded, BLOCKED, FREE).astype(np.uint8)
        if covered is not None:
            state[1:-1, 1:-1][np.asarray(covered, dtype=bool) & ~grid.blocked] = COVERED
        self._initial_state = state.ravel()
        self._initial_cells = compiled.initial_entries(self._initial_state, pw)
        self._initial_covered = int(np.count_nonzero(state == COVERED))
        self._free_count = control[compiled.FREE_COUNT] = grid.free_count
        size = self._initial_cells.size
        # The searches' scratch, allocated once: the backtrack queue (a path
        # is never longer than the map), the levels, the last level's
        # uncovered cells, and a fence's ring.
        self._queue = np.empty(size, dtype=np.intp)
        self._reached = np.empty(compiled.scratch_size(size, _NEAR_LEVELS), dtype=np.int32)
        self._found = np.empty(size, dtype=np.int32)
        self._fence = np.empty(2 * (pw + height + 2), dtype=np.int32)
        self._room = max(16, int(self._free_count * _PATH_ROOM))
        self._reachable: int | None = None
        self._run_seconds = 0.0
        self.reset()

    # -- state -------------------------------------------------------------

    def reset(self) -> None:
        """Back to move 0: only the start (and any pre-covered cells) covered."""
        self._cells = self._initial_cells.copy()
        self._state = self._initial_state.copy()
        #: path length, queued backtrack cells, covered cells, cells searched, done
        self._counters = self._control[: compiled.COUNTERS]
        self._counters[:] = 0
        self._counters[compiled.COVERED_CELLS] = self._initial_covered
        start = self._index(self.start)
        self._path = np.empty(self._room, dtype=np.int64)
        self._kinds = np.empty(self._room, dtype=np.uint8)
        self._path[0] = start
        self._kinds[0] = START
        self._counters[compiled.LENGTH] = 1
        # The stepping kernels' entry points and arguments, bound on the first step.
        self._stepping: _Stepping | None = None
        if self._cells[start] < FREE_LIMIT:
            self._cover(start)
        # Covered cells that the moves did not cover; revisits count against it.
        self._base_covered = self._covered

    @property
    def _length(self) -> int:
        return int(self._counters[compiled.LENGTH])

    @property
    def _covered(self) -> int:
        return int(self._counters[compiled.COVERED_CELLS])

    @property
    def _done(self) -> bool:
        return bool(self._counters[compiled.DONE])

    @property
    def searched(self) -> int:
        """Cells expanded by backtracking searches since the last reset."""
        return int(self._counters[compiled.SEARCHED])

    @property
    def state(self) -> PlannerState:
        if self._done:
            return PlannerState.DONE
        queued = self._counters[compiled.QUEUED]
        return PlannerState.BACKTRACKING if queued else PlannerState.COVERING

    @property
    def done(self) -> bool:
        return self._done

    @property
    def steps(self) -> int:
        """Moves made so far (the start is move 0)."""
        return self._length - 1

    @property
    def position(self) -> Cell:
        return self._cell(int(self._path[self._length - 1]))

    @property
    def last_move(self) -> Move:
        return self._move_at(self._length - 1)

    @property
    def covered_count(self) -> int:
        return self._covered

    def move_at(self, step: int) -> Move:
        """Move number ``step`` of the path so far."""
        if not 0 <= step < self._length:
            raise IndexError(step)
        return self._move_at(step)

    # GridViews' views, read from the arrays directly rather than entry by entry.

    def cost(self, x: int, y: int) -> int | None:
        """The C-cost of cell (x, y) now; ``None`` (infinite) for an obstacle."""
        entry = int(self._cells[(y + 1) * self._pw + x + 1])
        return None if entry >> 4 == BLOCKED else entry & COST_MASK

    def is_covered(self, x: int, y: int) -> bool:
        return bool(self._state[(y + 1) * self._pw + x + 1] == COVERED)

    def row_costs(self, y: int, x0: int = 0, x1: int | None = None) -> list[int]:
        """C-costs of row ``y``, columns ``x0`` to ``x1`` (exclusive); ignore obstacle entries."""
        base = (y + 1) * self._pw + 1
        row = self._cells[base + x0 : base + (self.grid.width if x1 is None else x1)]
        costs: list[int] = (row & COST_MASK).tolist()
        return costs

    def row_covered(self, y: int, x0: int = 0, x1: int | None = None) -> bytes:
        """Covered flags (1) of row ``y`` from ``x0`` to ``x1``; 0 free, 2 obstacle."""
        base = (y + 1) * self._pw + 1
        row = self._state[base + x0 : base + (self.grid.width if x1 is None else x1)]
        return bytes(row)

    def path_codes(self) -> bytes:
        """How each cell of the path so far was reached, as plan.py's move codes."""
        return self._kinds[: self._length].tobytes()

    def reachable_count(self) -> int:
        """Free cells reachable from the start (flood fill, cached)."""
        if self._done:
            return self._covered
        if self._reachable is None:
            # Passable at move 0: the fill clears what it reaches.
            passable = (self._initial_state != BLOCKED).view(np.uint8)
            self._reachable = int(fill(passable, self._index(self.start), self._pw))
        return self._reachable

    # -- moving ------------------------------------------------------------

    def step(self) -> Move | None:
        """Make one move and return it, or ``None`` when coverage is done.

        One call of the compiled step, through its entry point: the app
        steps one move a call, where numba's dispatch would cost more than
        the move.
        """
        stepping = self._stepping or self._bind_stepping()
        packed = stepping[0](*stepping[1])
        if packed < 0:
            if packed == _PATH_FULL:
                self._grow_path()
                return self.step()
            return None
        return self._unpack(packed)

    def step_back(self) -> Move | None:
        """Undo the last move and return it, or ``None`` at move 0.

        Exact: afterwards every C-cost equals its value before that move.
        """
        stepping = self._stepping or self._bind_stepping()
        packed = stepping[2](*stepping[3])
        return None if packed < 0 else self._unpack(packed)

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
        revisit = self._kinds[: self._length] == BACK_REVISIT
        begins = revisit.copy()
        begins[1:] &= ~revisit[:-1]
        starts: list[int] = np.flatnonzero(begins).tolist()
        return starts

    def path_xy(self) -> np.ndarray:
        """The path so far as an (moves + 1, 2) int array of ``(x, y)``."""
        xy: np.ndarray = path_xy(self._path, self._length, self._pw)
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
        code = int(self._kinds[step])
        y, x = divmod(int(self._path[step]), self._pw)
        return _new_tuple(Move, (step, (x - 1, y - 1), _KIND_OF_CODE[code], code == BACK_REVISIT))

    def _unpack(self, packed: int) -> Move:
        """The move the stepping kernels packed (``ccost_kernel.packed_move``)."""
        step, cell = divmod(packed >> 2, self._cells.size)
        y, x = divmod(cell, self._pw)
        code = packed & 3
        return _new_tuple(Move, (step, (x - 1, y - 1), _KIND_OF_CODE[code], code == BACK_REVISIT))

    def _bind_stepping(self) -> _Stepping:
        """The stepping kernels' entry points for this planner's arrays, with their arguments."""
        back = (self._cells, self._state, self._path, self._kinds, self._queue, self._control)
        forth = (*back[:5], self._reached, self._found, self._fence, self._control)
        self._stepping = (
            entry_point(compiled.step, *forth),
            forth,
            entry_point(compiled.step_back, *back),
            back,
        )
        return self._stepping

    def _grow_path(self) -> None:
        """Double the path arrays (they are full)."""
        self._path = np.concatenate([self._path, np.empty_like(self._path)])
        self._kinds = np.concatenate([self._kinds, np.empty_like(self._kinds)])
        self._stepping = None

    def _stats(self, xy: np.ndarray, seconds: float | None, robot: RobotModel | None) -> PlanStats:
        robot = robot or RobotModel()
        moves = self._length - 1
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
            backtracks=int(np.count_nonzero(self._kinds[: self._length] == BACK_ARRIVE)),
            seconds=self._run_seconds if seconds is None else seconds,
            drive_seconds=robot.drive_seconds(moves, turns),
        )

    def _entries(self) -> np.ndarray:
        """The inner (height, width) block of the flat cell entries, as an array."""
        entries: np.ndarray = self._cells.reshape(self.grid.height + 2, self._pw)
        return entries[1:-1, 1:-1]

    def _unreachable_cells(self) -> list[Cell]:
        if self._covered == self._free_count:
            return []
        states = self._state.reshape(self.grid.height + 2, self._pw)
        ys, xs = np.nonzero(states[1:-1, 1:-1] == FREE)
        return list(zip(xs.tolist(), ys.tolist(), strict=True))

    def _cover(self, index: int) -> None:
        self._cells[index] += COVER_TAG
        self._cells[index + self._ring] += 1
        self._state[index] = COVERED
        self._counters[compiled.COVERED_CELLS] += 1

    def _advance(self, limit: int) -> int:
        """Make up to ``limit`` moves (all, if negative); return how many were made.

        One call of the compiled move loop, and one more each time the path
        arrays are full (they double).
        """
        made = 0
        while not self._done and made != limit:
            if self._length == self._path.size:
                self._grow_path()
            made += compiled.advance(
                self._cells,
                self._state,
                self._path,
                self._kinds,
                self._queue,
                self._reached,
                self._found,
                self._fence,
                self._control,
                limit - made if limit >= 0 else -1,
            )
        return made


@warm_up
def _compile() -> Plan:
    """Plan a tiny map whose searches fence, so that every kernel runs once."""
    grid = Grid.from_rows(["...#.", ".#...", "....."])
    planner = CCostPlanner(grid, (0, 0))
    planner._settings[:] = (0, 0, 1)
    planner.reachable_count()
    planner.step()
    planner.step_back()
    return planner.run()


def plan_coverage(
    grid: Grid,
    start: Cell | None = None,
    order: str = DEFAULT_ORDER,
    robot: RobotModel | None = None,
) -> Plan:
    """Plan complete coverage of ``grid``; ``stats.seconds`` includes the cost set-up."""
    began = time.perf_counter()
    planner = CCostPlanner(grid, start, order)
    planner.run()
    return planner.plan(seconds=time.perf_counter() - began, robot=robot)
