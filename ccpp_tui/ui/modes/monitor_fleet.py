"""Monitor mode with several robots: the fleet's run, watched from the Monitor panel.

:class:`FleetMonitoring` is the part of :class:`~ccpp_tui.ui.modes.monitor.MonitorPanel`
that watches a fleet.  The fleet's run is the headless monitor's
(:class:`~ccpp_tui.robot.fleet_links.FleetLinks` over a
:class:`~ccpp_tui.robot.fleet_run.FleetRun`): it is opened (the fleet
planned) in a thread worker from the run's map, and a second thread worker
steps it some 20 times a second, as ``monitor --no-ui`` does, and posts what
changed with a snapshot of the fleet (who covered which cell, whose share
each cell left is in, where each robot stands, the summary), which the UI
thread only draws.  The panel shows a row a robot (its state, covered cells
and steps) in place of one robot's numbers.
"""

from __future__ import annotations

import asyncio
import contextlib
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from rich.style import Style
from rich.text import Text
from textual import on, work
from textual.message import Message
from textual.widget import Widget
from textual.widgets import Log, Static
from textual.worker import Worker, WorkerCancelled, WorkerFailed, get_current_worker

from ccpp_tui.maps.grid import Cell
from ccpp_tui.robot.feeder import VERSION
from ccpp_tui.robot.fleet_links import STEP_SECONDS, FleetLinks, FleetNews, FleetRequest
from ccpp_tui.robot.fleet_run import FleetRun, RobotState
from ccpp_tui.robot.link import LinkOptions, LinkState
from ccpp_tui.robot.protocol import Rerouted, log_line, visible
from ccpp_tui.robot.recording import RecordingError
from ccpp_tui.robot.sources import DEFAULT_BAUD, ExecSpec, SerialSpec, SourceSpec
from ccpp_tui.ui.drawing.look import Layer, robot_marker_class
from ccpp_tui.ui.messages import MonitorNotice, RunWanted
from ccpp_tui.ui.modes.monitor_stats import clock
from ccpp_tui.ui.screens.connect import COMMAND_PREFIX
from ccpp_tui.ui.widgets.legend import Legend
from ccpp_tui.ui.widgets.map_view import ZOOM_WIDTHS

if TYPE_CHECKING:
    from ccpp_tui.robot.coverage import CoverageState
    from ccpp_tui.ui.widgets.map_view import MapView

#: seconds between snapshots of the fleet drawn while nothing new comes
SNAPSHOT_SECONDS = 0.25
#: seconds the panel, as it goes, waits for the fleet's links to end
CLOSE_SECONDS = 3.0


@dataclass(frozen=True)
class FleetSnapshot:
    """The fleet as one step left it, taken in the stepping thread."""

    #: who covered each cell, robot numbers from 1 (0: nobody)
    covered_by: np.ndarray
    #: whose share each cell still to cover is in (0: nobody's)
    shares: np.ndarray
    #: each robot's cell and heading
    robots: tuple[tuple[Cell, str | None], ...]
    obstacles: tuple[Cell, ...]
    summary: dict[str, Any]
    #: what each robot is doing, as its row says it
    states: tuple[str, ...]


def snapshot(fleet: FleetRun) -> FleetSnapshot:
    """The fleet now (some milliseconds on a big map: made off the UI thread)."""
    summary = fleet.summary()
    with fleet.lock:
        covered_by = fleet.covered_by.copy()
        shares = np.zeros(covered_by.shape, dtype=np.int16)
        for robot in fleet.robots:
            if robot.taking:
                shares[robot.feeder.to_cover()] = robot.number
        shares[covered_by > 0] = 0
        robots = tuple((robot.cell, robot.run.state.heading) for robot in fleet.robots)
        obstacles = tuple(cell for cell, _number in fleet.obstacles)
        states = tuple(
            robot_state(robot.state, robot.feeder.status.version) for robot in fleet.robots
        )
    return FleetSnapshot(covered_by, shares, robots, obstacles, summary, states)


def robot_state(state: RobotState, version: int) -> str:
    """A robot's state as its row says it: a running robot is streaming once it is placed."""
    if state is RobotState.RUNNING:
        return "streaming" if version == VERSION else "connecting"
    return str(state.value)


def fleet_rows(shot: FleetSnapshot, now: float, colour: Callable[[int], Style]) -> Text:
    """The fleet's numbers, then a row a robot (state, covered, steps).

    26 columns for up to 9,999 cells a robot, so the 30-column panel at
    80x24 cuts none.  ``colour(number)``: robot ``number``'s marker's style.
    """
    summary = shot.summary
    text = Text()
    done = " DONE" if summary["done"] else ""
    for name, value in (
        ("fleet", f"{len(shot.robots)} robots{done}"),
        ("covered", f"{summary['covered']:,}/{summary['reachable']:,}"),
        ("obstacles", f"{len(summary['obstacles']):,} found"),
        ("hand-overs", f"{summary['hand_overs']:,}"),
        ("elapsed", clock(summary["makespan_s"] if summary["done"] else now)),
    ):
        text.append(f"{name:<11}", style="dim")
        text.append(f"{value}\n")
    robots = summary["robots"]
    cells = max(5, *(len(f"{each['covered']:,}") for each in robots))
    steps = max(5, *(len(f"{each['steps']:,}") for each in robots)) + 1
    text.append(f"{'':3}{'state':<12}{'cells':>{cells}}{'steps':>{steps}}\n", style="dim")
    for each, state in zip(robots, shot.states, strict=True):
        text.append(f"{each['robot']:>2}", style=colour(each["robot"]))
        text.append(" ")
        text.append(f"{state:<12}", style="bold" if state in ("failed", "handed over") else "")
        text.append(f"{each['covered']:>{cells},}{each['steps']:>{steps},}\n")
    return text


class FleetMonitoring(Widget):
    """The Monitor panel's fleet: opened from a request, stepped, drawn; see the module.

    Mixed into :class:`~ccpp_tui.ui.modes.monitor.MonitorPanel`, whose view,
    log and stats it draws on.
    """

    if TYPE_CHECKING:  # the panel's own

        @property
        def view(self) -> MapView: ...
        @property
        def state(self) -> CoverageState | None: ...

        spec: SourceSpec | None

        def connect(self, spec: SourceSpec) -> None: ...
        async def _stop_link(self) -> None: ...

    #: the actions that command or change one robot's run, not a fleet's
    SINGLE_ROBOT_ACTIONS = ("command", "export", "keep_obstacles", "discard_obstacles", "follow")

    def say(self, text: str, error: bool = False) -> None:
        """Ask the screen to show ``text`` on its status line.

        A status may quote a device or a recording: its control characters
        are made visible here, and the status line shows it as plain text.
        """
        self.post_message(MonitorNotice(visible(text), error))

    class _FleetOpened(Message):
        def __init__(self, links: FleetLinks | None, error: str | None = None) -> None:
            super().__init__()
            self.links = links
            self.error = error

    class _FleetStepped(Message):
        def __init__(self, links: FleetLinks, news: FleetNews, shot: FleetSnapshot) -> None:
            super().__init__()
            self.links = links
            self.news = news
            self.shot = shot

    #: the fleet watched, once opened
    fleet_links: FleetLinks | None = None
    #: the fleet asked for: opened once there is a run (its map)
    fleet_request: FleetRequest | None = None
    #: the last snapshot drawn
    fleet_shot: FleetSnapshot | None = None
    _fleet_worker: Worker[None] | None = None

    def connect_links(self, specs: list[SourceSpec]) -> None:
        """The connect dialog's answer: one robot as before, several a fleet."""
        if len(specs) == 1:
            self.connect(specs[0])
        else:
            self.connect_fleet(FleetRequest(tuple(LinkOptions(spec) for spec in specs)))

    def connect_fleet(self, request: FleetRequest) -> None:
        """Watch the fleet ``request`` names, once there is a run (it is planned on its map)."""
        self.fleet_request = request
        if self.state is not None:
            self._open_fleet(request)

    def fleet_run_began(self) -> None:
        """A run began (its map is there): a fleet asked for opens now, or again."""
        if self.fleet_request is not None:
            self._open_fleet(self.fleet_request)

    @work(thread=True, exclusive=True, group="fleet-open", exit_on_error=False)
    def _open_fleet(self, request: FleetRequest) -> None:
        state = self.state
        if state is None:
            return
        self.say(f"Planning {len(request.links) or 'the recorded'} robots' shares...")
        try:
            links = request.open(state.grid, state.planner, state.order)
        except (ValueError, RecordingError) as error:
            self.post_message(self._FleetOpened(None, str(error)))
            return
        self.post_message(self._FleetOpened(links))

    @on(_FleetOpened)
    async def _fleet_opened(self, message: _FleetOpened) -> None:
        links = message.links
        if links is None:
            self.say(f"Cannot watch the fleet: {message.error}", error=True)
            return
        if self.fleet_request is None:  # one robot was connected meanwhile
            links.join()  # (closes a recording begun for nothing)
            return
        await self._stop_link()
        if self.fleet_links is not None:
            self.fleet_links.stop()  # the fleet before (its stepping thread sees it replaced)
        self.fleet_links = links
        view = self.view
        view.show_grid(links.fleet.grid)
        view.set_planned(None)
        view.set_robot(None)
        self.query_one("#monitor-log", Log).clear()
        self.query_one("#monitor-legend", Legend).robots = len(links.fleet.robots)
        if view.zoom == 1 and links.fleet.grid.width * ZOOM_WIDTHS[1] > view.size.width:
            view.zoom = 0  # one character a cell: the whole fleet in view, if it fits
        links.start()
        self._fleet_worker = self._step_fleet(links)
        self.refresh_bindings()
        self.say(self.fleet_hint())

    def dialog_fields(self) -> tuple[str, int, tuple[str, ...]]:
        """The connect dialog's fields as they are now: the device, the baud, more robots."""
        request = self.fleet_request
        specs = [options.spec for options in request.links] if request else [self.spec]
        serial = [spec for spec in specs if isinstance(spec, SerialSpec)]
        baud = serial[0].baudrate if serial else DEFAULT_BAUD
        entries = [
            f"{COMMAND_PREFIX}{spec.command}" if isinstance(spec, ExecSpec) else spec.url
            for spec in specs
            if isinstance(spec, SerialSpec) or (request and isinstance(spec, ExecSpec))
        ]
        return (entries[0] if entries else ""), baud, tuple(entries[1:])

    def fleet_hint(self) -> str:
        robots = len(self.fleet_links.fleet.robots) if self.fleet_links else 0
        return (
            f"Monitor mode: watching {robots} robots; c connects others, r reconnects them,"
            " n starts over, ? lists every key"
        )

    def reconnect_fleet(self) -> None:
        if self.fleet_links is not None:
            for link in self.fleet_links.links:
                link.reconnect()

    def disconnect_fleet(self) -> None:
        """Close every robot's link (r opens them again): the host takes them as failed."""
        if self.fleet_links is not None:
            for link in self.fleet_links.links:
                link.disconnect()

    async def close_fleet(self) -> None:
        """The panel goes: stop the fleet, and let it close its recording (a second or so)."""
        worker = self._fleet_worker
        self.stop_fleet(restore=False)
        if worker is not None and not worker.is_finished:
            with contextlib.suppress(WorkerCancelled, WorkerFailed, asyncio.TimeoutError):
                await asyncio.wait_for(worker.wait(), CLOSE_SECONDS)

    def stop_fleet(self, restore: bool = True) -> None:
        """Stop watching the fleet (its links stop; the stepping thread ends with them).

        ``restore``: the map shows one robot's run again, a new one planned for it.
        """
        links, self.fleet_links = self.fleet_links, None
        if links is None:
            return
        links.stop()
        self.fleet_shot = None
        if restore:
            view = self.view
            view.set_owners(None)
            view.set_robots(())
            view.set_layer(Layer.COVERED, [])
            self.query_one("#monitor-legend", Legend).robots = 1
            self.post_message(RunWanted())

    @work(thread=True, group="fleet-step", exit_on_error=False)
    def _step_fleet(self, links: FleetLinks) -> None:
        """Step the fleet as ``monitor --no-ui`` does, posting what changed, until it is over."""
        worker = get_current_worker()
        shot_at = 0.0
        stopped = False
        while True:
            if (self.fleet_links is not links or worker.is_cancelled) and not stopped:
                # Another fleet, one robot, or the panel went: the links stop,
                # and the recording is closed once their threads are done.
                links.stop()
                stopped = True
            news = links.step()
            now = time.monotonic()
            changed = news.batches or news.statuses or news.notes or news.done
            if changed or now - shot_at >= SNAPSHOT_SECONDS:
                shot_at = now
                self.post_message(self._FleetStepped(links, news, snapshot(links.fleet)))
            if (stopped or links.over) and not links.running:
                break  # stopped, or every link ended (a replay's end)
            time.sleep(STEP_SECONDS)
        for note in links.join():
            self.say(note)

    @on(_FleetStepped)
    def _fleet_stepped(self, message: _FleetStepped) -> None:
        if message.links is not self.fleet_links:
            return  # a fleet since stopped
        news, shot = message.news, message.shot
        self.fleet_shot = shot
        self.draw_fleet(shot)
        log = self.query_one("#monitor-log", Log)
        for number, lines, _change in news.batches:
            log.write_lines(f"r{number} {log_line(item)}" for item in lines[-100:])
            rerouted = [item.line for item in lines if isinstance(item.event, Rerouted)]
            if rerouted and not shot.summary["done"]:  # (once done, the log has them)
                self.say(f"Robot {number}: {rerouted[-1]}")
        for number, status in news.statuses:
            log.write_line(f"r{number} [{status.state.value}] {visible(status.message)}")
        for note in news.notes:
            log.write_line(note)
            self.say(note.capitalize(), error="failed" in note)
        if news.done:
            summary = shot.summary
            self.say(
                f"Fleet done: {summary['covered']:,} cells covered by {len(shot.robots)} robots"
            )
        if news.statuses:
            self._show_fleet_link()
        self.show_fleet_stats()

    def draw_fleet(self, shot: FleetSnapshot) -> None:
        """The robots' cells and markers, each robot's in its colour, and the obstacles found."""
        view = self.view
        view.set_layer(Layer.COVERED, shot.covered_by > 0)
        view.set_layer(Layer.DISCOVERED, list(shot.obstacles))
        owners = np.where(shot.covered_by > 0, shot.covered_by, shot.shares)
        view.set_owners(owners)
        view.set_robots(shot.robots)

    def _show_fleet_link(self) -> None:
        links = self.fleet_links
        if links is None:
            return
        states = [link.state for link in links.links]
        label = self.query_one("#monitor-link", Static)
        if links.replay is not None:
            text = f"replay of {links.replay.path.name} at {links.replay.speed:g}x"
        else:
            connected = sum(state is LinkState.CONNECTED for state in states)
            text = f"{len(states)} robots: {connected} connected"
        label.update(Text(text), layout=False)
        label.set_class(all(s is LinkState.CONNECTED for s in states), "-connected")
        label.set_class(any(s is LinkState.RETRYING for s in states), "-trouble")

    def show_fleet_stats(self) -> None:
        shot = self.fleet_shot
        if shot is None:
            return
        stats = self.query_one("#monitor-stats", Static)
        view = self.view

        def colour(number: int) -> Style:
            return view.get_component_rich_style(robot_marker_class(number))

        stats.update(fleet_rows(shot, shot.summary["makespan_s"], colour), layout=False)
