"""A fleet's links: K robots' feeds into one :class:`~ccpp_tui.robot.fleet_run.FleetRun`.

:class:`FleetLinks` is the loop the headless monitor (``monitor --no-ui`` with
several links) and the app's Monitor mode both drive: each robot's
:class:`~ccpp_tui.robot.link.RobotLink` runs on a thread of its own and hands
its batches and statuses to the robot's :class:`~ccpp_tui.robot.run.LineInbox`;
:meth:`FleetLinks.step` (called some 20 times a second by whoever watches)
applies them to each robot's coverage state, tells the coordinator of each
link's changes, and runs its :meth:`~ccpp_tui.robot.fleet_run.FleetRun.check`.

Recorded (``--record``), every call that changes the fleet is written to one
fleet recording in the order it happened; replayed (``--replay`` of that
file), one thread makes the same calls again in the same order on the
recording's clock (:mod:`ccpp_tui.robot.fleet_recording`), so the run is the
same run.  No Textual here.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from ccpp_tui.fleet import choose_starts, plan_fleet
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.robot.coverage import CoverageChange
from ccpp_tui.robot.feeder import Phase
from ccpp_tui.robot.fleet_recording import (
    FleetHeader,
    FleetJournal,
    FleetReplay,
    JournaledSession,
    check_replay,
    map_digest,
    read_header,
)
from ccpp_tui.robot.fleet_run import ROBOT_TIMEOUT, FleetRun
from ccpp_tui.robot.link import LinkOptions, LinkState, LinkStatus, RobotLink
from ccpp_tui.robot.protocol import FeedLine
from ccpp_tui.robot.recording import Recorder
from ccpp_tui.robot.run import LineInbox

#: seconds between steps, for whoever drives the loop
STEP_SECONDS = 0.05
#: seconds the done robots have, once the fleet is done, to hear their DONE answered
FAREWELL_SECONDS = 3.0


@dataclass
class FleetNews:
    """What one :meth:`FleetLinks.step` found."""

    #: (robot number, its lines, what they changed in its coverage state)
    batches: list[tuple[int, list[FeedLine], CoverageChange]] = field(default_factory=list)
    #: (robot number, its link's new status)
    statuses: list[tuple[int, LinkStatus]] = field(default_factory=list)
    #: what happened to the fleet: failures, returns
    notes: list[str] = field(default_factory=list)
    #: the fleet is done, since this step
    done: bool = False


class FleetLinks:
    """The robots' links (or a replay of a fleet recording) feeding ``fleet``; see the module.

    ``links``: one robot's link each, in the fleet's order; or ``replay``, a
    fleet recording's driver in their place.  ``journal``: record the run
    there.
    """

    def __init__(
        self,
        fleet: FleetRun,
        links: Sequence[LinkOptions] = (),
        *,
        replay: FleetReplay | None = None,
        journal: FleetJournal | None = None,
        retry_for: float | None = None,
    ) -> None:
        self.fleet = fleet
        self.journal = journal
        self.replay = replay
        self.options = list(links)
        count = len(fleet.robots)
        self.inboxes = [LineInbox() for _ in range(count)]
        #: each robot's link has ended for good (or the replay has)
        self.ended = [False] * count
        self.links: list[RobotLink] = []
        if replay is None and len(self.options) != count:
            raise ValueError(f"{len(self.options)} links for {count} robots")
        placed = fleet.robots[: len(self.options)]  # (none: a replay)
        for robot, options, inbox in zip(
            placed, self.options, self.inboxes[: len(placed)], strict=True
        ):
            link = robot.run.link(
                options.spec,
                inbox.put,
                inbox.put,
                decoder=options.decoder,
                recorder=options.recorder,
                retry_for=retry_for,
            )
            if journal is not None:
                link.session = JournaledSession(robot.feeder, journal, robot.number)
            self.links.append(link)
        self._threads: list[threading.Thread] = []
        self._done_seen = False
        self.done_at: float | None = None

    def start(self) -> None:
        if self.replay is not None:
            self._threads = [self.replay.start(self.fleet, self.inboxes)]
        else:
            self._threads = [link.start() for link in self.links]

    @property
    def over(self) -> bool:
        """Every link has ended (or the replay has)."""
        return all(self.ended)

    def step(self, apply: bool = True) -> FleetNews:
        """Apply what came, tell the coordinator, look for failed robots: what happened.

        ``apply=False`` applies the lines without reporting them (after ctrl+C).
        """
        news = FleetNews()
        for index, inbox in enumerate(self.inboxes):
            robot = self.fleet.robots[index]
            for item in inbox.take_all():
                if isinstance(item, list):
                    change = robot.run.apply(item)
                    if apply:
                        news.batches.append((robot.number, item, change))
                    continue
                if self.replay is None:
                    self._link_status(robot.number, item)
                news.statuses.append((robot.number, item))
                self.ended[index] = self.ended[index] or item.state.final
        if self.replay is None:
            self._check()  # a replay checks where the recording did
        news.notes = self.fleet.take_notes()
        if self.fleet.done and not self._done_seen:
            self._done_seen = True
            self.done_at = time.monotonic()
            news.done = True
        return news

    def _link_status(self, number: int, status: LinkStatus) -> None:
        if self.journal is None:
            self.fleet.link_status(number, status)
        else:
            self.journal.event(
                {"r": number, "status": status.state.value, "message": status.message},
                lambda: self.fleet.link_status(number, status),
            )

    def _check(self) -> None:
        journal = self.journal
        if journal is None:
            self.fleet.check()
        else:
            journal.event({"check": True}, self.fleet.check, keep=bool)

    def farewell_over(self) -> bool:
        """The fleet is done: every robot still there has heard its DONE answered, or time is up."""
        if self.done_at is None:
            return False
        if time.monotonic() - self.done_at >= FAREWELL_SECONDS or self.replay is not None:
            return True
        return all(
            not robot.taking or robot.feeder.status.phase is Phase.FINISHED
            for robot in self.fleet.robots
        )

    def stop(self) -> None:
        """The run is ending: links ending from now on are no failed robots."""
        if self.journal is not None:
            self.journal.event({"stop": True}, self.fleet.stop)
        elif self.replay is None:
            self.fleet.stop()  # (a replay stops the fleet where the recording did)
        for link in self.links:
            link.stop()
        if self.replay is not None:
            self.replay.stop()

    @property
    def running(self) -> bool:
        """A link's thread is still there, or lines wait in an inbox."""
        return any(thread.is_alive() for thread in self._threads) or any(
            inbox.waiting for inbox in self.inboxes
        )

    def join(self) -> list[str]:
        """Wait for the threads (once :attr:`running` is over); what the recorders had to say."""
        for thread in self._threads:
            thread.join()
        notes = []
        recorders = [options.recorder for options in self.options]
        for recorder in [*recorders, self.journal.recorder if self.journal else None]:
            note = recorder.close() if recorder is not None else None
            if note is not None:
                notes.append(note)
        return notes

    def failed(self) -> bool:
        """A link failed for good."""
        return any(link.state is LinkState.FAILED for link in self.links)


def open_fleet(
    grid: Grid,
    starts: Sequence[Cell],
    planner: str,
    order: str,
    links: Sequence[LinkOptions] = (),
    *,
    replay: FleetReplay | None = None,
    record: str | None = None,
    robot_timeout: float = ROBOT_TIMEOUT,
    retry_for: float | None = None,
) -> FleetLinks:
    """Plan the fleet from ``starts`` and make its run and its links (none started yet).

    ``replay``: a fleet recording's driver in place of ``links``; its header's
    starts, planner, order, timeout and links are the run's.  ``record``: the
    file to record the run to (checked by :func:`check_target` already).
    Raises :class:`~ccpp_tui.robot.recording.RecordingError` if it cannot be written.
    """
    if replay is not None:
        header = read_header(replay.path)
        starts, planner, order = header.starts, header.planner, header.order
        robot_timeout = header.robot_timeout
    else:
        descriptions = tuple(options.spec.description for options in links)
        header = FleetHeader(
            tuple(starts), descriptions, planner, order, robot_timeout, map_digest(grid)
        )
    plan = plan_fleet(grid, list(starts), planner, order)
    journal = None
    if record is not None and replay is None:
        journal = FleetJournal(Recorder(record, "fleet", header=header.json()))
    clock: Callable[[], float] = time.monotonic
    if replay is not None:
        clock = replay.clock
    elif journal is not None:
        clock = journal.clock
    fleet = FleetRun(
        grid, plan, order, planner, header.links, robot_timeout=robot_timeout, clock=clock
    )
    return FleetLinks(fleet, links, replay=replay, journal=journal, retry_for=retry_for)


@dataclass(frozen=True)
class FleetRequest:
    """A fleet to watch, as the command line or the connect dialog asks for it.

    ``links`` one a robot, or ``replay``, a fleet recording; ``starts`` the
    robots' starts (the first ones given, the rest chosen from the map's
    start); ``record`` a file to record the run to.
    """

    links: tuple[LinkOptions, ...] = ()
    replay: str | None = None
    replay_speed: float = 1.0
    starts: tuple[Cell, ...] = ()
    record: str | None = None
    robot_timeout: float = ROBOT_TIMEOUT
    retry_for: float | None = None

    def open(
        self,
        grid: Grid,
        planner: str,
        order: str,
    ) -> FleetLinks:
        """Plan the fleet over ``grid`` (a second or so on the room) and make its links.

        Raises ``ValueError`` for a map with fewer reachable cells than robots,
        :class:`~ccpp_tui.robot.recording.RecordingError` for a recording that
        cannot be read or written.
        """
        replay = None
        starts = list(self.starts)
        if self.replay is not None:
            replay = FleetReplay(self.replay, self.replay_speed)
            header = check_replay(self.replay, grid)
            starts = list(header.starts)
        elif len(starts) < len(self.links):
            first = starts[0] if starts else grid.effective_start
            if first is None:
                raise ValueError("the map has no free cell")
            starts = choose_starts(grid, first, len(self.links), starts)
        return open_fleet(
            grid,
            starts,
            planner,
            order,
            self.links,
            replay=replay,
            record=self.record,
            robot_timeout=self.robot_timeout,
            retry_for=self.retry_for,
        )
