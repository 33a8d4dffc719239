"""A fleet's monitor run: K version-2 robots on one map, kept apart, sharing what they find.

:class:`FleetRun` is the coordinator.  It owns the shared map (the obstacles
any robot found), who covered which cell, each robot's *claim* (the cell it
stands on and those it has been sent moves into) and the robots' shares of the
cells left to cover.  Each robot has a :class:`MonitorRun` of its own whose
feeder is a :class:`FleetFeeder`, which asks the coordinator before it
releases a move.

**The hold rule.**  A robot is sent a move only into a cell no other robot
claims, and at most :data:`LOOKAHEAD` moves beyond the cell it stands on: a
robot whose next cell another robot stands on or is about to enter is held
(sent nothing more; it drives what it holds and waits), and released as soon
as that cell is free, the next time its link polls (every 0.1 s at most).  No
two robots are ever sent into one cell, nor into each other's cells (a swap).
A robot held for :data:`DEADLOCK_SECONDS` by one that is not moving (held
itself, as in two robots held by each other, done, or failed) would wait for
ever: the coordinator shares the cells left out again with every robot's cell
a wall to the others' new routes, which sends each a way round.

**A shared obstacle.**  An ``OBS`` from one robot goes on the shared map and
to every other robot's feeder; each one whose remaining route crosses the
cell replans the rest of its share (and says so).  A route is replaced only
while its robot holds no moves: until then the feeder sends it nothing more,
so the new route starts where the robot stands (a robot takes a new route
only from its own step).

**A failed robot** (its link is lost or ends, or it says nothing for
``robot_timeout`` seconds, or it says ``STOPPED``) keeps its cell claimed (it
stands there), and for ``robot_timeout`` seconds more the cells it held moves
into too (a robot that lost its link may still drive them, one frozen may
wake and drive them); the cells nobody has covered are shared out
again among the robots still running (:func:`ccpp_tui.fleet.sharing.share_out`),
from where each stands, and their routes are replaced.  A robot that speaks
again after failing is running again and the cells left are shared out once
more, with it.  A robot that has driven its share says ``DONE``; the host does
not answer it until the whole fleet is done, so it can still be given cells.
Once every cell is covered, a robot still on its way is given a route of no
moves: it says ``DONE`` where it stands, and is answered.

Thread-safety: each feeder is called by its own link's thread only; the
coordinator's state is behind :attr:`FleetRun.lock`; work for a robot (a new
share, an obstacle) is queued for its own thread, which takes it on its next
line or poll.  No Textual here.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np

from ccpp_tui.fleet import FleetPlan, reachable
from ccpp_tui.fleet.sharing import share_out
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import DEFAULT_PLANNER
from ccpp_tui.robot.coverage import CoverageState
from ccpp_tui.robot.feeder import VERSION, WINDOW_MOVES, Phase
from ccpp_tui.robot.fleet_feeder import FleetFeeder, Share
from ccpp_tui.robot.link import LinkState, LinkStatus
from ccpp_tui.robot.run import MonitorRun

#: moves a robot may be sent beyond the cell it stands on
LOOKAHEAD = 3
#: seconds without a line after which a robot counts as failed (``--robot-timeout``)
ROBOT_TIMEOUT = 10.0
#: seconds a ring of robots held by one another waits before it is broken up
DEADLOCK_SECONDS = 1.0


class RobotState(str, Enum):
    RUNNING = "running"
    HELD = "held"  # waiting for a cell another robot claims
    DONE = "done"  # drove its share to the end
    FAILED = "failed"  # and nobody could take its cells
    HANDED_OVER = "handed over"  # failed, its cells shared out among the others


_OUT = (RobotState.FAILED, RobotState.HANDED_OVER)


@dataclass
class FleetRobot:
    """What the coordinator knows of one robot: the coordinator's lock guards it."""

    number: int  # from 1
    run: MonitorRun
    description: str
    cell: Cell
    state: RobotState = RobotState.RUNNING
    claim: tuple[Cell, ...] = ()
    #: the robot whose claim holds this one up, while it is held
    held_by: int | None = None
    held_since: float | None = None
    waits: int = 0
    heard: float = 0.0
    #: it said DONE for the route it has (its share driven)
    finished: bool = False
    link: LinkState = LinkState.CONNECTING
    failure: str | None = None
    failed_at: float | None = None

    @property
    def feeder(self) -> FleetFeeder:
        feeder = self.run.feeder
        assert isinstance(feeder, FleetFeeder)
        return feeder

    @property
    def answered(self) -> bool:
        """Its DONE was answered (the fleet is done): it is quiet for good, and may go."""
        return self.feeder.status.phase is Phase.FINISHED

    @property
    def taking(self) -> bool:
        """It can be given cells: running (held or done with what it had) and placed."""
        return self.state not in _OUT and self.feeder.status.version == VERSION


class FleetRun:
    """K robots' runs over one map following a fleet plan; see the module.

    ``descriptions`` name each robot's link (for the summary).
    """

    def __init__(
        self,
        grid: Grid,
        fleet: FleetPlan,
        order: str,
        planner: str = DEFAULT_PLANNER,
        descriptions: Sequence[str] = (),
        *,
        robot_timeout: float = ROBOT_TIMEOUT,
        lookahead: int = LOOKAHEAD,
        window: int = WINDOW_MOVES,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if lookahead < 1:
            raise ValueError("lookahead must be at least 1 move")
        self.lock = threading.Lock()
        #: seconds, for the timeouts and the makespan (a test's virtual clock, say)
        self.clock = clock
        #: the known map: the obstacles every robot found are on it
        self.grid = grid.copy()
        self.order = order
        self.robot_timeout = robot_timeout
        self.lookahead = lookahead
        starts = [robot.start for robot in fleet.robots]
        self._starts = starts
        self._reachable = reachable(grid, starts[0])
        self._first_reachable = int(np.count_nonzero(self._reachable))
        #: who first covered each cell: a robot's number from 1, 0 for nobody yet
        self.covered_by = np.zeros(grid.blocked.shape, dtype=np.int16)
        #: obstacles found, in order, with the robot that found each
        self.obstacles: list[tuple[Cell, int]] = []
        self.hand_overs = 0
        self.began = self.clock()
        self.done_at: float | None = None
        self.stopping = False
        self._notes: list[str] = []
        self.robots: list[FleetRobot] = []
        for index, each in enumerate(fleet.robots):
            number = index + 1
            share = fleet.territories == number
            feeder = FleetFeeder(
                self, number, grid, each.plan, share, order, window=window, planner=planner
            )
            state = CoverageState(grid, each.plan, order, planner)
            description = descriptions[index] if index < len(descriptions) else f"robot {number}"
            self.robots.append(
                FleetRobot(number, MonitorRun(state, feeder), description, each.start)
            )
        for robot in self.robots:
            robot.claim = (robot.cell,)
            robot.heard = self.began
            x, y = robot.cell
            self.covered_by[y, x] = robot.number
        #: the reachable cells nobody has covered, counted as they are (a move's
        #: check of done is then no pass over the map)
        self._left_count = int(np.count_nonzero(self._left()))

    def robot(self, number: int) -> FleetRobot:
        return self.robots[number - 1]

    # -- from the feeders (each on its own link's thread) ------------------------

    def release(self, number: int, claim: tuple[Cell, ...], ahead: Sequence[Cell]) -> int:
        """How many of the cells ``ahead`` robot ``number`` may be sent moves into now."""
        with self.lock:
            robot = self.robot(number)
            robot.claim = claim
            if robot.state in _OUT:
                return 0  # it comes back first
            room = self.lookahead - (len(claim) - 1)
            now = self.clock()
            taken = {
                cell: other.number
                for other in self.robots
                if other is not robot
                for cell in self._claim_of(other, now)
            }
            granted = 0
            robot.held_by = None
            for cell in ahead[: max(0, room)]:
                holder = taken.get(cell)
                if holder is not None:
                    robot.held_by = holder
                    break
                granted += 1
            if granted:
                robot.claim = claim + tuple(ahead[:granted])
                robot.held_since = None
                if robot.state is RobotState.HELD:
                    robot.state = RobotState.RUNNING
            elif robot.held_by is not None and robot.state is not RobotState.HELD:
                robot.state = RobotState.HELD
                robot.held_since = self.clock()
                robot.waits += 1
            return granted

    def _claim_of(self, robot: FleetRobot, now: float) -> tuple[Cell, ...]:
        """The cells ``robot`` keeps others out of: a failed one, its own after a while."""
        failed_at = robot.failed_at if robot.state in _OUT else None
        if failed_at is not None and now - failed_at >= self.robot_timeout:
            return (robot.cell,)
        return robot.claim

    def heard(self, number: int, claim: tuple[Cell, ...]) -> None:
        """Robot ``number`` said something (its claim as it stands now)."""
        with self.lock:
            robot = self.robot(number)
            robot.heard = self.clock()
            robot.claim = claim

    def claimed(self, number: int, claim: tuple[Cell, ...]) -> None:
        with self.lock:
            self.robot(number).claim = claim

    def drove(self, number: int, cells: Sequence[Cell]) -> None:
        with self.lock:
            robot = self.robot(number)
            for x, y in cells:
                if not self.covered_by[y, x]:
                    self.covered_by[y, x] = number
                    self._left_count -= int(self._reachable[y, x])
            robot.cell = cells[-1]
            self._check_done()

    def rerouted(self, number: int) -> None:
        with self.lock:
            robot = self.robot(number)
            robot.finished = False
            if robot.state is RobotState.DONE:
                robot.state = RobotState.RUNNING

    def found(self, number: int, cell: Cell) -> None:
        """Robot ``number`` found an obstacle at ``cell``: every other robot is told."""
        with self.lock:
            x, y = cell
            if self.grid.blocked[y, x]:
                return
            self.grid.blocked[y, x] = True
            self.obstacles.append((cell, number))
            standing = [robot.cell for robot in self.robots]
            self._reachable = reachable_from(self.grid, standing)
            self._left_count = int(np.count_nonzero(self._left()))
            self._check_done()
            others = [robot for robot in self.robots if robot.number != number]
        for robot in others:
            robot.feeder.tell(cell)

    def finished(self, number: int) -> bool:
        """Robot ``number`` has driven its route to the end: may it stop for good?"""
        with self.lock:
            robot = self.robot(number)
            robot.finished = True
            if robot.state not in _OUT:
                robot.state = RobotState.DONE
            return self.done_at is not None

    # -- from the monitor's thread ------------------------------------------------

    def link_status(self, number: int, status: LinkStatus) -> None:
        """Robot ``number``'s link changed: a lost or ended link is a failed robot."""
        with self.lock:
            robot = self.robot(number)
            was = robot.link
            robot.link = status.state
            lost = status.state is LinkState.RETRYING and was is LinkState.CONNECTED
            if (lost or status.state.final) and robot.state not in _OUT:
                self._fail(robot, status.message)

    def check(self) -> bool:
        """Look for silent robots, robots come back, deadlocks and cells nobody is to cover.

        True if it changed anything (a recording keeps only those checks).
        """
        now = self.clock()
        with self.lock:
            if self.stopping:
                return False
            acted = False
            for robot in self.robots:
                silent = now - robot.heard
                if robot.answered:
                    continue
                if robot.state in _OUT:
                    back = robot.failed_at is not None and robot.heard > robot.failed_at
                    if back and robot.link is LinkState.CONNECTED:
                        self._come_back(robot)
                        acted = True
                elif silent > self.robot_timeout:
                    self._fail(robot, f"nothing heard for {silent:.1f} s")
                    acted = True
                elif robot.feeder.status.phase is Phase.STOPPED:
                    self._fail(robot, "it stopped")
                    acted = True
            acted = self._break_deadlock(now) or acted
            return self._sweep() or acted

    @property
    def done(self) -> bool:
        return self.done_at is not None

    # -- hand-over (the lock held) ------------------------------------------------

    def stop(self) -> None:
        """The run is ending: links that end from now on are no failed robots."""
        with self.lock:
            self.stopping = True

    def _fail(self, robot: FleetRobot, reason: str) -> None:
        if self.stopping or robot.answered:
            return
        robot.failure = reason
        robot.failed_at = self.clock()
        robot.state = RobotState.FAILED
        left = int(np.count_nonzero(self._left()))
        if self.done_at is None and self._share_again(f"robot {robot.number} failed"):
            robot.state = RobotState.HANDED_OVER
            self.hand_overs += 1
            takers = ", ".join(str(other.number) for other in self.robots if other.taking)
            self._note(
                f"robot {robot.number} failed ({reason}): {left} cells left, shared"
                f" out among robots {takers}"
            )
        elif self.done_at is None:
            self._note(f"robot {robot.number} failed ({reason}); no robot can take its cells")

    def _come_back(self, robot: FleetRobot) -> None:
        robot.state = RobotState.RUNNING
        robot.failure = None
        self._note(f"robot {robot.number} is back")
        self._share_again(f"robot {robot.number} is back")

    def _note(self, text: str) -> None:
        self._notes.append(text)

    def take_notes(self) -> list[str]:
        """What happened to the fleet since the last call: failures and returns, in order."""
        with self.lock:
            notes, self._notes = self._notes, []
        return notes

    def _share_again(self, reason: str, round_robots: bool = False) -> bool:
        """Share the cells left among the robots taking cells; False if nobody got any.

        A robot that takes none stands where it failed: its claim is a wall to
        the others, and its cells are not shared while it keeps them.
        ``round_robots``: every robot's claim is a wall to the others' new
        routes too (robots stuck behind standing ones go round them), and no
        share grows through another robot's cell.
        """
        takers = [robot for robot in self.robots if robot.taking]
        if not takers:
            return False
        now = self.clock()
        positions: list[Cell | None] = [
            robot.cell if robot.taking else None for robot in self.robots
        ]
        left = self._left()
        known = self.grid.copy()
        kept: dict[int, tuple[Cell, ...]] = {}
        for robot in self.robots:
            if robot.taking and not round_robots:
                continue
            kept[robot.number] = self._claim_of(robot, now)
            # A taker's claim it drives through itself; a failed robot's nobody may enter.
            for x, y in (robot.cell,) if robot.taking else kept[robot.number]:
                known.blocked[y, x] = True
        labels = share_out(known, positions, left)
        shares = {robot.number: labels == robot.number - 1 for robot in takers}
        if not any(cells.any() for cells in shares.values()):
            return False
        for robot in takers:
            walls = tuple(
                cell for number, claim in kept.items() if number != robot.number for cell in claim
            )
            robot.feeder.tell(Share(shares[robot.number], reason, walls))
            robot.finished = False
        return True

    def _left(self) -> np.ndarray:
        """The reachable cells nobody has covered."""
        left: np.ndarray = self._reachable & (self.covered_by == 0) & ~self.grid.blocked
        return left

    def _break_deadlock(self, now: float) -> bool:
        """A robot held a while by one that is not moving: routes go round the robots standing.

        The one holding it up may be held itself (a ring of robots held by
        one another), done with its share, or failed.
        """
        stuck = [
            robot
            for robot in self.robots
            if robot.state is RobotState.HELD
            and robot.held_by is not None
            and robot.held_since is not None
            and now - robot.held_since >= DEADLOCK_SECONDS
            and self.robot(robot.held_by).state is not RobotState.RUNNING
        ]
        if not stuck:
            return False
        for robot in stuck:
            robot.held_since = now  # once a second at most
        names = ", ".join(f"{robot.number} by {robot.held_by}" for robot in stuck)
        self._share_again(f"robots held: {names}", round_robots=True)
        return True

    def _sweep(self) -> bool:
        """Every robot taking cells has driven its route, yet cells are left: share them out."""
        takers = [robot for robot in self.robots if robot.taking]
        if not takers or not all(robot.finished for robot in takers):
            return False
        return bool(self._left().any()) and self._share_again("cells left over")

    def _check_done(self) -> None:
        """Every cell covered: a robot still on its way has nothing left to do, and stops."""
        if self.done_at is not None or self._left_count:
            return
        self.done_at = self.clock()
        nothing = np.zeros(self.grid.blocked.shape, dtype=bool)
        for robot in self.robots:
            if robot.taking and not robot.finished:
                robot.feeder.tell(Share(nothing, "every cell is covered"))

    # -- the summary ---------------------------------------------------------------

    def makespan(self) -> float:
        """Seconds from the start to the fleet done, or to now."""
        end = self.done_at if self.done_at is not None else self.clock()
        return end - self.began

    def summary(self) -> dict[str, Any]:
        """The fleet's JSON summary: each robot's numbers, and the fleet's."""
        with self.lock:
            reach = int(np.count_nonzero(self._reachable & ~self.grid.blocked))
            left = int(np.count_nonzero(self._left()))
            robots = []
            for robot in self.robots:
                status = robot.feeder.status
                robots.append(
                    {
                        "robot": robot.number,
                        "link": robot.description,
                        "state": robot.state.value,
                        "covered": int(np.count_nonzero(self.covered_by == robot.number)),
                        "steps": status.robot_step,
                        "waits": robot.waits,
                        "replans": status.replans,
                        "cell": list(robot.cell),
                        **({"failure": robot.failure} if robot.failure else {}),
                    }
                )
            return {
                "robots": robots,
                "done": self.done_at is not None,
                "covered": reach - left,
                "reachable": reach,
                "cut_off": self._first_reachable - reach - len(self.obstacles),
                "makespan_s": round(self.makespan(), 3),
                "obstacles": [
                    {"cell": list(cell), "robot": number} for cell, number in self.obstacles
                ],
                "hand_overs": self.hand_overs,
            }


def reachable_from(grid: Grid, cells: Sequence[Cell]) -> np.ndarray:
    """The free cells any of ``cells`` can reach (the ones on an obstacle reach none)."""
    mask = np.zeros(grid.blocked.shape, dtype=bool)
    for cell in cells:
        if grid.is_free(*cell) and not mask[cell[1], cell[0]]:
            mask |= reachable(grid, cell)
    return mask
