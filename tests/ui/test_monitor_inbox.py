"""The Monitor panel's inbox is bounded: a flood waits in the pipe, not in memory, no line lost."""

from __future__ import annotations

import sys
import threading

from textual.widgets import Log, Static

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import Plan
from ccpp_tui.robot.protocol import FeedLine
from ccpp_tui.robot.run import LineInbox
from ccpp_tui.robot.sources import ExecSpec
from ccpp_tui.ui.modes import monitor
from ccpp_tui.ui.modes.monitor import MonitorPanel
from tests.ui.helpers import MONITOR_SIZE, Host, drawn, until

FLOOD = 60_000
BOUND = 2_000


class Watched:
    """Wraps the panel's delivery: the most lines ever waiting, and the calls inside it now."""

    def __init__(self, panel: MonitorPanel) -> None:
        self.panel = panel
        self.peak = 0
        self.biggest_batch = 0
        self.inside = 0
        self._deliver = panel._deliver
        self._lock = threading.Lock()
        panel._deliver = self.deliver  # type: ignore[method-assign]

    def deliver(self, batch: list[FeedLine]) -> None:
        with self._lock:
            self.inside += 1
            self.biggest_batch = max(self.biggest_batch, len(batch))
        self._deliver(batch)
        waiting = self.panel.inbox.waiting_lines
        with self._lock:
            self.inside -= 1
            self.peak = max(self.peak, waiting)


async def test_a_flood_waits_for_room_and_every_line_is_applied(
    fig11: tuple[Grid, Plan],
) -> None:
    grid, plan = fig11
    x, y = plan.start
    command = f"{sys.executable} -c \"print('READY'); print('POS,{x},{y}\\n' * {FLOOD}, end='')\""
    panel = MonitorPanel(grid=grid, plan=plan)
    panel.inbox = LineInbox(BOUND, arrived=panel._lines_arrived)
    async with Host(panel).run_test(size=MONITOR_SIZE) as pilot:
        watched = Watched(panel)
        assert panel.run is not None
        lock = panel.run.lock
        # Applying stalls (as while an OBS line replans a big map) until the test lets go.
        lock.acquire()
        try:
            panel.connect(ExecSpec(command))
            # The inbox fills up, then the link waits inside the delivery for room.
            bound = BOUND + watched.biggest_batch
            await until(pilot, lambda: watched.peak >= BOUND // 2 and watched.inside > 0)
            await until(
                pilot, lambda: watched.peak > bound or panel.inbox.waiting_lines >= BOUND // 2
            )
            assert watched.peak <= BOUND + watched.biggest_batch
        finally:
            lock.release()
        await until(pilot, lambda: drawn(panel, lambda state: state.lines == FLOOD + 1))
        assert watched.peak <= BOUND + watched.biggest_batch
        assert panel.dropped == 0
        await until(pilot, lambda: not panel._applying)
        await pilot.pause()
        log = panel.query_one("#monitor-log", Log)
        assert len(log.lines) <= monitor.LOG_LINES + 50


async def test_lines_no_run_can_take_are_dropped_counted_and_shown(
    fig11: tuple[Grid, Plan],
) -> None:
    grid, plan = fig11
    panel = MonitorPanel(grid=grid, plan=plan)
    async with Host(panel).run_test(size=MONITOR_SIZE) as pilot:
        line = FeedLine(0.0, "POS,0,0", None)
        # A full inbox and no link to wait for: the batch is thrown away, and counted.
        panel.inbox = LineInbox(10)  # nobody told: nothing applies it meanwhile
        panel.inbox.put([line] * 10)
        panel._deliver([line] * 3)
        assert panel.dropped == 3
        panel._show_stats()
        await pilot.pause()
        stats = str(panel.query_one("#monitor-stats", Static).render())
        assert "dropped   3 lines" in stats
