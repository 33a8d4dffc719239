"""An SVG snapshot of Monitor mode part-way through a run (regenerate with --snapshot-update)."""

from __future__ import annotations

from pathlib import Path

from textual.pilot import Pilot

from ccpp_tui.maps.document import MapDocument
from ccpp_tui.robot.fleet_links import FleetRequest
from ccpp_tui.robot.protocol import FeedLine, parse_line
from ccpp_tui.robot.sim.follower import SimulatedRobot
from ccpp_tui.ui.app import CcppApp
from tests.helpers import MAPS_DIR
from tests.ui.helpers import drawn, until

#: the size the app's own snapshots use
TERMINAL = (120, 36)


def test_monitor_mode_after_an_obstacle_on_the_room(snap_compare) -> None:  # type: ignore[no-untyped-def]
    document = MapDocument.open(MAPS_DIR / "room.txt")
    app = CcppApp(document, mode="monitor")
    panel = app.map_screen.monitor_panel

    async def half_a_run(pilot: Pilot) -> None:
        await until(pilot, lambda: panel.state is not None)  # planned in the background
        assert panel.state is not None
        robot = SimulatedRobot(
            panel.state.grid, panel.state.plan.start, hidden=frozenset({(20, 10)})
        )
        lines = [message.line for message in robot.messages()][:400]
        lines[50] = "POS,3"  # a garbled line
        lines[51] = "battery 7.4 V"  # the robot's own chatter
        size = panel.state.grid.size
        # Fixed times, and no link: the numbers shown are the same every run.
        batch = [FeedLine(i * 0.05, line, parse_line(line, size)) for i, line in enumerate(lines)]
        panel._deliver(batch)
        await until(pilot, lambda: drawn(panel, lambda state: state.lines == len(lines)))
        await until(pilot, lambda: not panel._applying)
        # The numbers refresh on a timer; draw them now, so a slow machine's
        # snapshot never catches the previous refresh.
        panel._show_stats()
        await pilot.pause()

    assert snap_compare(app, terminal_size=TERMINAL, run_before=half_a_run)


def test_monitor_mode_after_a_recorded_three_robot_run_at_80x24(snap_compare) -> None:  # type: ignore[no-untyped-def]
    """The docs' fleet run replayed to its end: robot 2 failed, its ground finished by 1 and 3."""
    document = MapDocument.open(MAPS_DIR / "room.txt")
    recording = Path(__file__).parents[2] / "docs" / "recordings" / "fleet-room.jsonl"
    request = FleetRequest(replay=str(recording), replay_speed=1000)
    app = CcppApp(document, mode="monitor", fleet=request)
    panel = app.map_screen.monitor_panel

    async def replayed(pilot: Pilot) -> None:
        def over() -> bool:
            links, shot = panel.fleet_links, panel.fleet_shot
            return links is not None and links.over and not links.running and shot is not None

        await until(pilot, over)
        stepping = [worker for worker in app.workers if worker.group == "fleet-step"]
        await until(pilot, lambda: all(worker.is_finished for worker in stepping))
        await pilot.press("L")  # the log's last lines come in the order the steps took them
        panel._show_stats()
        await pilot.pause()

    assert snap_compare(app, terminal_size=(80, 24), run_before=replayed)
