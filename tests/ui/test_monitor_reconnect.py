"""Reconnecting after a source ended by itself: a replay's end, a command's exit.

(After an unplug and after ``d``: ``test_monitor_ui.py``.)

A source that ended by itself used to leave nothing to wait for, and the wait
for the old link's thread then waited for every worker of the app, itself
included: ``DeadlockError`` closed the app on ``r`` or on ``c`` then enter.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from textual.widgets import Input

from ccpp_tui.maps.document import MapDocument
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.robot.link import LinkOptions, LinkState
from ccpp_tui.robot.recording import Record, Recorder
from ccpp_tui.robot.sources import ExecSpec, ReplaySpec, SerialSpec, SourceSpec
from ccpp_tui.ui.app import CcppApp
from ccpp_tui.ui.modes.monitor import MonitorPanel
from ccpp_tui.ui.screens.connect import ConnectDialog
from tests.helpers import MAPS_DIR
from tests.robot.helpers import plan_lines
from tests.ui.helpers import drawn, until

SIZE = (120, 40)
FIG11 = MAPS_DIR / "paper-fig11.txt"


def replay_of_fig11(folder: Path) -> ReplaySpec:
    document = MapDocument.open(FIG11)
    plan = plan_coverage(document.grid, document.grid.effective_start or (0, 0))
    recorder = Recorder(folder / "run.jsonl", "test")
    recorder.write([Record(0.001 * i, line) for i, line in enumerate(plan_lines(plan))])
    recorder.close()
    return ReplaySpec(str(folder / "run.jsonl"), speed=100.0)


def command_on_fig11() -> ExecSpec:
    return ExecSpec(f"{sys.executable} -m ccpp_tui simulate {FIG11} --stdout --boot 0 --rate 0")


def ended(panel: MonitorPanel) -> bool:
    return panel.status is not None and panel.status.state is LinkState.ENDED


def all_drawn(panel: MonitorPanel, lines: int) -> bool:
    """The link has ended and the panel has drawn all ``lines`` the links read.

    The ending and the last lines travel separately (the lines through the
    thread that applies them), so the ending alone does not mean the count is
    final.
    """
    return ended(panel) and drawn(panel, lambda state: state.lines == lines)


@pytest.mark.parametrize("source", ["replay", "exec"])
async def test_r_after_the_source_ended_reads_it_again(tmp_path: Path, source: str) -> None:
    spec: SourceSpec = replay_of_fig11(tmp_path) if source == "replay" else command_on_fig11()
    app = CcppApp(MapDocument.open(FIG11), link=LinkOptions(spec), mode="monitor")
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=SIZE) as pilot:
        await until(pilot, lambda: ended(panel))
        assert panel.link is not None
        first = panel.link.lines  # what the link read, final once it has ended
        assert first > 0
        await until(pilot, lambda: all_drawn(panel, first))
        for runs in (2, 3):  # after the first ending, and after the ending of a reconnection
            await pilot.press("r")
            # The same source again, from its beginning: the lines add up.
            await until(pilot, lambda: all_drawn(panel, runs * first))  # noqa: B023
        assert app.is_running and app.screen is app.map_screen


async def test_connect_dialog_after_a_command_exited_opens_the_new_link() -> None:
    app = CcppApp(MapDocument.open(FIG11), link=LinkOptions(command_on_fig11()), mode="monitor")
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=SIZE) as pilot:
        await until(pilot, lambda: ended(panel))
        await pilot.press("c")
        await until(pilot, lambda: isinstance(app.screen, ConnectDialog))
        app.screen.query_one("#url", Input).value = "loop://"
        await pilot.press("enter")
        await until(
            pilot,
            lambda: panel.status is not None and panel.status.state is LinkState.CONNECTED,
        )
        assert panel.spec == SerialSpec("loop://")
        assert app.is_running
