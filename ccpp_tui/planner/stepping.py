"""The stepping API over a path planned in one batch: one adapter for every such planner.

The paper's :class:`~ccpp_tui.planner.CCostPlanner` is a state machine
that plans as it steps.  The other planners compute their whole path first
(a spanning tree, a distance transform or an improvement pass needs the whole
map); :class:`PathPlanner` then replays that path with the same interface:
``step``, ``step_back``, ``advance``, ``run``, ``reset``, the per-row views
the map view draws, ``stats`` and ``plan``.  A subclass only supplies
:meth:`PathPlanner.compute_path`.

It keeps the C-costs of Gajjar et al. (section II and equation 1) as it
replays, in the same packed flat entries as the paper's planner (cost in bits
0-3, state from bit 4), so the cost overlay and the cell panel read the same
numbers whichever planner made the path: a cell's cost is the number of its
8 neighbours that are obstacles, outside the map or covered.

Move kinds come from the path alone: a move onto a covered cell is a
backtrack revisit, the first visit after revisits ends a backtrack, and any
other first visit is a greedy move; so ``backtracks`` and ``revisits`` mean
the same for every planner.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner.base import COVER_TAG, DEFAULT_ORDER, GridViews, check_order, initial_costs
from ccpp_tui.planner.flat import COVERED, FlatMap
from ccpp_tui.planner.flat_kernel import path_xy
from ccpp_tui.planner.kernels import kernel
from ccpp_tui.planner.metrics import PlanStats, RobotModel, count_turns
from ccpp_tui.planner.plan import (
    _KIND_OF_CODE,
    BACK_ARRIVE,
    BACK_REVISIT,
    GREEDY,
    START,
    Move,
    Plan,
    PlannerState,
)


def move_codes(flat_path: np.ndarray, precovered: np.ndarray) -> bytes:
    """The move code of each step of a path of flat indices (see the module docstring)."""
    path = np.ascontiguousarray(flat_path, dtype=np.int64)
    codes: np.ndarray = _move_codes(path, np.ascontiguousarray(precovered, dtype=np.bool_))
    return codes.tobytes()


@kernel
def _move_codes(path: np.ndarray, precovered: np.ndarray) -> np.ndarray:
    """:func:`move_codes` in one pass: a first visit of a cell not covered before is new ground."""
    seen = np.zeros(precovered.size, dtype=np.bool_)
    codes = np.empty(path.size, dtype=np.uint8)
    revisit = False
    for k in range(path.size):
        cell = path[k]
        first = not seen[cell] and not precovered[cell]
        seen[cell] = True
        if k == 0:
            # The start first: a replan starts on covered ground, which is no backtrack.
            codes[k] = START
            revisit = False
        elif first:
            codes[k] = BACK_ARRIVE if revisit else GREEDY
            revisit = False
        else:
            codes[k] = BACK_REVISIT
            revisit = True
    return codes


class PathPlanner(GridViews, ABC):
    """A planner that computes its whole path, then steps through it like the paper's."""

    def __init__(
        self,
        grid: Grid,
        start: Cell | None = None,
        order: str = DEFAULT_ORDER,
        robot: RobotModel | None = None,
        covered: np.ndarray | None = None,
    ) -> None:
        """Plan ``grid`` from ``start`` (default: the map's start) for ``robot``.

        ``covered`` is an optional mask of cells covered before the plan (for
        replanning part-way through a run): they may be driven over and are
        never needed again.
        """
        start = grid.effective_start if start is None else start
        if start is None or not grid.is_free(*start):
            raise ValueError(f"start {start} is not a free cell of the map")
        self.grid = grid
        self.start: Cell = start
        self.order = check_order(order)
        self.robot = robot or RobotModel()
        began = time.perf_counter()
        flat = FlatMap(grid, covered)
        origin = flat.index(start)
        self._pw = flat.pw
        #: the whole path as flat indices
        self._full = np.asarray(self.compute_path(flat, origin), dtype=np.int64)
        padded_state = flat.initial
        self._precovered = (padded_state == COVERED).ravel()
        self._codes = move_codes(self._full, self._precovered)
        self._run_seconds = time.perf_counter() - began
        #: cells expanded by backtracking searches while planning
        self.searched = flat.searched
        self._padded_state = padded_state
        self._initial_covered = int(np.count_nonzero(self._precovered))
        self._final_covered = (
            self._initial_covered
            + self._codes.count(GREEDY)
            + self._codes.count(BACK_ARRIVE)
            + (0 if self._precovered[self._full[0]] else 1)
        )
        self._reachable: int | None = self._final_covered if self.complete else None
        self._ring = tuple(dy * flat.pw + dx for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dx or dy)
        self._origin = origin
        self.reset()

    #: whether the planner covers every reachable cell (then no flood fill is
    #: needed to count them)
    complete = True

    @abstractmethod
    def compute_path(self, flat: FlatMap, origin: int) -> list[int] | np.ndarray:
        """The whole path as flat indices of ``flat``, from ``origin``, 4-connected."""

    # -- state -------------------------------------------------------------

    def reset(self) -> None:
        """Back to move 0."""
        self._at = 0
        self._cells: list[int] | None = None

    def _stepping_state(self) -> list[int]:
        """The packed cost and state entries at the current move, built when first needed.

        Jumps (``run``, ``reset``, ``advance``) only move the position; the
        entries are rebuilt from the path in a few numpy operations when a
        step or a view needs them, then kept up to date move by move.
        """
        if self._cells is None:
            visits = np.bincount(self._full[: self._at + 1], minlength=len(self._precovered))
            state = self._padded_state.copy()
            state.ravel()[visits > 0] = COVERED
            cost = np.zeros(state.shape, dtype=np.intp)
            # Section II and equation 1: walls, the outside and covered cells count.
            cost[1:-1, 1:-1] = initial_costs(state[1:-1, 1:-1] != 0)
            self._cells = (cost + COVER_TAG * state.astype(np.intp)).ravel().tolist()
            self._visits: list[int] = visits.tolist()
            self._covered = int(np.count_nonzero(state == COVERED))
        return self._cells

    @property
    def state(self) -> PlannerState:
        if self._at == len(self._full) - 1:
            return PlannerState.DONE
        if self._codes[self._at + 1] in (BACK_REVISIT, BACK_ARRIVE):
            return PlannerState.BACKTRACKING
        return PlannerState.COVERING

    @property
    def done(self) -> bool:
        return self._at == len(self._full) - 1

    @property
    def steps(self) -> int:
        return self._at

    @property
    def position(self) -> Cell:
        return self._cell(int(self._full[self._at]))

    @property
    def last_move(self) -> Move:
        return self._move_at(self._at)

    @property
    def covered_count(self) -> int:
        if self._cells is None and self.done:
            return self._final_covered
        self._stepping_state()
        return self._covered

    def move_at(self, step: int) -> Move:
        if not 0 <= step <= self._at:
            raise IndexError(step)
        return self._move_at(step)

    def _cell_entries(self) -> list[int]:
        return self._stepping_state()

    def path_codes(self) -> bytes:
        return self._codes[: self._at + 1]

    def reachable_count(self) -> int:
        """Free cells reachable from the start (a flood fill for an incomplete planner, cached)."""
        if self._reachable is None:
            flat = FlatMap(self.grid)
            reach = flat.reachable_flags(self._origin)
            self._reachable = int(np.count_nonzero(reach | self._precovered))
        return self._reachable

    # -- moving ------------------------------------------------------------

    def step(self) -> Move | None:
        if self.done:
            return None
        self._stepping_state()
        self._at += 1
        self._visit(int(self._full[self._at]))
        return self._move_at(self._at)

    def step_back(self) -> Move | None:
        if self._at == 0:
            return None
        self._stepping_state()
        undone = self._move_at(self._at)
        index = int(self._full[self._at])
        self._visits[index] -= 1
        if self._visits[index] == 0 and not self._precovered[index]:
            self._set_covered(index, False)
        self._at -= 1
        return undone

    def advance(self, moves: int) -> int:
        made = max(0, min(moves, len(self._full) - 1 - self._at))
        if made:
            self._at += made
            self._cells = None
        return made

    def run(self, max_moves: int | None = None) -> Plan:
        self.advance(len(self._full) if max_moves is None else max_moves)
        return self.plan()

    def backtrack_starts(self) -> list[int]:
        codes = np.frombuffer(self._codes[: self._at + 1], dtype=np.uint8)
        revisit = codes == BACK_REVISIT
        begins = revisit.copy()
        begins[1:] &= ~revisit[:-1]
        starts: list[int] = np.flatnonzero(begins).tolist()
        return starts

    def path_xy(self) -> np.ndarray:
        xy: np.ndarray = path_xy(self._full, self._at + 1, self._pw)
        return xy

    def stats(self, seconds: float | None = None, robot: RobotModel | None = None) -> PlanStats:
        return self._stats(self.path_xy(), seconds, robot)

    def plan(self, seconds: float | None = None, robot: RobotModel | None = None) -> Plan:
        xy = self.path_xy()
        codes = self.path_codes()
        return Plan(
            width=self.grid.width,
            height=self.grid.height,
            start=self.start,
            order=self.order,
            xy=xy,
            codes=codes,
            unreachable=self._uncovered_cells() if self.done else [],
            stats=self._stats(xy, seconds, robot),
            searched=self.searched,
        )

    # -- internals ---------------------------------------------------------

    def _uncovered_cells(self) -> list[Cell]:
        """Free cells the whole path leaves uncovered (for a complete planner, the unreachable)."""
        left = (self._padded_state.ravel() == 0).copy()
        left[self._full] = False
        ys, xs = np.divmod(np.flatnonzero(left), self._pw)
        return list(zip((xs - 1).tolist(), (ys - 1).tolist(), strict=True))

    def _cell(self, index: int) -> Cell:
        y, x = divmod(index, self._pw)
        return (x - 1, y - 1)

    def _move_at(self, step: int) -> Move:
        code = self._codes[step]
        y, x = divmod(int(self._full[step]), self._pw)
        return Move(step, (x - 1, y - 1), _KIND_OF_CODE[code], code == BACK_REVISIT)

    def _visit(self, index: int) -> None:
        if self._visits[index] == 0 and not self._precovered[index]:
            self._set_covered(index, True)
        self._visits[index] += 1

    def _set_covered(self, index: int, covered: bool) -> None:
        change = 1 if covered else -1
        cells = self._stepping_state()
        cells[index] += change * COVER_TAG
        self._covered += change
        for offset in self._ring:
            cells[index + offset] += change

    def _stats(self, xy: np.ndarray, seconds: float | None, robot: RobotModel | None) -> PlanStats:
        robot = robot or self.robot
        moves = len(xy) - 1
        turns = count_turns(xy)
        codes = self.path_codes()
        covered = self.covered_count
        reachable = self.reachable_count()
        return PlanStats(
            moves=moves,
            covered=covered,
            reachable=reachable,
            unreachable=self.grid.free_count - reachable,
            coverage=covered / reachable,
            revisits=codes.count(BACK_REVISIT),
            turns=turns,
            backtracks=codes.count(BACK_ARRIVE),
            seconds=self._run_seconds if seconds is None else seconds,
            drive_seconds=robot.drive_seconds(moves, turns),
        )
