"""A fleet robot's version-2 feeder: it releases a move only as far as the fleet lets it.

The fleet's coordinator (:class:`~ccpp_tui.robot.fleet_run.FleetRun`) is what a
:class:`FleetFeeder` asks, through :class:`Coordinator`, the few calls it makes;
see :mod:`ccpp_tui.robot.fleet_run` for the hold rule, shared obstacles and
hand-overs.  No Textual here.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import DEFAULT_PLANNER, Plan
from ccpp_tui.robot.feeder import VERSION, WINDOW_MOVES, Phase, RobotLine, StreamFeeder, whole
from ccpp_tui.robot.protocol import Control, Drove, Event


class Coordinator(Protocol):
    """What a fleet robot's feeder asks of the fleet (each call under the fleet's lock)."""

    def release(self, number: int, claim: tuple[Cell, ...], ahead: Sequence[Cell]) -> int: ...
    def heard(self, number: int, claim: tuple[Cell, ...]) -> None: ...
    def claimed(self, number: int, claim: tuple[Cell, ...]) -> None: ...
    def drove(self, number: int, cells: Sequence[Cell]) -> None: ...
    def rerouted(self, number: int) -> None: ...
    def found(self, number: int, cell: Cell) -> None: ...
    def finished(self, number: int) -> bool: ...


@dataclass(frozen=True)
class Share:
    """A new share (the cells it is to cover) for a robot's feeder, with why."""

    cells: np.ndarray
    reason: str
    walls: tuple[Cell, ...] = ()


class FleetFeeder(StreamFeeder):
    """A fleet robot's version-2 feeder: it releases moves only as far as the coordinator lets it.

    Its replans cover its share alone (the rest of the map is, to it, covered
    ground it may cross).  Work from the coordinator (:meth:`tell`) waits for
    the robot's thread, and a new route waits until the robot holds no moves.
    """

    def __init__(
        self,
        fleet: Coordinator,
        number: int,
        grid: Grid,
        plan: Plan,
        share: np.ndarray,
        order: str,
        *,
        window: int = WINDOW_MOVES,
        planner: str = DEFAULT_PLANNER,
    ) -> None:
        super().__init__(grid, plan, order, window=window, planner=planner)
        self._fleet = fleet
        self.number = number
        self._visited |= ~share
        self._released_end = 0  # the step the moves sent for the current route reach
        self._told: list[Share | Cell] = []
        self._told_lock = threading.Lock()
        self._share: Share | None = None  # waiting for the robot to hold no moves
        self._obstacles: list[Cell] = []  # others' finds, to replan around when it can

    def tell(self, work: Share | Cell) -> None:
        """From any thread: a new share, or an obstacle another robot found."""
        with self._told_lock:
            self._told.append(work)

    def to_cover(self) -> np.ndarray:
        """The cells of its share it has not covered yet (read from any thread, for a display)."""
        left: np.ndarray = ~self._visited & ~self._known.blocked
        return left

    # -- what the link calls -----------------------------------------------------

    def receive(self, line: str, t: float) -> list[tuple[str, Event]]:
        self._take_told()
        found = super().receive(line, t)
        found += self._replace_route(t)
        self._fleet.heard(self.number, self.claim())
        return found

    def poll(self, t: float) -> list[tuple[str, Event]]:
        self._take_told()
        found = super().poll(t)
        if self.version == VERSION and self._share is None and not self._obstacles:
            self._feed(t)  # a held robot goes on as soon as its cell is free
        self._fleet.claimed(self.number, self.claim())
        return found

    # -- the coordinator's work ------------------------------------------------

    def _take_told(self) -> None:
        with self._told_lock:
            told, self._told = self._told, []
        for work in told:
            if isinstance(work, Share):
                self._share = work
            elif not self._known.blocked[work[1], work[0]]:
                self._known.blocked[work[1], work[0]] = True
                self._obstacles.append(work)

    def _still(self) -> bool:
        """The robot holds no moves, so a new route can start where it stands."""
        return self.phase is Phase.FEEDING and self._released_end <= self.robot_step

    def _replace_route(self, t: float) -> list[tuple[str, Event]]:
        """Replan now, if work waits and the robot stands still."""
        if not (self._share or self._obstacles) or not self._still():
            return []
        found: list[tuple[str, Event]] = []
        share, self._share = self._share, None
        crossed, self._obstacles = self._obstacles, []
        if share is not None:
            self._visited = ~share.cells
            saved = self._known
            if share.walls:
                self._known = saved.copy()
                for x, y in share.walls:
                    self._known.blocked[y, x] = True
            try:
                found.append(self._replan(self._robot_cell, share.reason, None, t))
            finally:
                self._known = saved
            return found
        rest = set(self._route_cells(self.robot_step - self._route_base))
        hit = [cell for cell in crossed if cell in rest]
        if hit:
            reason = f"obstacle at {hit[0]} found by another robot"
            found.append(self._replan(self._robot_cell, reason, hit[0], t))
        return found

    # -- the hold rule -----------------------------------------------------------

    def claim(self) -> tuple[Cell, ...]:
        """The cell the robot stands on, and those it has been sent moves into."""
        if self.phase is not Phase.FEEDING:
            return (self._robot_cell,)
        first = max(0, self.robot_step - self._route_base)
        last = max(first, self._released_end - self._route_base)
        return self._route_cells(first, last + 1) or (self._robot_cell,)

    def _releasable(self, start: int, count: int) -> int:
        if self._share is not None or self._obstacles:
            return 0  # a new route is coming: let the robot stop where it is
        offset = start - self._route_base
        ahead = self._route_cells(offset + 1, offset + 1 + count)
        return self._fleet.release(self.number, self.claim(), ahead)

    def _send(self, kind: str, fields: tuple[str, ...], t: float) -> None:
        if kind == "MOVES":
            self._released_end = int(fields[1]) + len(fields[3])
        super()._send(kind, fields, t)

    def _start_route(self, cells: np.ndarray, moves: str, base: int, t: float) -> None:
        self._released_end = base
        super()._start_route(cells, moves, base, t)
        self._fleet.rerouted(self.number)

    # -- what the robot says -----------------------------------------------------

    def _drove(self, step: int) -> list[tuple[str | None, Event]]:
        found = super()._drove(step)
        cells = [cell for _text, event in found if isinstance(event, Drove) for cell in event.cells]
        if cells:
            self._fleet.drove(self.number, cells)
        return found

    def _obstacle(self, step: int, cell: Cell, t: float) -> list[tuple[str | None, Event]]:
        known = bool(self._known.blocked[cell[1], cell[0]])
        found = super()._obstacle(step, cell, t)
        if not known and self._known.blocked[cell[1], cell[0]]:
            self._fleet.found(self.number, cell)
        return found

    def _handle(self, message: RobotLine, t: float) -> list[tuple[str | None, Event]]:
        if message.kind == "DONE" and not self._fleet.finished(self.number):
            # Its share is driven; the fleet's is not: no answer yet, so it can take more.
            self.version = VERSION
            self._count(message.seq)
            found = self._drove(whole(message.fields[0]))
            return [*found, ("done with its share; waiting for the fleet", Control("DONE"))]
        return super()._handle(message, t)
