"""Monitor mode in the app: the connect dialog, a live run, disconnects, obstacles, export."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from textual.widgets import Input, Log, OptionList, Static

from ccpp_tui.export import read_plan_csv
from ccpp_tui.maps.document import MapDocument
from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import Plan
from ccpp_tui.robot.link import LinkOptions, LinkState
from ccpp_tui.robot.recording import Recorder
from ccpp_tui.robot.sources import ExecSpec, ReplaySpec, SerialSpec
from ccpp_tui.ui.app import CcppApp
from ccpp_tui.ui.modes.monitor import MonitorPanel
from ccpp_tui.ui.modes.monitor_stats import DISCONNECTED_HINT
from ccpp_tui.ui.screens.confirm import ConfirmDialog
from ccpp_tui.ui.screens.connect import ConnectDialog
from ccpp_tui.ui.widgets.map_view import Layer
from tests.helpers import MAPS_DIR
from tests.robot.helpers import FakeArduino, fill_the_disk_under, plan_lines
from tests.ui.helpers import MONITOR_SIZE, Host, drawn, status_text, told, until


def simulator(map_name: str = "room.txt", *options: str) -> ExecSpec:
    return ExecSpec(
        f"{sys.executable} -m ccpp_tui simulate {MAPS_DIR / map_name} --stdout --boot 0 "
        + " ".join(options)
    )


async def wait_until(pilot, condition, seconds: float = 180.0) -> None:  # type: ignore[no-untyped-def]
    await until(pilot, condition, seconds)


async def test_connect_dialog_lists_ports_checks_input_and_connects(
    fig11: tuple[Grid, Plan],
) -> None:
    grid, plan = fig11
    panel = MonitorPanel(grid=grid, plan=plan)
    app = Host(panel)
    async with app.run_test(size=MONITOR_SIZE) as pilot:
        assert "not connected" in str(app.query_one("#monitor-link", Static).render())
        panel.focus()
        await pilot.press("c")
        await pilot.pause()
        dialog = app.screen
        assert isinstance(dialog, ConnectDialog)
        ports = dialog.query_one("#ports", OptionList)
        assert ports.option_count >= 1  # the ports, or a line saying there are none
        url = dialog.query_one("#url", Input)
        assert app.focused is url
        await pilot.press("enter")
        error = dialog.query_one(".dialog-error", Static)
        assert "Enter a device path or a URL" in str(error.render())
        url.value = "loop://"
        dialog.query_one("#baud", Input).value = "0"
        await pilot.press("enter")
        assert "baud rate" in str(error.render())
        assert app.screen is dialog
        dialog.query_one("#baud", Input).value = "9600"
        await pilot.press("enter")
        await pilot.pause()
        assert app.screen is not dialog
        await wait_until(
            pilot,
            lambda: (
                panel.link is not None
                and panel.status is not None
                and panel.status.state is LinkState.CONNECTED
            ),
        )
        assert panel.spec == SerialSpec("loop://", 9600)
        assert "connected to loop:// at 9600 baud" in str(
            app.query_one("#monitor-link", Static).render()
        )
        # loop:// hands back what is sent: PAUSE comes back as the robot's text.
        await pilot.press("p")
        # The log, not the state: the applying thread counts the echo before
        # the panel has written it to the log.
        log = app.query_one("#monitor-log", Log)
        await wait_until(pilot, lambda: any(line.endswith("  PAUSE") for line in log.lines))
        assert any("> PAUSE" in line for line in log.lines)
        assert panel.state is not None and panel.state.texts == 1


async def test_cancelling_the_dialog_changes_nothing(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    panel = MonitorPanel(grid=grid, plan=plan)
    async with Host(panel).run_test(size=MONITOR_SIZE) as pilot:
        panel.focus()
        await pilot.press("c")
        await pilot.press("escape")
        await pilot.pause()
        assert panel.link is None and panel.spec is None


async def test_live_run_in_the_app_with_an_obstacle_keep_and_export(tmp_path: Path) -> None:
    document = MapDocument.open(MAPS_DIR / "room.txt")
    app = CcppApp(
        document,
        link=LinkOptions(simulator("room.txt", "--rate 0 --obstacle 20,10")),
        mode="monitor",
    )
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=MONITOR_SIZE) as pilot:
        await wait_until(pilot, lambda: drawn(panel, lambda state: state.done))
        await wait_until(pilot, lambda: not panel._applying)
        await pilot.pause()
        assert app.map_screen.mode == "monitor"
        state = panel.state
        assert state is not None
        assert state.obstacles == [(20, 10)] and state.coverage == 1.0
        view = panel.view
        assert np.array_equal(view.layer_cells(Layer.REPORTED), state.reported)
        assert np.array_equal(view.layer_cells(Layer.DISCOVERED), state.discovered)
        assert not view.layer_cells(Layer.OFF_PLAN).any()
        assert state.remaining is not None

        # Export the replanned rest of the path, as the robot's CSV.
        target = tmp_path / "rest.csv"
        await pilot.press("e")
        await pilot.pause()
        app.screen.query_one("#path", Input).value = str(target)
        await pilot.press("enter")
        await pilot.pause()
        exported = read_plan_csv(target)
        assert [tuple(cell) for cell in exported.path] == state.remaining.path  # type: ignore[attr-defined]

        # Keep the obstacle: it joins the map being edited, as one undo step.
        assert not document.grid.blocked[10, 20]
        await pilot.press("k")
        await pilot.pause()
        assert document.grid.blocked[10, 20] and document.dirty
        assert state.obstacles == [] and not view.layer_cells(Layer.DISCOVERED).any()


async def test_discarding_obstacles_leaves_the_map_alone() -> None:
    document = MapDocument.open(MAPS_DIR / "room.txt")
    app = CcppApp(
        document,
        link=LinkOptions(simulator("room.txt", "--rate 0 --obstacle 20,10")),
        mode="monitor",
    )
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=MONITOR_SIZE) as pilot:
        await wait_until(pilot, lambda: drawn(panel, lambda state: state.done))
        await wait_until(pilot, lambda: not panel._applying)
        await pilot.press("x")  # destructive here (the eraser in Edit mode): it asks first
        await wait_until(pilot, lambda: isinstance(app.screen, ConfirmDialog))
        await pilot.press("escape")
        await wait_until(pilot, lambda: app.screen is app.map_screen)
        assert panel.state is not None and panel.state.obstacles == [(20, 10)]
        await pilot.press("x")
        await wait_until(pilot, lambda: isinstance(app.screen, ConfirmDialog))
        await pilot.press("y")
        await wait_until(pilot, lambda: panel.state is not None and not panel.state.obstacles)
        assert not panel.view.layer_cells(Layer.DISCOVERED).any()
        assert not document.grid.blocked[10, 20] and not document.dirty


async def test_unplugged_robot_shows_disconnected_keeps_state_and_continues(
    tmp_path: Path, room: tuple[Grid, Plan]
) -> None:
    grid, plan = room
    lines = plan_lines(plan)
    half = len(lines) // 2
    arduino = FakeArduino(tmp_path)
    arduino.plug()
    panel = MonitorPanel(SerialSpec(str(arduino.path)), grid=grid, plan=plan)
    async with Host(panel).run_test(size=MONITOR_SIZE) as pilot:
        arduino.send(lines[:half])
        await wait_until(pilot, lambda: drawn(panel, lambda state: state.lines == half))
        reported = panel.view.layer_cells(Layer.REPORTED).copy()
        arduino.unplug()
        await wait_until(
            pilot, lambda: panel.status is not None and panel.status.state is LinkState.RETRYING
        )
        label = str(panel.query_one("#monitor-link", Static).render())
        assert label.startswith("disconnected") and "retrying" in label
        assert np.array_equal(panel.view.layer_cells(Layer.REPORTED), reported)
        arduino.plug()
        arduino.send(lines[half:])
        await wait_until(pilot, lambda: drawn(panel, lambda state: state.done))
        assert panel.state.coverage == 1.0  # type: ignore[union-attr]
        # By hand: disconnect, then reconnect.
        panel.focus()
        await pilot.press("d")
        await wait_until(
            pilot,
            lambda: panel.status is not None and panel.status.state is LinkState.DISCONNECTED,
        )
        await pilot.press("r")
        await wait_until(
            pilot, lambda: panel.status is not None and panel.status.state is LinkState.CONNECTED
        )
    arduino.unplug()


async def test_starting_on_a_port_opens_monitor_mode_and_stays(fig11: tuple[Grid, Plan]) -> None:
    from ccpp_tui.cli import build_app_parser
    from ccpp_tui.commands.launch import app_from

    args = build_app_parser().parse_args([str(MAPS_DIR / "paper-fig11.txt"), "--port", "loop://"])
    app = app_from(args)
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=MONITOR_SIZE) as pilot:
        await pilot.pause()
        assert app.map_screen.mode == "monitor"
        assert app.focused is panel
        await wait_until(
            pilot, lambda: panel.status is not None and panel.status.state is LinkState.CONNECTED
        )


async def test_the_status_line_says_what_the_keys_do_once_the_link_connects() -> None:
    document = MapDocument.open(MAPS_DIR / "room.txt")
    app = CcppApp(document, link=LinkOptions(SerialSpec("loop://", 9600)), mode="monitor")
    panel = app.map_screen.monitor_panel

    def link_is(state: LinkState) -> bool:
        return panel.status is not None and panel.status.state is state

    async with app.run_test(size=(80, 24)) as pilot:
        await wait_until(pilot, lambda: link_is(LinkState.CONNECTED))
        await pilot.pause()
        # "c connects to the robot" was the prompt; connecting ended it.
        connected = "Monitor mode: connected, robot waiting; p pauses, S stops, d disconnects"
        assert status_text(pilot) == connected
        await pilot.press("d")
        await wait_until(pilot, lambda: link_is(LinkState.DISCONNECTED))
        await pilot.pause()
        assert status_text(pilot) == DISCONNECTED_HINT
        await pilot.press("r")
        await wait_until(pilot, lambda: link_is(LinkState.CONNECTED))
        await pilot.pause()
        assert status_text(pilot) == connected
        # Back in Monitor mode from another mode, the hint is the connected one too.
        await pilot.press("f2")
        await pilot.pause()
        assert status_text(pilot).startswith("Edit mode")
        await pilot.press("f4")
        await pilot.pause()
        assert status_text(pilot) == connected


@pytest.mark.parametrize("keys", [["p"], ["S"]])
async def test_commands_need_a_link(fig11: tuple[Grid, Plan], keys: list[str]) -> None:
    grid, plan = fig11
    panel = MonitorPanel(grid=grid, plan=plan)
    async with Host(panel).run_test(size=MONITOR_SIZE) as pilot:
        panel.focus()
        await pilot.press(*keys)
        await pilot.pause()
        assert panel.check_action("command", ("PAUSE",)) is False  # not offered without a link


async def test_monitor_command_with_a_start_watches_that_plan() -> None:
    from ccpp_tui.cli import build_command_parser
    from ccpp_tui.commands.launch import app_from

    parser, _ = build_command_parser("monitor")
    args = parser.parse_args([str(MAPS_DIR / "room.txt"), "--port", "loop://", "--start", "5,3"])
    app = app_from(args)
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=MONITOR_SIZE) as pilot:
        await wait_until(pilot, lambda: panel.state is not None)  # planned in the background
        assert panel.state is not None and panel.state.plan.start == (5, 3)
        assert panel.state.plan.path[0] == (5, 3)


async def test_monitor_mode_drives_a_version_2_robot_around_unknown_obstacles() -> None:
    document = MapDocument.open(MAPS_DIR / "room.txt")
    robot = simulator(
        "room.txt",
        "--stream --rate 0 --obstacle 5,3 --obstacle 10,6 --corrupt 0.05 --drop 0.05 --seed 3",
    )
    app = CcppApp(document, link=LinkOptions(robot), mode="monitor")
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=MONITOR_SIZE) as pilot:
        await wait_until(pilot, lambda: drawn(panel, lambda state: state.done))
        state, feeder = panel.state, panel.feeder
        assert state is not None and feeder is not None
        assert state.obstacles == [(5, 3), (10, 6)] and state.coverage == 1.0
        status = feeder.status
        assert status.version == 2 and status.replans == 2 and status.corrupt > 0
        assert state.corrupt == status.corrupt
        view = panel.view
        assert np.array_equal(view.layer_cells(Layer.REPORTED), state.reported)
        assert np.array_equal(view.layer_cells(Layer.DISCOVERED), state.discovered)

        # The side panel's numbers refresh a few times a second: wait for the final ones.
        def stats() -> str:
            return str(panel.query_one("#monitor-stats", Static).render())

        await wait_until(pilot, lambda: f"{status.corrupt} corrupt, {status.lost} lost" in stats())
        assert "0 moves held, acked" in stats()
        log = "\n".join(panel.query_one("#monitor-log", Log).lines)
        assert "$DONE," in log


async def test_monitor_mode_says_how_many_cells_the_obstacles_found_cut_off(
    tmp_path: Path,
) -> None:
    # Two rooms and a door, which is shut: the run ends done with the far room cut off.
    two_rooms = tmp_path / "two-rooms.txt"
    two_rooms.write_text(
        "############\n#.....#....#\n#.....#....#\n#.....#....#\n#S.........#\n############\n"
    )
    robot = ExecSpec(
        f"{sys.executable} -m ccpp_tui simulate {two_rooms} --stdout --boot 0 --stream --rate 0"
        " --obstacle 6,1"
    )
    app = CcppApp(MapDocument.open(two_rooms), link=LinkOptions(robot), mode="monitor")
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=MONITOR_SIZE) as pilot:
        await wait_until(pilot, lambda: drawn(panel, lambda state: state.done))
        await wait_until(pilot, lambda: "cut off by the obstacles found" in status_text(pilot))
        assert status_text(pilot).endswith("; 16 cut off by the obstacles found")
        stats = str(panel.query_one("#monitor-stats", Static).render())
        assert "cut off   16 cells" in stats


async def test_monitor_mode_says_a_stuck_bumper_is_a_sensor_fault() -> None:
    robot = simulator("room.txt", "--stream --rate 0 --stuck-at 30")
    app = CcppApp(MapDocument.open(MAPS_DIR / "room.txt"), link=LinkOptions(robot), mode="monitor")
    shown = told(app)
    panel = app.map_screen.monitor_panel

    def faults() -> int:
        return panel.feeder.status.sensor_faults if panel.feeder is not None else 0

    async with app.run_test(size=MONITOR_SIZE) as pilot:
        await wait_until(pilot, lambda: faults() == 1 and "sensor fault" in status_text(pilot))
        assert status_text(pilot).startswith("sensor fault: obstacles reported on every side of")
        assert any("sensor fault" in str(n.message) for n in shown)
        await wait_until(pilot, lambda: "1 sensor" in panel_stats(panel))
        state = panel.state
        assert state is not None and not state.done and state.cut_off == 0


def panel_stats(panel: MonitorPanel) -> str:
    return str(panel.query_one("#monitor-stats", Static).render())


# -- the link against hostile input and changes under it --------------------------------


async def test_the_connect_dialog_takes_only_the_documented_url_kinds(
    tmp_path: Path, fig11: tuple[Grid, Plan]
) -> None:
    grid, plan = fig11
    panel = MonitorPanel(grid=grid, plan=plan)
    app = Host(panel)
    spied = tmp_path / "spied"
    async with app.run_test(size=MONITOR_SIZE) as pilot:
        panel.focus()
        await pilot.press("c")
        await pilot.pause()
        dialog = app.screen
        assert isinstance(dialog, ConnectDialog)
        dialog.query_one("#url", Input).value = f"spy://loop://?file={spied}"
        await pilot.press("enter")
        await pilot.pause()
        assert app.screen is dialog and panel.link is None
        error = str(dialog.query_one(".dialog-error", Static).render())
        assert "expected a device path, loop://" in error
    assert not spied.exists()


async def test_escape_sequences_and_markup_from_the_robot_are_shown_as_text(
    tmp_path: Path, fig11: tuple[Grid, Plan]
) -> None:
    grid, plan = fig11
    arduino = FakeArduino(tmp_path)
    arduino.plug()
    hostile = ["READY", "\x1b]2;owned\x07", "\x1b]52;c;aGk=\x07", "\x9b2J[/bold] [link=x]", "DONE"]
    panel = MonitorPanel(SerialSpec(str(arduino.path)), grid=grid, plan=plan)
    async with Host(panel).run_test(size=MONITOR_SIZE) as pilot:
        arduino.send(hostile)
        await wait_until(pilot, lambda: drawn(panel, lambda state: state.done))
        await wait_until(pilot, lambda: not panel._applying)
        await pilot.pause()
        log = "\n".join(panel.query_one("#monitor-log", Log).lines)
        assert "\\x1b]2;owned\\x07" in log and "\\x9b2J[/bold] [link=x]" in log
        assert not any(char in log for char in "\x1b\x07\x9b")
    arduino.unplug()
    # A status quoting a recording: shown as text, not read as markup.
    recording = tmp_path / "bad.jsonl"
    # JSON holds a raw C1 control (the 8-bit CSI) in a string; the error quotes it.
    recording.write_text('{"t": 0, "line": "READY"}\n{"t": "[/bold] \x9b2J", "line": "x"}\n')
    panel = MonitorPanel(ReplaySpec(str(recording)), grid=grid, plan=plan)
    async with Host(panel).run_test(size=MONITOR_SIZE) as pilot:
        await wait_until(
            pilot, lambda: panel.status is not None and panel.status.state is LinkState.FAILED
        )
        await pilot.pause()
        label = str(panel.query_one("#monitor-link", Static).render())
        assert "[/bold] \\x9b2J" in label and "\x9b" not in label


async def test_a_new_run_on_a_resized_map_and_the_running_link_agree(tmp_path: Path) -> None:
    arduino = FakeArduino(tmp_path)
    arduino.plug()
    document = MapDocument.open(MAPS_DIR / "room.txt")  # 40x20
    app = CcppApp(document, link=LinkOptions(SerialSpec(str(arduino.path))), mode="monitor")
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=MONITOR_SIZE) as pilot:
        await wait_until(
            pilot, lambda: panel.status is not None and panel.status.state is LinkState.CONNECTED
        )
        arduino.send(["READY", "POS,1,1"])
        await wait_until(pilot, lambda: drawn(panel, lambda state: state.lines == 2))
        # Shrink the map in Edit mode, while the robot stays connected.
        await pilot.press("f2")
        await pilot.press("ctrl+r")
        await pilot.pause()
        app.screen.query_one("#width", Input).value = "10"
        app.screen.query_one("#height", Input).value = "8"
        await pilot.press("enter")
        await pilot.pause()
        assert document.grid.size == (10, 8)
        await pilot.press("f4")
        panel.focus()
        await pilot.press("n")
        await pilot.pause()
        assert panel.state is not None and panel.state.grid.size == (10, 8)
        # Inside the old map, outside the new one: malformed, not a crash.
        arduino.send(["POS,30,15", "POS,2,1"])
        await wait_until(pilot, lambda: drawn(panel, lambda state: state.lines == 2))
        await wait_until(pilot, lambda: not panel._applying)
        await pilot.pause()
        assert panel.state.malformed == 1 and panel.state.positions == 1
        assert panel.link is not None and panel.link.size == (10, 8)
        log = panel.query_one("#monitor-log", Log).lines
        assert any(
            "POS,30,15    <- malformed: (30, 15) is outside the 10x8 map" in line for line in log
        )
    assert app.return_code is None
    arduino.unplug()


async def test_a_full_disk_stops_the_recording_not_the_app(
    tmp_path: Path, room: tuple[Grid, Plan]
) -> None:
    grid, plan = room
    lines = plan_lines(plan)
    half = len(lines) // 2
    arduino = FakeArduino(tmp_path)
    arduino.plug()
    recorder = Recorder(tmp_path / "run.jsonl", "test")
    fill_the_disk_under(recorder)
    panel = MonitorPanel(SerialSpec(str(arduino.path)), grid=grid, plan=plan, recorder=recorder)
    app = Host(panel)
    shown = told(app)
    async with app.run_test(size=MONITOR_SIZE) as pilot:
        arduino.send(lines[:half])
        await wait_until(pilot, lambda: drawn(panel, lambda state: state.lines == half))
        arduino.send(lines[half:])
        await wait_until(pilot, lambda: drawn(panel, lambda state: state.done))
        await wait_until(pilot, lambda: not panel._applying)
        await pilot.pause()
        assert panel.state is not None and panel.state.coverage == 1.0
        assert panel.status is not None and panel.status.state is LinkState.CONNECTED
        warnings = [n.message for n in shown if n.severity == "warning"]
        assert len(warnings) == 1 and "no space left on device; the run goes on" in warnings[0]
    assert app.return_code is None
    arduino.unplug()
