"""What the monitor knows about a run: the cells the robot reported, against the plan.

:class:`CoverageState` takes the lines a :class:`~ccpp_tui.robot.link.RobotLink`
delivers and keeps the reported cells, the plan and how far along it the
robot is, the off-plan cells, the obstacles the robot discovered, and the
counters the monitor shows.  It is plain Python + numpy, shared by the app's
Monitor mode, the headless monitor and the tests; it is not thread-safe, so
one thread applies lines to it.

**Following the plan.**  The robot should report the planned cells in order.
A report is matched against the next :data:`MATCH_WINDOW` cells of the path,
so dropped lines (a noisy link) skip ahead without losing the robot; a
report of a cell that is not on the plan, or not within that window (out of
order), marks the cell *off-plan*.  Off-plan cells still count as covered.

**Discovered obstacles** (the paper's future work).  On ``OBS,x,y`` the cell
becomes an obstacle and the rest of the run is replanned with the same
planner, from the robot's cell over the cells it has not been over:
``create(planner, map_with_obstacles, start=robot, covered=passed)``.  The
robot reports the obstacle ahead of it on its path, so its cell is the one
before the obstacle there, even if that cell's ``POS`` was lost; and the
cells it has been over are the reported ones plus the planned ones it must
have driven over to reach a later reported cell.  With that, the host's new
path is the one the robot itself works out, however many lines were
dropped.  The new path replaces the plan's remainder; planned cells that the
obstacle cuts off are no longer planned (:attr:`CoverageState.cut_off`
counts them), so coverage is of the cells still reachable.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import DEFAULT_ORDER, Plan
from ccpp_tui.planner.registry import DEFAULT_PLANNER, create
from ccpp_tui.robot.protocol import (
    Control,
    Corrupt,
    Done,
    Drove,
    FeedLine,
    Malformed,
    Obstacle,
    Position,
    Ready,
    Rerouted,
    Text,
)

#: How many cells ahead of the last match a report may be and still be on plan.
MATCH_WINDOW = 64
#: The window, in seconds, over which the line rate is measured.
RATE_WINDOW = 2.0

_HEADINGS = {(0, 1): "N", (1, 0): "E", (0, -1): "S", (-1, 0): "W"}


@dataclass
class CoverageChange:
    """What one :meth:`CoverageState.apply` changed, so a view redraws only that.

    ``cells`` are the cells reported, passed, found blocked or stood on; a
    replan's new path is ``replanned`` alone (a view redraws it whole), not
    millions of cells added to ``cells`` on a big map.
    """

    cells: set[Cell] = field(default_factory=set)
    replanned: Plan | None = None
    done: bool = False
    ready: bool = False


def replan_rest(
    grid: Grid, start: Cell, order: str, covered: np.ndarray, planner: str = DEFAULT_PLANNER
) -> Plan:
    """The rest of a run from ``start``: ``planner`` over ``grid``, ``covered`` cells already done.

    The monitor's replan after an ``OBS`` and the version-2 feeder's both
    call this, so the route the host sends is the one the monitor shows.
    """
    return create(planner, grid, start, order, covered=covered).run()


class CoverageState:
    """The monitor's state of one run over ``grid`` following ``plan``."""

    def __init__(
        self, grid: Grid, plan: Plan, order: str = DEFAULT_ORDER, planner: str = DEFAULT_PLANNER
    ) -> None:
        #: the known map (a copy: keeping discovered obstacles changes it)
        self.grid = grid.copy()
        self.order = order
        #: the registry name of the planner that replans after an obstacle
        self.planner = planner
        self.plan = plan
        self._width = grid.width
        #: the path being followed, the plan's, then each replan's remainder, as cell
        #: numbers y * width + x (an array: no Python object per cell of a large map)
        self.path_numbers = self._numbers(plan.xy)
        #: the latest replanned remainder, from the robot's cell
        self.remaining: Plan | None = None
        shape = grid.blocked.shape
        self.reported = np.zeros(shape, dtype=bool)
        self.off_plan = np.zeros(shape, dtype=bool)
        self.planned = np.zeros(shape, dtype=bool)
        self.discovered = np.zeros(shape, dtype=bool)
        # reported cells, plus planned ones skipped over (their POS was lost)
        self.passed = np.zeros(shape, dtype=bool)
        #: discovered obstacles, in the order the robot reported them
        self.obstacles: list[Cell] = []
        self._mark_planned(plan.xy)
        self.planned_count = int(np.count_nonzero(self.planned))
        self.reached = 0  # planned cells reported
        self.covered = 0  # distinct cells reported
        self.off_plan_count = 0
        self.cut_off = 0
        self.robot: Cell | None = None
        self.heading: str | None = None
        self._cursor = -1  # index in path of the last matched report
        self.lines = 0
        self.malformed = 0
        #: version 2: lines that failed their check, and checked lines that change no coverage
        self.corrupt = 0
        self.controls = 0
        self.positions = 0
        self.texts = 0
        self.readies = 0
        self.replans = 0
        self.done = False
        self.first_t: float | None = None
        self.last_t: float | None = None
        self.done_t: float | None = None
        self._rate: deque[tuple[float, int]] = deque()

    # -- applying lines --------------------------------------------------------

    def apply(self, lines: Iterable[FeedLine]) -> CoverageChange:
        """Apply a batch of lines; return what changed."""
        change = CoverageChange()
        for item in lines:
            if isinstance(item.event, Drove):
                for cell in item.event.cells:
                    self._visit(cell, change)
                continue
            if isinstance(item.event, Rerouted):
                self._rerouted(item.event, change)
                continue
            if not item.from_robot:
                continue
            self.lines += 1
            if self.first_t is None:
                self.first_t = item.t
            self.last_t = item.t
            event = item.event
            if isinstance(event, Position | Obstacle) and not self.grid.in_bounds(*event.cell):
                # Parsed against another map (the link's before a resize and a new
                # run caught up): outside this one, as the parser would have said.
                self.malformed += 1
            elif isinstance(event, Position):
                self._position(event.cell, change)
            elif isinstance(event, Malformed):
                self.malformed += 1
            elif isinstance(event, Corrupt):
                self.corrupt += 1
            elif isinstance(event, Control):
                self.controls += 1
            elif isinstance(event, Text):
                self.texts += 1
            elif isinstance(event, Obstacle):
                self._obstacle(event.cell, change)
            elif isinstance(event, Ready):
                self.readies += 1
                # A READY mid-run is a reboot: the robot starts its path over.
                self._cursor = -1
                self.done = False
                change.ready = True
            elif isinstance(event, Done):
                self.done = True
                self.done_t = item.t
                change.done = True
        if self.last_t is not None:
            self._rate.append((self.last_t, self.lines))
            while self._rate[0][0] < self.last_t - RATE_WINDOW:
                self._rate.popleft()
        return change

    def _position(self, cell: Cell, change: CoverageChange) -> None:
        self.positions += 1
        self._visit(cell, change)

    def _visit(self, cell: Cell, change: CoverageChange) -> None:
        """The robot is on ``cell``: reported by its POS, or proved by a version-2 step count."""
        x, y = cell
        previous = self.robot
        if previous is not None:
            change.cells.add(previous)
            heading = _HEADINGS.get((x - previous[0], y - previous[1]))
            if heading is not None:
                self.heading = heading
        self.robot = cell
        change.cells.add(cell)
        if not self.reported[y, x]:
            self.reported[y, x] = True
            self.covered += 1
            if self.planned[y, x]:
                self.reached += 1
        if not self._follow(cell) and not self.off_plan[y, x]:
            self.off_plan[y, x] = True
            self.off_plan_count += 1

    def _follow(self, cell: Cell) -> bool:
        """Move the plan cursor to ``cell`` if it is next on the path (within the window)."""
        cursor = self._cursor
        if cursor >= 0 and self.path_numbers.item(cursor) == cell[1] * self._width + cell[0]:
            return True  # reported twice
        self.passed[cell[1], cell[0]] = True
        index = self._ahead(cell)
        if index is None:
            return False
        self._advance(index)
        return True

    def _ahead(self, cell: Cell) -> int | None:
        """Where ``cell`` is next on the path, within the window; ``None`` if it is not."""
        number = cell[1] * self._width + cell[0]
        begin = self._cursor + 1
        path = self.path_numbers
        if begin < len(path) and path.item(begin) == number:
            return begin  # the next cell, as a robot on the plan reports: no slice
        found = np.flatnonzero(path[begin : begin + MATCH_WINDOW] == number)
        return begin + int(found[0]) if len(found) else None

    def _advance(self, index: int) -> None:
        """Move the cursor to ``index``; the cells skipped were driven over unreported."""
        if index == self._cursor + 1:  # one cell, as a robot on the plan reports
            y, x = divmod(self.path_numbers.item(index), self._width)
            self.passed[y, x] = True
        else:
            self.passed.flat[self.path_numbers[self._cursor + 1 : index + 1]] = True
        self._cursor = index

    def _numbers(self, xy: np.ndarray) -> np.ndarray:
        """Cell numbers y * width + x of the ``(x, y)`` rows of ``xy``."""
        numbers: np.ndarray = xy[:, 1].astype(np.int64) * self._width + xy[:, 0]
        return numbers

    def _obstacle(self, cell: Cell, change: CoverageChange) -> None:
        x, y = cell
        if self.grid.blocked[y, x] or self.discovered[y, x]:
            return  # already known: nothing to replan
        self.discovered[y, x] = True
        self.obstacles.append(cell)
        change.cells.add(cell)
        index = self._ahead(cell)
        if index is not None and index > 0:
            # The robot stands on the cell before the obstacle, reported or not.
            self._advance(index - 1)
            y, x = divmod(int(self.path_numbers[index - 1]), self._width)
            here = (x, y)
            if here != self.robot:
                if self.robot is not None:
                    change.cells.add(self.robot)
                self.robot = here
                change.cells.add(here)
        plan = self.replan()
        if plan is not None:
            change.replanned = plan

    def _rerouted(self, event: Rerouted, change: CoverageChange) -> None:
        """A version-2 link's new route: take the host's replan rather than planning again."""
        if event.obstacle is not None:
            x, y = event.obstacle
            if not (self.grid.blocked[y, x] or self.discovered[y, x]):
                self.discovered[y, x] = True
                self.obstacles.append(event.obstacle)
                change.cells.add(event.obstacle)
        if event.plan is None:
            return  # resumed along the same path
        start = event.plan.start
        if start != self.robot:
            if self.robot is not None:
                change.cells.add(self.robot)
            self.robot = start
            change.cells.add(start)
        self._follow_plan(event.plan)
        self._visit(start, change)  # it stands there: after a hand move, a cell not reported
        change.replanned = event.plan

    # -- replanning --------------------------------------------------------------

    def map_with_obstacles(self) -> Grid:
        """The map with the discovered obstacles added (a copy)."""
        grid = self.grid.copy()
        grid.blocked |= self.discovered
        return grid

    def replan(self) -> Plan | None:
        """Plan the rest of the run from the robot's cell; ``None`` if it cannot start.

        The robot's cell is the last reported one, or the plan's start if
        none was; a robot that reports an obstacle on its own cell cannot be
        replanned for until it moves.
        """
        grid = self.map_with_obstacles()
        start = self.robot if self.robot is not None else self.plan.start
        if not grid.is_free(*start):
            return None
        passed = (self.reported | self.passed) & ~grid.blocked
        plan = replan_rest(grid, start, self.order, passed, self.planner)
        self._follow_plan(plan)
        return plan

    def _follow_plan(self, plan: Plan) -> None:
        """Make ``plan`` (from the robot's cell) the rest of the path to follow."""
        grid = self.map_with_obstacles()
        passed = (self.reported | self.passed) & ~grid.blocked
        before = self.planned.copy()
        self.planned &= passed
        self._mark_planned(plan.xy)
        # Cells that were to be covered and now cannot be (obstacles aside).
        self.cut_off += int(np.count_nonzero(before & ~self.planned & ~grid.blocked))
        self.planned_count = int(np.count_nonzero(self.planned))
        self.reached = int(np.count_nonzero(self.planned & self.reported))
        self.path_numbers = self._numbers(plan.xy)
        self._cursor = 0
        self.remaining = plan
        self.replans += 1

    def discard_obstacles(self) -> list[Cell]:
        """Forget the discovered obstacles (the map keeps none); return them.

        The current path is kept: it is what the robot was told to follow.
        """
        dropped = self.obstacles
        self.obstacles = []
        self.discovered.fill(False)
        return dropped

    def keep_obstacles(self) -> list[Cell]:
        """Make the discovered obstacles part of the known map; return them."""
        self.grid.blocked |= self.discovered
        return self.discard_obstacles()

    def _mark_planned(self, xy: np.ndarray) -> None:
        """Mark a plan's cells (its ``xy`` array: no list of millions of tuples to convert)."""
        cells = np.asarray(xy, dtype=np.int64).reshape(-1, 2)
        self.planned[cells[:, 1], cells[:, 0]] = True

    # -- numbers -----------------------------------------------------------------

    @property
    def coverage(self) -> float:
        """Planned cells reached over planned cells."""
        return self.reached / self.planned_count if self.planned_count else 1.0

    def elapsed(self, now: float) -> float:
        """Seconds from the first line to ``now`` (link time), or to DONE once it came."""
        if self.first_t is None:
            return 0.0
        end = self.done_t if self.done and self.done_t is not None else now
        return end - self.first_t

    def since_last(self, now: float) -> float | None:
        """Seconds since the last line, or ``None`` before the first."""
        return None if self.last_t is None else now - self.last_t

    def line_rate(self, now: float) -> float:
        """Lines a second over the last :data:`RATE_WINDOW` seconds up to ``now``."""
        rate = self._rate
        if not rate or now - rate[-1][0] > RATE_WINDOW:
            return 0.0
        t0, n0 = rate[0]
        if len(rate) == 1 or now - t0 <= 0:
            return 0.0
        return (self.lines - n0) / max(now - t0, 1.0 / 30)

    def summary(self) -> dict[str, Any]:
        """The headless monitor's JSON summary."""
        return {
            "lines": self.lines,
            "malformed": self.malformed,
            "positions": self.positions,
            "covered": self.covered,
            "planned": self.planned_count,
            "coverage": round(self.coverage, 6),
            "off_plan": self.off_plan_count,
            "obstacles": [list(cell) for cell in self.obstacles],
            "cut_off": self.cut_off,
            "done": self.done,
        }
