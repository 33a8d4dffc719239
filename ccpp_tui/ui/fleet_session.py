"""Plan mode's fleet: K robots' plans stepped together on the fleet's clock (no Textual here).

A :class:`FleetSession` plans the map for K robots with
:func:`~ccpp_tui.fleet.plan_fleet` (the starts chosen as ``plan --robots K``
chooses them, robot 1 on the map's start) and steps them on the fleet's
common clock (:mod:`ccpp_tui.fleet.schedule`): a step is one move's time
(``cell_size / speed``), after which every robot stands on the last cell it
has reached by then.  A robot turning or waiting (a planned stop) stays put
for a step or more; no robot moves more than one cell a step, since a move
takes a whole step.  Step ``total`` is the first at or after the makespan.

The session keeps how many times each cell has been reached so far, so the
view draws the covered cells.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ccpp_tui.fleet import Clock, FleetPlan, RobotPlan, choose_starts, plan_fleet
from ccpp_tui.fleet.schedule import quarter_turns
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import RobotModel
from ccpp_tui.ui.planning import PlanKey


def arrival_ticks(robot: RobotPlan, clock: Clock) -> np.ndarray:
    """When the robot arrives on each position of its path, in ticks of ``clock``.

    Position 0 at time 0; each later one a move after the robot left the
    cell before, which it leaves after its turns and its wait there.
    """
    xy = robot.plan.xy
    stay = quarter_turns(xy) * clock.turn
    for position, seconds in robot.waits:
        stay[position] += int(seconds * clock.per_second)
    arrivals = np.zeros(len(xy), dtype=np.int64)
    arrivals[1:] = np.cumsum(stay[:-1] + clock.move)
    return arrivals


@dataclass(frozen=True)
class RobotNow:
    """One robot at the fleet's current step: where it is and how far along."""

    number: int
    cell: Cell
    #: moves made so far, and in all
    moves: int
    total_moves: int
    #: its planned drive time, waits included: when it is done
    drive_seconds: float
    wait_seconds: float

    @property
    def done(self) -> bool:
        return self.moves >= self.total_moves


class FleetSession:
    """K robots' plans over a snapshot of the map, stepped forward and back together."""

    def __init__(
        self,
        grid: Grid,
        key: PlanKey,
        robot: RobotModel | None = None,
        cancelled: Callable[[], bool] = lambda: False,
    ) -> None:
        """Plan ``grid`` for ``key.robots`` robots (``ValueError`` if the map cannot take them);
        ``cancelled()`` is asked now and then, and True stops it with ``FleetCancelled``."""
        self.grid = grid
        self.key = key
        self.robot = robot or RobotModel()
        began = time.perf_counter()
        self.starts = choose_starts(grid, key.start, key.robots)
        self.fleet: FleetPlan = plan_fleet(
            grid, self.starts, key.planner, key.order, self.robot, cancelled=cancelled
        )
        self.seconds = time.perf_counter() - began
        self.clock = Clock.of(self.robot)
        self.arrivals = [arrival_ticks(each, self.clock) for each in self.fleet.robots]
        #: when the last robot is done, in ticks
        self._last = max(int(arrivals[-1]) for arrivals in self.arrivals)
        #: the steps of the whole plan: the first at or after the makespan
        self.total = -(-self._last // self.clock.move)
        self.step = 0
        #: each robot's position on its path now
        self.positions = [0] * len(self.fleet.robots)
        #: how often each cell has been reached so far (a start counts once)
        self.visits = np.zeros((grid.height, grid.width), dtype=np.int32)
        for x, y in self.starts:
            self.visits[y, x] = 1

    @property
    def robots(self) -> tuple[RobotPlan, ...]:
        return self.fleet.robots

    @property
    def at_end(self) -> bool:
        return self.step >= self.total

    @property
    def seconds_now(self) -> float:
        """The fleet's clock at the current step, in seconds (at most the makespan)."""
        return float(self.clock.seconds(min(self.step * self.clock.move, self._last)))

    @property
    def covered(self) -> np.ndarray:
        """The (height, width) mask of the cells some robot has reached so far."""
        mask: np.ndarray = self.visits > 0
        return mask

    @property
    def covered_count(self) -> int:
        return int(np.count_nonzero(self.visits))

    def cells(self) -> list[Cell]:
        """Each robot's cell now, robot 1 first."""
        cells: list[Cell] = []
        for each, position in zip(self.robots, self.positions, strict=True):
            x, y = each.plan.xy[position].tolist()
            cells.append((x, y))
        return cells

    def headings(self) -> list[str | None]:
        """The way each robot faces now: of its last move (``None`` before its first)."""
        headings: list[str | None] = []
        for each, position in zip(self.robots, self.positions, strict=True):
            if position == 0:
                headings.append(None)
                continue
            (x0, y0), (x1, y1) = each.plan.xy[position - 1 : position + 1].tolist()
            headings.append({(0, 1): "N", (0, -1): "S", (1, 0): "E"}.get((x1 - x0, y1 - y0), "W"))
        return headings

    def now(self) -> list[RobotNow]:
        """Every robot at the current step, robot 1 first."""
        return [
            RobotNow(
                number=each.number,
                cell=cell,
                moves=position,
                total_moves=len(each.plan.xy) - 1,
                drive_seconds=each.drive_seconds,
                wait_seconds=each.wait_seconds,
            )
            for each, position, cell in zip(self.robots, self.positions, self.cells(), strict=True)
        ]

    def _positions_at(self, step: int) -> list[int]:
        ticks = step * self.clock.move
        return [
            int(np.searchsorted(arrivals, ticks, side="right")) - 1 for arrivals in self.arrivals
        ]

    def forward(self, count: int = 1) -> None:
        """Up to ``count`` steps on (fewer at the end)."""
        self.go_to(min(self.total, self.step + count))

    def back(self, count: int = 1) -> None:
        """Up to ``count`` steps back, exactly."""
        self.go_to(max(0, self.step - count))

    def home(self) -> None:
        self.go_to(0)

    def to_end(self) -> None:
        self.go_to(self.total)

    def go_to(self, step: int) -> None:
        """Move every robot to where it is at ``step``: each robot's visits between its
        two positions are counted on or off, in O(moves between them)."""
        step = max(0, min(self.total, step))
        after = self._positions_at(step)
        for each, old, new in zip(self.robots, self.positions, after, strict=True):
            low, high = min(old, new), max(old, new)
            if high > low:
                xy = each.plan.xy[low + 1 : high + 1]
                np.add.at(self.visits, (xy[:, 1], xy[:, 0]), 1 if new > old else -1)
        self.step = step
        self.positions = after
