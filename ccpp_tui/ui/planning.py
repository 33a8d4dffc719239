"""Plan mode's stepping state: the core planner, stepped and played back (no Textual here).

The app never plans by itself: a :class:`PlanSession` owns one planner from
the registry (:mod:`ccpp_tui.planner.registry`; the paper's
:class:`~ccpp_tui.planner.CCostPlanner` by default), the same object
``ccpp-tui plan --planner NAME`` runs.  It runs it once to the end to learn
the plan's length and where its backtracks begin (for "step k of n" and the
jump to the next backtrack), then resets it to move 0 and steps it for the
user.  The stepping methods return the moves made or undone, so the map view
redraws only the cells they touched.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from ccpp_tui.export.metres import route_of
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import Move, Plan, PlanStats, RobotModel
from ccpp_tui.planner.plan import PlanPrefixes
from ccpp_tui.planner.registry import DEFAULT_PLANNER, create
from ccpp_tui.ui.drawing.trail import Trail
from ccpp_tui.ui.long_lived import freeze_long_lived

#: play speeds in steps a second, from the slowest; ``+`` and ``-`` move along it
SPEEDS = (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000)

#: the speed playback starts at
DEFAULT_SPEED = 20

#: planner moves between two looks at whether planning was cancelled
CANCEL_CHECK_MOVES = 20_000

#: the most steps one playback tick may owe, in seconds of play: a stalled
#: screen catches up by at most this much instead of leaping ahead
MAX_CATCH_UP = 0.25


def faster(speed: int) -> int:
    return next((s for s in SPEEDS if s > speed), SPEEDS[-1])


def slower(speed: int) -> int:
    return next((s for s in reversed(SPEEDS) if s < speed), SPEEDS[0])


class PlanCancelled(Exception):
    """Planning stopped because nobody wants the plan any more (the app is quitting)."""


@dataclass(frozen=True)
class PlanKey:
    """What a plan was made from; a different key means the plan is stale."""

    revision: int
    start: Cell
    order: str
    planner: str = DEFAULT_PLANNER
    #: robots in the fleet (1: one robot, stepped move by move)
    robots: int = 1


class PlanSession:
    """One planner over a snapshot of the map, stepped forward and back by the user."""

    def __init__(
        self,
        grid: Grid,
        start: Cell,
        order: str,
        revision: int,
        robot: RobotModel | None = None,
        cancelled: Callable[[], bool] | None = None,
        planner_name: str = DEFAULT_PLANNER,
    ) -> None:
        """Plan ``grid`` to the end; ``cancelled()`` is asked now and then, and True stops it.

        A planner that plans in one batch (all but the paper's) does so here,
        before the first look at ``cancelled``.
        """
        self.grid = grid
        self.key = PlanKey(revision, start, order, planner_name)
        self.robot = robot or RobotModel()
        began = time.perf_counter()
        self.planner = planner = create(planner_name, grid, start, order, self.robot)
        cells = grid.width * grid.height
        freeze_long_lived(cells)  # its lists of millions of items, skipped by full collections
        # Advanced in slices rather than run(), so that quitting while a huge
        # map is being planned in the background stops it within milliseconds.
        while planner.advance(CANCEL_CHECK_MOVES):
            if cancelled is not None and cancelled():
                raise PlanCancelled
        self.seconds = time.perf_counter() - began
        self.total = self.planner.steps
        #: the whole plan, as ``ccpp-tui plan`` makes it (for export and the monitor)
        self.plan: Plan = self.planner.plan(self.seconds, self.robot)
        self.final_stats = self.plan.stats
        #: the share of an imported map's real floor its metric path sweeps, edge passes
        #: and all, as ``plan --json`` reports it (``None`` for a map without a floor)
        self.floor_covered = route_of(self.plan, grid, self.robot.cell_size).floor_covered()
        #: the metrics at any move, without counting the path so far move by move
        self.prefixes = PlanPrefixes(self.plan)
        #: move numbers at which a backtracking episode begins, in order
        self.backtrack_starts = self.planner.backtrack_starts()
        self.planner.reset()
        freeze_long_lived(cells)  # the lists reset() made anew
        #: the view's trail of the planner as it is now, kept while another mode
        #: shows, so coming back draws it without rebuilding it (None: build it)
        self.trail: Trail | None = None

    @property
    def step(self) -> int:
        return self.planner.steps

    @property
    def at_end(self) -> bool:
        return self.planner.steps >= self.total

    @property
    def last_move(self) -> Move:
        return self.planner.last_move

    def stats(self) -> PlanStats:
        """Metrics of the path so far, as the planner's ``stats()`` says them, in milliseconds.

        (That counts the turns of the whole path so far: a second's work on the UI
        thread at 16 million moves, where the plan's running counts take a few ms.)
        """
        if self.at_end:
            return self.final_stats
        return self.prefixes.stats(self.step, self.planner.covered_count, self.robot)

    def forward(self, count: int = 1) -> list[Move]:
        """Make up to ``count`` moves and return them (fewer at the end)."""
        step = self.planner.step
        moves = []
        for _ in range(count):
            move = step()
            if move is None:
                break
            moves.append(move)
        return moves

    def back(self, count: int = 1) -> list[Move]:
        """Undo up to ``count`` moves exactly and return them, latest first."""
        step_back = self.planner.step_back
        moves = []
        for _ in range(count):
            move = step_back()
            if move is None:
                break
            moves.append(move)
        return moves

    def to_end(self) -> None:
        """Run to the last move (the caller redraws everything)."""
        self.planner.run()

    def home(self) -> None:
        """Back to move 0 (the caller redraws everything)."""
        self.planner.reset()
        freeze_long_lived(self.grid.width * self.grid.height)

    def next_backtrack(self) -> int | None:
        """The move number where the next backtrack after the current move begins."""
        step = self.planner.steps
        return next((k for k in self.backtrack_starts if k > step), None)


class Playback:
    """Turns wall-clock time into a number of steps owed, at ``speed`` steps a second.

    Timer ticks arrive late and unevenly; the steps owed follow the clock, so
    playing at 500 steps a second makes 500 steps a second whatever the tick
    rate, several per tick.
    """

    def __init__(self, speed: int = DEFAULT_SPEED) -> None:
        self.speed = speed
        self._owed = 0.0
        self._last: float | None = None

    def start(self, now: float) -> None:
        self._owed = 0.0
        self._last = now

    def due(self, now: float) -> int:
        """Whole steps owed since the last call; the fraction is carried over."""
        if self._last is None:
            self.start(now)
            return 0
        elapsed = min(now - self._last, MAX_CATCH_UP)
        self._last = now
        self._owed += elapsed * self.speed
        steps = int(self._owed)
        self._owed -= steps
        return steps
