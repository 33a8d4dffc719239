"""The fleet's clock: waits so that no two robots are planned onto one cell at once.

The clock is the robot model's (:class:`~ccpp_tui.planner.RobotModel`): a
move takes ``cell_size / speed`` seconds and a 90 degree turn
``turn_seconds``, made on the cell before the move that needs it, so a
robot's clock at the end of its path is its drive time.  Every robot starts
at time 0 on its start cell.

A robot **holds** a cell from the moment it starts to move onto it until it
has moved off it, and its start cell from time 0; it holds its last cell for
good (it parks there).  Two robots never hold one cell at once: that rules
out two robots on one cell, two that swap cells in one move, and one that
drives into a cell another is still leaving.  Holds that only touch (one ends
as the other begins) are fine.

Where two holds would overlap, the robot that comes later waits (a planned
stop on the cell before, counted in its drive time) until the other has
left: :func:`plan_waits` resolves the earliest overlap first, again and
again.  Only cells on two or more robots' paths are looked at (for robots on
disjoint territories, the cells where one crosses another's ground).  Where
waiting cannot help (a robot parked on the cell for good, or two robots that
would each wait for the other), :class:`Deadlock` names the two robots.

Times are exact: whole numbers of a tick that divides both a move and a
turn (the robot model's numbers are binary floats, so one exists), so an
overlap is never an artefact of rounding.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from itertools import accumulate

import numpy as np

from ccpp_tui.planner.metrics import RobotModel


@dataclass(frozen=True)
class Clock:
    """A move's and a quarter turn's time in whole ticks of ``1 / per_second`` seconds."""

    move: int
    turn: int
    per_second: int

    @classmethod
    def of(cls, robot: RobotModel) -> Clock:
        move = Fraction(robot.cell_size) / Fraction(robot.speed)
        turn = Fraction(robot.turn_seconds)
        per_second = math.lcm(move.denominator, turn.denominator)
        return cls(int(move * per_second), int(turn * per_second), per_second)

    def seconds(self, ticks: int) -> Fraction:
        return Fraction(ticks, self.per_second)


def quarter_turns(xy: np.ndarray) -> np.ndarray:
    """The quarter turns made on each position of a path before its next move (0 at the ends).

    As :func:`~ccpp_tui.planner.count_turns` counts them: 90 degrees is one,
    180 degrees two.
    """
    turns = np.zeros(len(xy), dtype=np.int64)
    if len(xy) >= 3:
        step = np.diff(xy, axis=0)
        heading = np.where(
            step[:, 1] == 1, 0, np.where(step[:, 0] == 1, 1, np.where(step[:, 1] == -1, 2, 3))
        )
        change = np.diff(heading) % 4
        turns[1:-1] = np.where(change == 3, 1, change)
    return turns


class Deadlock(Exception):
    """Robots ``waiting`` and ``holding`` (indices) meet on ``cell`` where no wait helps."""

    def __init__(self, waiting: int, holding: int, cell: tuple[int, int]) -> None:
        super().__init__(f"robots {waiting + 1} and {holding + 1} deadlock on {cell}")
        self.waiting = waiting
        self.holding = holding
        self.cell = cell


class _Timeline:
    """One robot's clock at the positions of its path that lie on shared cells."""

    def __init__(self, xy: np.ndarray, shared: np.ndarray, clock: Clock) -> None:
        self.clock = clock
        self.last = len(xy) - 1
        turns = quarter_turns(xy)
        #: the positions on shared cells, and the quarter turns before and on each
        self.positions: list[int] = np.flatnonzero(shared).tolist()
        before = np.concatenate([[0], np.cumsum(turns)[:-1]])
        self.turns_before: list[int] = before[self.positions].tolist()
        self.turns_on: list[int] = turns[self.positions].tolist()
        self.cells: list[tuple[int, int]] = [tuple(c) for c in xy[self.positions].tolist()]
        #: waits by position, in ticks
        self.waits: dict[int, int] = {}
        self.holds: list[tuple[int, float | int]] = []
        self.update()

    def wait(self, position: int, ticks: int) -> None:
        self.waits[position] = self.waits.get(position, 0) + ticks
        self.update()

    def update(self) -> None:
        """The hold ``(start, end)`` of each shared position, in ticks (end ``inf`` when parked)."""
        clock = self.clock
        wait_at = sorted(self.waits)
        waited = [0, *accumulate(self.waits[p] for p in wait_at)]
        holds: list[tuple[int, float | int]] = []
        for position, before, on in zip(
            self.positions, self.turns_before, self.turns_on, strict=True
        ):
            waits_before = waited[bisect_right(wait_at, position - 1)]
            arrive = position * clock.move + before * clock.turn + waits_before
            start = 0 if position == 0 else arrive - clock.move
            if position == self.last:
                holds.append((start, math.inf))
            else:
                depart = arrive + on * clock.turn + self.waits.get(position, 0)
                holds.append((start, depart + clock.move))
        self.holds = holds


def plan_waits(paths: Sequence[np.ndarray], robot: RobotModel) -> list[dict[int, int]]:
    """The waits, by robot and position, in ticks of ``Clock.of(robot)``, that keep holds apart.

    A wait at position ``k`` is a stop on the path's ``k``-th cell before its
    next move.  Raises :class:`Deadlock` where waits cannot keep two robots
    apart (see the module).
    """
    clock = Clock.of(robot)
    width = 1 + max(int(xy[:, 0].max()) for xy in paths)
    keys = [xy[:, 1].astype(np.int64) * width + xy[:, 0] for xy in paths]
    # A cell is shared when two or more robots' paths visit it.
    visited = np.concatenate([np.unique(key) for key in keys])
    cells, robots_on = np.unique(visited, return_counts=True)
    shared_cells = cells[robots_on >= 2]
    timelines = [
        _Timeline(xy, np.isin(key, shared_cells), clock)
        for xy, key in zip(paths, keys, strict=True)
    ]
    # A robot that must wait at one position for the same robot twice waits in
    # a circle (each one's wait holds the other up): a deadlock.
    resolved: set[tuple[int, int, int]] = set()
    while True:
        overlap = _earliest_overlap(timelines)
        if overlap is None:
            return [timeline.waits for timeline in timelines]
        later, position, cell, earlier, free_at, start = overlap
        if math.isinf(free_at) or position == 0 or (later, position, earlier) in resolved:
            raise Deadlock(later, earlier, cell)
        resolved.add((later, position, earlier))
        timelines[later].wait(position - 1, int(free_at) - start)


def _earliest_overlap(
    timelines: Sequence[_Timeline],
) -> tuple[int, int, tuple[int, int], int, float | int, int] | None:
    """The overlap of two robots' holds that begins first, or ``None``.

    Returns the robot that comes later, its position, the cell, the robot
    already there and when that one's hold ends, and when the later one's
    began.  On a tie the robot with the higher number is the later one.
    """
    by_cell: dict[tuple[int, int], list[tuple[int, int, float | int, int]]] = {}
    for index, timeline in enumerate(timelines):
        for position, cell, (start, end) in zip(
            timeline.positions, timeline.cells, timeline.holds, strict=True
        ):
            by_cell.setdefault(cell, []).append((start, index, end, position))
    best: tuple[int, int, tuple[int, int], int, float | int, int] | None = None
    for cell, holds in by_cell.items():
        holds.sort()
        for later_at, (start, index, _end, position) in enumerate(holds):
            if best is not None and (start, index) >= (best[5], best[0]):
                break
            for _other_start, other, other_end, _ in holds[:later_at]:
                if other != index and other_end > start:
                    candidate = (index, position, cell, other, other_end, start)
                    if best is None or (start, index) < (best[5], best[0]):
                        best = candidate
                    break
    return best
