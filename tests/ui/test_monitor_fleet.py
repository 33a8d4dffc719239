"""Monitor mode with a fleet: three ``simulate --stream`` robots on ptys, one killed mid-run.

The app drives the headless monitor's fleet run (:class:`FleetLinks`); the
tests wait on the app's state (the snapshot the panel drew), never on sleeps.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from textual.widgets import Input, Static, TextArea

from ccpp_tui.maps.document import MapDocument
from ccpp_tui.robot.fleet_links import FleetRequest
from ccpp_tui.robot.link import LinkOptions
from ccpp_tui.robot.sources import ExecSpec, SerialSpec
from ccpp_tui.ui.app import CcppApp
from ccpp_tui.ui.modes.monitor import MonitorPanel
from ccpp_tui.ui.screens.connect import ConnectDialog, _spec
from ccpp_tui.ui.widgets.map_view import Layer
from tests.helpers import MAPS_DIR
from tests.robot.helpers import Simulator
from tests.ui.helpers import panel_text, until

ROOM = MAPS_DIR / "room.txt"
HIDDEN = ("--obstacle", "5,3", "--obstacle", "10,6")
#: moves a second each simulated robot drives: the room takes some 6 s
RATE = "40"
SIZE = (80, 24)


@pytest.fixture
def simulators() -> Iterator[list[Simulator]]:
    sims = [Simulator("--stream", "--rate", RATE, *HIDDEN) for _ in range(3)]
    yield sims
    for sim in sims:
        sim.kill()


def covered(panel: MonitorPanel) -> int:
    shot = panel.fleet_shot
    return 0 if shot is None else int(shot.summary["covered"])


def states(panel: MonitorPanel) -> list[str]:
    shot = panel.fleet_shot
    return [] if shot is None else [robot["state"] for robot in shot.summary["robots"]]


async def test_three_robots_one_killed_mid_run_its_cells_handed_over_and_shown(
    simulators: list[Simulator],
) -> None:
    request = FleetRequest(tuple(LinkOptions(SerialSpec(sim.port)) for sim in simulators))
    app = CcppApp(MapDocument.open(ROOM), mode="monitor", fleet=request)
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=SIZE) as pilot:
        await until(pilot, lambda: panel.fleet_shot is not None)
        shot = panel.fleet_shot
        assert shot is not None
        reach = int(shot.summary["reachable"])
        await until(pilot, lambda: covered(panel) >= reach // 3)
        simulators[1].process.kill()  # SIGKILL: robot 2 is gone, mid-route
        # Done (robot 2's last cells were kept clear for --robot-timeout), and
        # each robot still there has said DONE for the route it got.
        await until(
            pilot,
            lambda: (
                states(panel) == ["done", "handed over", "done"]
                and panel.fleet_shot is not None
                and panel.fleet_shot.summary["done"]
            ),
        )
        shot = panel.fleet_shot
        assert shot is not None
        summary = shot.summary
        assert summary["covered"] == summary["reachable"] and summary["hand_overs"] == 1
        # Every covered cell is its robot's on the map: robot 2's kept, the rest the others'.
        view = panel.view
        owners = view._overlays.owners
        assert owners is not None
        for each in summary["robots"]:
            assert np.count_nonzero(owners == each["robot"]) == each["covered"]
        assert np.count_nonzero(view.layer_cells(Layer.COVERED)) == summary["covered"]
        # The shared obstacles are drawn as found.
        found = {tuple(item["cell"]) for item in summary["obstacles"]}
        assert found == {(5, 3), (10, 6)}
        discovered = view.layer_cells(Layer.DISCOVERED)
        assert {(x, y) for y, x in zip(*np.nonzero(discovered), strict=True)} == found
        # A row a robot, with its state, covered count and steps.
        rows = panel_text(app.query_one("#monitor-stats", Static))
        for each in summary["robots"]:
            assert f"{each['state']:<12}{each['covered']:>5,}{each['steps']:>6,}" in rows, rows
        assert "hand-overs 1\n" in rows


async def test_the_connect_dialog_takes_a_robot_a_line(simulators: list[Simulator]) -> None:
    app = CcppApp(MapDocument.open(ROOM), mode="monitor")
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=SIZE) as pilot:
        await until(pilot, lambda: panel.state is not None)
        panel.focus()
        await pilot.press("c")
        await until(pilot, lambda: isinstance(app.screen, ConnectDialog))
        dialog = app.screen
        dialog.query_one("#url", Input).value = simulators[0].port
        more = dialog.query_one("#more", TextArea)
        more.text = f"{simulators[1].port}\n$ \n"
        url = dialog.query_one("#url", Input)
        url.focus()
        await pilot.press("enter")
        error = panel_text(dialog.query_one(".dialog-error", Static))
        assert "Robot 3: $ is followed by a shell command" in error
        more.text = f"{simulators[1].port}\n\n{simulators[2].port}\n"
        url.focus()
        await pilot.press("enter")
        await until(pilot, lambda: panel.fleet_links is not None)
        links = panel.fleet_links
        assert links is not None
        assert [options.spec for options in links.options] == [
            SerialSpec(sim.port) for sim in simulators
        ]
        await until(pilot, lambda: covered(panel) > 10)
        # Connecting one robot again leaves the fleet: one robot's run, as before fleets.
        await pilot.press("c")
        await until(pilot, lambda: isinstance(app.screen, ConnectDialog))
        assert app.screen.query_one("#more", TextArea).text.split() == [
            simulators[1].port,
            simulators[2].port,
        ]
        app.screen.query_one("#more", TextArea).text = ""
        app.screen.query_one("#url", Input).focus()
        await pilot.press("enter")
        await until(pilot, lambda: panel.fleet_links is None and panel.link is not None)
        assert panel.spec == SerialSpec(simulators[0].port)


def test_a_command_line_of_the_dialog_is_a_shell_command() -> None:
    assert _spec("$ ccpp-tui simulate room.txt --stdout", 9600, 2) == ExecSpec(
        "ccpp-tui simulate room.txt --stdout"
    )
    with pytest.raises(ValueError, match="Robot 2: a 'ftp' URL"):
        _spec("ftp://x", 9600, 2)


async def test_the_app_started_on_several_ports_watches_the_fleet(
    simulators: list[Simulator],
) -> None:
    from ccpp_tui.cli import build_app_parser
    from ccpp_tui.commands.app import fleet_request
    from ccpp_tui.commands.launch import app_from

    ports = [arg for sim in simulators for arg in ("--port", sim.port)]
    args = build_app_parser().parse_args([str(ROOM), *ports])
    app = app_from(args, fleet_request(args))
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=SIZE) as pilot:
        await until(pilot, lambda: covered(panel) > 10)
        assert app.map_screen.mode == "monitor"
        links = panel.fleet_links
        assert links is not None
        assert [options.spec for options in links.options] == [
            SerialSpec(sim.port) for sim in simulators
        ]
        assert "3 robots: 3 connected" in panel_text(app.query_one("#monitor-link", Static))
        assert "watching 3 robots" in panel.hint()


async def test_the_app_replays_the_docs_recorded_fleet_run_to_its_summary() -> None:
    from ccpp_tui.cli import build_app_parser
    from ccpp_tui.commands.app import fleet_request
    from ccpp_tui.commands.launch import app_from

    recorded = Path(__file__).parents[2] / "docs" / "recordings" / "fleet-room.jsonl"
    expected = json.loads(recorded.with_suffix(".json").read_text(encoding="utf-8"))
    options = ["--replay", str(recorded), "--replay-speed", "1000"]
    args = build_app_parser().parse_args([str(ROOM), *options])
    app = app_from(args, fleet_request(args))
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=SIZE) as pilot:

        def over() -> bool:
            links = panel.fleet_links
            return links is not None and links.over and not links.running

        await until(pilot, over)
        links = panel.fleet_links
        assert links is not None
        assert links.fleet.summary() == expected
        assert "replay of fleet-room.jsonl" in panel_text(app.query_one("#monitor-link", Static))
