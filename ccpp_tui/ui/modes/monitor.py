"""Monitor mode: watch a robot cover the map live, over serial, a command or a replay.

:class:`MonitorPanel` is the panel the app shows in Monitor mode::

    MonitorPanel (Vertical)
      Horizontal #monitor-top
        MapView #monitor-map      the map, the planned path, reported, off-plan,
                                  discovered cells, and the robot with its heading
        Vertical #monitor-side    the link's state, progress numbers, the legend
      Log #monitor-log            the last lines received (and sent)

It watches one :class:`~ccpp_tui.robot.run.MonitorRun`, the headless
monitor's, through one :class:`~ccpp_tui.robot.link.RobotLink` run in a thread
worker, whose callbacks only queue batches in the run's
:class:`~ccpp_tui.robot.run.LineInbox` (which posts a message when something
comes into an inbox nobody has looked at).  A second thread applies the queue
to the coverage state (an ``OBS`` line replans) and posts what changed, which
the UI thread draws with numpy.  The inbox is bounded as the headless
monitor's is, so a flood waits in the pipe or the port, not in memory.  Lines
no one can take (the link is closing, or there is no run) are thrown away and
shown as ``dropped``.  The coverage state lives in the panel, not the link: a
lost device, a reconnect, or a new connection all keep it.  Several robots
are a fleet (:mod:`ccpp_tui.ui.modes.monitor_fleet`).

Data goes down, requests come up: the map and plan are handed to the panel
(``grid=``, ``plan=``, or :meth:`MonitorPanel.begin_run` once the screen has
prepared the run it asked for), and the panel posts its requests and news as
the messages of :mod:`ccpp_tui.ui.messages`, never looking at its screen.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from pathlib import Path
from typing import ClassVar

import numpy as np
from rich.text import Text
from textual import on, work
from textual.app import ComposeResult
from textual.binding import BindingType
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.widgets import Log, Static
from textual.worker import Worker, WorkerCancelled, WorkerFailed, WorkerState

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import Plan
from ccpp_tui.planner.registry import DEFAULT_PLANNER
from ccpp_tui.robot.coverage import CoverageChange, CoverageState
from ccpp_tui.robot.feeder import StreamFeeder
from ccpp_tui.robot.fleet_links import FleetRequest
from ccpp_tui.robot.link import LineDecoder, LinkState, LinkStatus, RobotLink
from ccpp_tui.robot.protocol import (
    Diagnostic,
    FeedLine,
    Rerouted,
    SensorFault,
    log_line,
    visible,
)
from ccpp_tui.robot.recording import Recorder
from ccpp_tui.robot.run import LineInbox, MonitorRun
from ccpp_tui.robot.sources import SourceSpec
from ccpp_tui.ui.drawing.trail import Trail
from ccpp_tui.ui.keys import MONITOR_KEYS
from ccpp_tui.ui.long_lived import freeze_long_lived
from ccpp_tui.ui.messages import (
    ExportRest,
    KeepObstacles,
    LinkChanged,
    MonitorUpdated,
    RunWanted,
)
from ccpp_tui.ui.modes.monitor_fleet import FleetMonitoring
from ccpp_tui.ui.modes.monitor_stats import (
    NOT_CONNECTED,
    SENT,
    Activity,
    mode_hint,
    mostly_off_plan,
    plan_checked,
    rows_text,
    stats_rows,
)
from ccpp_tui.ui.monitor_run import PreparedRun, prepare_run
from ccpp_tui.ui.navigation import MapNavigation
from ccpp_tui.ui.screens.confirm import ConfirmDialog
from ccpp_tui.ui.screens.connect import ConnectDialog
from ccpp_tui.ui.widgets.legend import MONITOR_SWATCHES, Legend
from ccpp_tui.ui.widgets.map_view import Layer, MapView

LOG_LINES = 1000  # lines the log keeps
#: seconds between refreshes of the progress numbers (elapsed, rate, last line)
STATS_INTERVAL = 0.25


class MonitorPanel(FleetMonitoring, MapNavigation, Vertical, can_focus=True):
    """Monitor mode: a robot's live coverage of the map; see the module docstring."""

    DEFAULT_CSS = Path(__file__).with_name("monitor.tcss").read_text(encoding="utf-8")

    BINDINGS: ClassVar[list[BindingType]] = MONITOR_KEYS

    class _LinesArrived(Message):
        """Batches are waiting in the inbox (posted from the link's thread)."""

    class _Applied(Message):
        """A batch was applied to ``state`` in the applying thread: draw ``change``."""

        def __init__(
            self,
            state: CoverageState,
            lines: list[FeedLine],
            change: CoverageChange,
            planned: Trail | None,
            counted: int,
        ) -> None:
            super().__init__()
            self.state, self.lines, self.change, self.planned = state, lines, change, planned
            #: the state's count of robot lines once this batch was applied
            self.counted = counted

    class _StatusArrived(Message):
        def __init__(self, status: LinkStatus) -> None:
            super().__init__()
            self.status = status

    def __init__(
        self,
        spec: SourceSpec | None = None,
        *,
        grid: Grid | None = None,
        plan: Plan | None = None,
        order: str | None = None,
        decoder: LineDecoder | None = None,
        recorder: Recorder | None = None,
        fleet: FleetRequest | None = None,
        id: str | None = "monitor-panel",
    ) -> None:
        """``fleet``: watch these robots, once the run's map is there."""
        super().__init__(id=id)
        self.spec = spec
        self.fleet_request = fleet
        #: the run given when made (a panel outside the app), started when mounted
        self._given = None if grid is None or plan is None else (grid, plan, order or plan.order)
        self._decoder = decoder
        self._recorder = recorder
        self.state: CoverageState | None = None
        #: what the robot is doing, as its lines and the commands sent tell
        self.activity = Activity.WAITING
        #: "most reports are off plan" was said for this run
        self._warned_off_plan = False
        #: feeds a version-2 robot its path, on the link's thread; one per run, kept across links
        self.feeder: StreamFeeder | None = None
        self.link: RobotLink | None = None
        self.status: LinkStatus | None = None
        self.follow = True
        self._link_worker: Worker[LinkStatus] | None = None
        #: a connection asked for before there was a run: opened when it starts
        self._pending: SourceSpec | None = None
        self.run: MonitorRun | None = None
        #: the link's batches on their way to the run; kept across runs and links
        self.inbox = LineInbox(arrived=self._lines_arrived)
        #: the run's count of robot lines as of the last batch drawn; the
        #: state's own count runs ahead of it while a batch is on its way here
        self.drawn_lines = 0
        #: a thread is applying the inbox to the state (guarded by the inbox's lock)
        self._applying = False

    def compose(self) -> ComposeResult:
        view = MapView(id="monitor-map")
        with Horizontal(id="monitor-top"):
            yield view
            with Vertical(id="monitor-side"):
                yield Static(NOT_CONNECTED, id="monitor-link")
                yield Static("", id="monitor-stats")
                yield Legend(view, MONITOR_SWATCHES, id="monitor-legend")
        yield Log(max_lines=LOG_LINES, id="monitor-log")

    @property
    def view(self) -> MapView:
        return self.query_one("#monitor-map", MapView)

    def on_mount(self) -> None:
        self.set_interval(STATS_INTERVAL, self._show_stats)
        if self._given is not None:
            self.start_run(*self._given)
        if self.spec is not None:
            self.connect(self.spec)

    def on_show(self) -> None:
        # Asked for when first shown, not at start-up: Edit mode may change the map first.
        if self.state is None:
            self.post_message(RunWanted())

    async def on_unmount(self) -> None:
        await self.close_fleet()
        await self._stop_link()
        if self._recorder is not None:
            self._recorder.close()

    # -- the run -----------------------------------------------------------

    def start_run(self, grid: Grid, plan: Plan, order: str, planner: str = DEFAULT_PLANNER) -> None:
        """Start over on ``grid`` following ``plan``: nothing reported yet.

        The panel keeps ``grid`` (a snapshot: the caller must not change it).
        A connection asked for before there was a run opens now.  On a big map,
        make the run with :func:`prepare_run` in a worker and call :meth:`begin_run`.
        """
        run = prepare_run(grid, plan, order, planner)
        assert run is not None  # (nothing cancels it)
        self.begin_run(run)

    @property
    def dropped(self) -> int:
        return self.inbox.dropped  # lines no one could take, since the panel was made

    def begin_run(self, prepared: PreparedRun) -> None:
        """Start over with a run :func:`prepare_run` made (this draws it)."""
        self.run = run = prepared.run
        self.state = run.state
        self.drawn_lines = run.state.lines
        self.feeder = run.feeder
        self.activity = Activity.WAITING
        self._warned_off_plan = False
        grid, plan = run.state.grid, run.state.plan
        if self.link is not None:
            self.link.session = self.feeder  # the link carries on, feeding the new run
            self.link.size = grid.size  # the map may have been resized since it connected
        view = self.view
        view.show_grid(grid)
        view.set_planned(prepared.planned)
        view.set_robot(None)
        view.cursor = plan.start
        self.query_one("#monitor-log", Log).clear()
        self._show_stats()
        self.refresh_bindings()
        # Lines that came while there was no run waited for one: apply them now.
        if self.inbox.waiting:
            self._take_lines()
        pending, self._pending = self._pending, None
        if pending is not None:
            self._start_link(pending)
        self.fleet_run_began()

    def forget_run(self) -> None:
        """The map changed under the run (another map was opened): plan a new run for it."""
        self.state = self.run = None
        self.refresh_bindings()
        if self.display and self.is_on_screen:
            self.post_message(RunWanted())

    def cannot_run(self, reason: str) -> None:
        """Say why there is no run (the map has nothing to plan, say)."""
        self.query_one("#monitor-link", Static).update(f"cannot monitor: {reason}")

    def connect(self, spec: SourceSpec) -> None:
        """Read from ``spec`` from now on (after closing any link); the coverage stays.

        With no run yet, the link opens when :meth:`start_run` is called.
        """
        self.spec, self.fleet_request = spec, None
        self.stop_fleet()
        if self.state is None:
            self._pending = spec
            return
        self._start_link(spec)

    @work(exclusive=True, group="monitor-connect", exit_on_error=False)
    async def _start_link(self, spec: SourceSpec) -> None:
        await self._stop_link()
        assert self.run is not None
        link = self.run.link(
            spec,
            self._deliver,
            self._status_from_thread,
            decoder=self._decoder,
            recorder=self._recorder,
        )
        self.link = link
        self._link_worker = self.run_worker(
            link.run, thread=True, group="robot-link", name=spec.description, exit_on_error=False
        )
        self.refresh_bindings()

    async def _stop_link(self) -> None:
        """Stop the link and wait for its thread, whether it is running or ended by itself."""
        link, self.link = self.link, None
        worker, self._link_worker = self._link_worker, None
        if link is not None:
            link.stop()
        if worker is None or worker.is_finished:
            # A source that ended by itself (a replay's end, an exited command)
            # has no thread left to wait for.
            return
        # Over either way; a failure was reported through the link's status.
        with contextlib.suppress(WorkerCancelled, WorkerFailed):
            await worker.wait()

    # Called on the link's thread: queue (the inbox posts), never touch a widget.
    def _deliver(self, batch: list[FeedLine]) -> None:
        """Queue ``batch``, waiting for room while a link and a run are there to take it."""
        self.inbox.put(batch, may_wait=lambda: self.link is not None and self.state is not None)

    def _lines_arrived(self) -> None:
        self.post_message(self._LinesArrived())

    def _status_from_thread(self, status: LinkStatus) -> None:
        self.post_message(self._StatusArrived(status))

    @on(_LinesArrived)
    def _take_lines(self) -> None:
        run = self.run
        with self.inbox.guard:
            if self._applying or run is None:
                return  # the applying thread takes these too when it looks again
            self._applying = True
        self._apply_in_thread(run)

    @work(thread=True, group="monitor-apply", exit_on_error=False)
    def _apply_in_thread(self, run: MonitorRun) -> None:
        """Apply what is queued to ``run`` (an OBS line replans: seconds on a big map).

        Runs until the inbox is empty, posting one ``_Applied`` per batch taken;
        the UI thread only draws what changed.
        """
        while True:
            batches = self.inbox.take_all(when_empty=self._stop_applying)
            if not batches:
                return
            lines = [item for batch in batches if isinstance(batch, list) for item in batch]
            change = run.apply(lines)
            counted = run.state.lines
            planned = None
            if change.replanned is not None:
                grid = run.state.grid
                freeze_long_lived(grid.width * grid.height)  # the new plan and its path's cells
                planned = Trail.from_path(grid.width, grid.height, change.replanned.xy)
            self.post_message(self._Applied(run.state, lines, change, planned, counted))

    def _stop_applying(self) -> None:
        self._applying = False

    @on(_Applied)
    def _applied(self, message: _Applied) -> None:
        state = self.state
        if state is None or message.state is not state:
            return  # a run since replaced by a new one
        change = message.change
        self.drawn_lines = message.counted
        self._draw(change, message.planned)
        log = self.query_one("#monitor-log", Log)
        unshown = len(message.lines) - LOG_LINES
        if unshown > 0:
            log.write_line(f"[{unshown:,} lines not shown: more came at once than the log keeps]")
        log.write_lines(log_line(item) for item in message.lines[-LOG_LINES:])
        rerouted = [item.line for item in message.lines if isinstance(item.event, Rerouted)]
        if rerouted:
            self.say(rerouted[-1].capitalize())  # a version-2 robot, rerouted by the feeder
            self.refresh_bindings()
        elif change.replanned is not None:
            plan = change.replanned
            self.say(
                f"Obstacle at {state.obstacles[-1]}: replanned {len(plan.xy) - 1:,} moves "
                f"from {plan.start}; e exports them, k keeps the obstacle in the map"
            )
            self.refresh_bindings()
        for item in message.lines:
            if isinstance(item.event, SensorFault) or (
                isinstance(item.event, Diagnostic) and item.event.warning
            ):
                # A failure of background work: on the status line and as a notification.
                self.say(item.line, error=True)
                self.notify(visible(item.line), severity="warning", timeout=10, markup=False)
        activity = self.activity.after(message.lines)
        if activity is not self.activity:
            self.activity = activity
            self.refresh_bindings()
            if activity is Activity.STOPPED:
                self.say("The robot stopped its run: n starts a new run")
        if change.done:
            cut = f"; {state.cut_off:,} cut off by the obstacles found" if state.cut_off else ""
            self.say(f"DONE: {state.coverage:.1%} of the planned cells reached{cut}")
        if not self._warned_off_plan and mostly_off_plan(state):
            self._warned_off_plan = True
            # Short enough for the status line's two lines at 80 columns.
            warning = (
                f"Most cells are off the plan ({plan_checked(state)}): another planner?"
                " Pick it in Plan mode (F3, then d), then n here plans anew"
            )
            self.say(warning, error=True)
            self.notify(warning, title="Off plan", severity="warning", timeout=10)
        self._show_stats()  # the numbers of the batch just drawn, not a tick later
        self.post_message(MonitorUpdated(self, change))

    def _draw(self, change: CoverageChange, planned: Trail | None) -> None:
        state = self.state
        assert state is not None
        view = self.view
        if change.cells:
            # Whole arrays: the changed cells picked out of each of the state's masks.
            xy = np.array(list(change.cells), dtype=np.intp).reshape(-1, 2)
            xs, ys = xy[:, 0], xy[:, 1]
            for layer, mask in (
                (Layer.REPORTED, state.reported),
                (Layer.OFF_PLAN, state.off_plan),
                (Layer.DISCOVERED, state.discovered),
            ):
                view.add_to_layer(layer, xy[mask[ys, xs]])
        if planned is not None:
            view.set_planned(planned)
        if state.robot is not None:
            view.set_robot(state.robot, state.heading)
            if self.follow:
                view.scroll_to_cell(state.robot, jump=True)

    @on(_StatusArrived)
    def _take_status(self, message: _StatusArrived) -> None:
        status = message.status
        self.status = status
        label = self.query_one("#monitor-link", Static)
        # Text, not markup: a message may quote a device ("[/b]"); a fixed height: no relayout.
        label.update(Text(visible(status.message)), layout=False)
        label.set_class(status.state is LinkState.CONNECTED, "-connected")
        label.set_class(status.state in (LinkState.RETRYING, LinkState.DISCONNECTED), "-trouble")
        label.set_class(status.state is LinkState.FAILED, "-failed")
        if status.state in (LinkState.FAILED, LinkState.ENDED):
            self.say(status.message, error=status.state is LinkState.FAILED)
        self.refresh_bindings()
        self.post_message(LinkChanged(self, status))

    def hint(self) -> str:
        """What the status line says in Monitor mode: what the keys do in the link's state."""
        if self.fleet_links is not None:
            return self.fleet_hint()
        state = self.status.state if self.link is not None and self.status else None
        return mode_hint(state, self.activity)

    def _show_stats(self) -> None:
        state, run = self.state, self.run
        if state is None or run is None or self.fleet_links is not None:
            self.show_fleet_stats()
            return
        # Numbers read while the applying thread changes the state could show half
        # a batch (an obstacle found, its replan not yet): the batch's drawing shows them.
        with run.unless_applying() as free:
            if not free:
                return
            now = self.link.now() if self.link is not None else state.last_t or 0.0
            rows = stats_rows(state, now, run.feeder.status, self.activity)
        if self.dropped:
            rows.append(("dropped", f"{self.dropped:,} lines"))
        # A fixed height, so refreshing the numbers never relayouts the screen.
        self.query_one("#monitor-stats", Static).update(rows_text(rows), layout=False)

    # -- actions -----------------------------------------------------------

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        state = self.state
        linked = self.link is not None
        if self.fleet_links is not None:  # a fleet's robots are the host's to command
            return action not in self.SINGLE_ROBOT_ACTIONS
        if action == "command":
            # Only what means something now: nothing without a link (c Connect comes
            # first then), no resume while running, nothing once stopped.
            return linked and self.activity.allows(str(parameters[0]))
        if action in ("reconnect", "disconnect"):
            return linked or None
        if action == "export":
            return state is not None and state.remaining is not None
        if action in ("keep_obstacles", "discard_obstacles"):
            return state is not None and bool(state.obstacles)
        return True

    def action_connect(self) -> None:
        def chosen(specs: list[SourceSpec] | None) -> None:
            if specs:
                self.connect_links(specs)

        self.app.push_screen(ConnectDialog(*self.dialog_fields()), chosen)

    def action_reconnect(self) -> None:
        if self.fleet_links is not None:
            self.reconnect_fleet()
        elif self.link is not None:
            if self.link.state.final and self.spec is not None:
                self.connect(self.spec)
            else:
                self.link.reconnect()

    def action_disconnect(self) -> None:
        """Close the link; during a run (in Edit mode d was harmless), after asking."""
        link = self.link
        if link is None or self.fleet_links is not None:
            self.disconnect_fleet()
            return
        state = self.state
        if state is None or state.covered == 0 or self.activity.over:
            link.disconnect()
            return

        def answered(yes: bool | None) -> None:
            if yes and self.link is link:
                link.disconnect()

        self.app.push_screen(
            ConfirmDialog(
                "Disconnect from the robot mid-run?",
                "The robot is still on its run; the coverage so far stays, r reconnects.",
                "Disconnect",
            ),
            answered,
        )

    @on(Worker.StateChanged)
    def _worker_changed(self, event: Worker.StateChanged) -> None:
        """The panel's workers never close the app: a failure becomes a message."""
        if event.state is WorkerState.ERROR:
            self.say(f"{event.worker.name or 'Monitor'} failed: {event.worker.error}", error=True)

    def action_command(self, command: str) -> None:
        if self.link is None or not self.link.send(command):
            self.say(f"{command} not sent: the robot is not connected", error=True)
            return
        self.activity = self.activity.sent(command)
        self.say(f"{SENT[command]}; {self.activity.keys()}")
        self.refresh_bindings()
        self._show_stats()

    def action_follow(self) -> None:
        self.follow = not self.follow
        if self.follow and self.state is not None and self.state.robot is not None:
            self.view.scroll_to_cell(self.state.robot, jump=True)
        self.say("Following the robot" if self.follow else "Not following the robot")

    def action_toggle_log(self) -> None:
        log = self.query_one("#monitor-log", Log)
        log.display = not log.display

    def action_zoom(self, direction: int) -> None:
        (self.view.zoom_in if direction > 0 else self.view.zoom_out)()

    def action_new_run(self) -> None:
        if self._given is not None:
            self.start_run(*self._given)
        else:
            self.post_message(RunWanted())
        self.say("New run: the map planned anew, nothing reported yet")

    def action_keep_obstacles(self) -> None:
        cells = self._change_obstacles("k", CoverageState.keep_obstacles)
        if cells is not None:
            self.view.refresh_cells(cells)
            self.post_message(KeepObstacles(cells))

    def action_discard_obstacles(self) -> None:
        """Forget the found obstacles, after asking (in Edit mode x was harmless)."""
        state = self.state
        if state is None or not state.obstacles:
            return

        def answered(yes: bool | None) -> None:
            if yes and self.state is state:
                cells = self._change_obstacles("x", CoverageState.discard_obstacles)
                if cells is not None:
                    self.say(f"{len(cells)} discovered obstacles thrown away; the map is unchanged")

        self.app.push_screen(
            ConfirmDialog(
                f"Throw away the {len(state.obstacles)} discovered obstacles?",
                "The run forgets them (k would have kept them in the map).",
                "Throw away",
            ),
            answered,
        )

    def _change_obstacles(
        self, key: str, change: Callable[[CoverageState], list[Cell]]
    ) -> list[Cell] | None:
        """Keep or drop the found obstacles, unless a batch is being applied; the cells changed."""
        state, run = self.state, self.run
        if state is None or run is None or not state.obstacles:
            return None
        with run.unless_applying() as free:
            if not free:
                self.say(f"Still applying the robot's lines: press {key} again soon", error=True)
                return None
            cells = change(state)
        self.view.set_layer(Layer.DISCOVERED, state.discovered)
        self.refresh_bindings()
        return cells

    def action_export(self) -> None:
        state = self.state
        if state is not None and state.remaining is not None:
            self.post_message(ExportRest(state.remaining, state.map_with_obstacles()))
