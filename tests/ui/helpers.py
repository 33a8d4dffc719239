"""Helpers for the app's Pilot tests: open the app on a map, read what it shows."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from textual import on
from textual.app import App, ComposeResult
from textual.message import Message
from textual.notifications import Notification, SeverityLevel
from textual.pilot import Pilot
from textual.widgets import Static

from ccpp_tui.maps.document import MapDocument
from ccpp_tui.maps.grid import Grid
from ccpp_tui.robot.coverage import CoverageState
from ccpp_tui.ui.app import CcppApp, MapScreen
from ccpp_tui.ui.drawing.trail import Trail
from ccpp_tui.ui.modes.monitor import MonitorPanel
from ccpp_tui.ui.planning import PlanSession
from ccpp_tui.ui.widgets.map_view import MapView
from ccpp_tui.ui.widgets.status import StatusBar

#: the terminal size of every app test
SIZE = (120, 40)


def app_on(source: Grid | Path | str, path: Path | None = None) -> CcppApp:
    """The app on a map file, or on a grid (saved to ``path`` if given)."""
    if isinstance(source, Grid):
        return CcppApp(MapDocument(source, path))
    return CcppApp(MapDocument.open(source))


def screen_of(pilot: Pilot) -> MapScreen:
    app = pilot.app
    assert isinstance(app, CcppApp)
    return app.map_screen


def view_of(pilot: Pilot) -> MapView:
    return screen_of(pilot).query_one("#map", MapView)


def status_text(pilot: Pilot) -> str:
    bar = screen_of(pilot).query_one("#status", StatusBar)
    return str(bar.query_one("#status-message").render())


async def enter_plan_mode(pilot: Pilot) -> tuple[MapScreen, PlanSession]:
    """F3, then wait for the planning thread and its message; the screen and its session."""
    await pilot.press("f3")
    await settle(pilot)
    screen = screen_of(pilot)
    assert screen.session is not None
    return screen, screen.session


def shown_costs(view: MapView, grid: Grid) -> dict[tuple[int, int], str]:
    """The C-cost the view shows for every cell (cost zoom: 3 characters, the middle one)."""
    shown = {}
    for y in range(grid.height):
        text = view.row_text(y)
        for x in range(grid.width):
            shown[(x, y)] = text[3 * x + 1]
    return shown


def panel_text(panel: Static) -> str:
    """The plain text a panel shows."""
    console = Console(width=80, record=True, file=open("/dev/null", "w"))  # noqa: SIM115
    console.print(panel.content)
    return console.export_text()


def told(app: App[Any]) -> list[Notification]:
    """Every notification ``app`` shows from now on, kept past its timeout.

    The app's own list drops a notification once its timeout has run out,
    which on a loaded machine can happen before a test gets to look.
    """
    shown: list[Notification] = []
    show = app.notify

    def recording(
        message: str,
        *,
        title: str = "",
        severity: SeverityLevel = "information",
        timeout: float | None = None,
        markup: bool = True,
    ) -> None:
        shown.append(Notification(message, title, severity, timeout or 0.0, markup=markup))
        show(message, title=title, severity=severity, timeout=timeout, markup=markup)

    app.notify = recording  # type: ignore[method-assign]
    return shown


async def settle(pilot: Pilot) -> None:
    """Let dialogs' callbacks run, then wait for the planning thread and its message."""
    await pilot.pause()
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()


async def until(pilot: Pilot, condition: Callable[[], bool], seconds: float = 180.0) -> None:
    """Let the app run until ``condition()`` holds (each pause is one turn of its loop).

    ``seconds`` only bounds a test that would otherwise hang: it is generous,
    since a loaded machine can take many seconds to start a robot's process.
    """
    deadline = time.monotonic() + seconds
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError("the app never got there")
        await pilot.pause(0.01)


def drawn(panel: MonitorPanel, check: Callable[[CoverageState], bool]) -> bool:
    """``check`` holds for the panel's run, and the panel has drawn every line counted so far.

    The applying thread changes the state before the panel draws the batch
    (the map, the log, the status line), so a test that waits on the state
    alone can look at the screen a batch too early.
    """
    state = panel.state
    return state is not None and panel.drawn_lines == state.lines and check(state)


def same_trail(a: Trail, b: Trail) -> bool:
    """The same arrows, visits and marks, and the same path and undo records (so every pop too)."""
    moves = max(len(a) - 1, 0)
    return (
        len(a) == len(b)
        and np.array_equal(a.exits, b.exits)
        and np.array_equal(a.visits, b.visits)
        and np.array_equal(a.backtrack, b.backtrack)
        and np.array_equal(a._cells[: len(a)], b._cells[: len(b)])
        and np.array_equal(a._undo[:moves], b._undo[:moves])
    )


class MapApp(App[None]):
    """A tiny host for one map view filling the screen."""

    CSS = "MapView { width: 1fr; height: 1fr; }"

    def __init__(self, grid: Grid) -> None:
        super().__init__()
        self.grid = grid
        self.received: list[Message] = []

    def compose(self) -> ComposeResult:
        yield MapView(self.grid)

    @on(MapView.CursorMoved)
    @on(MapView.CellClicked)
    @on(MapView.CellDragged)
    @on(MapView.DragEnded)
    def record(self, message: Message) -> None:
        self.received.append(message)


def screen_lines(view: MapView) -> list[str]:
    """The text of every line the view shows now."""
    return [view.render_line(y).text for y in range(view.size.height)]


MONITOR_SIZE = (150, 45)


class Host(App[None]):
    """The panel alone, with its map and plan given."""

    def __init__(self, panel: MonitorPanel) -> None:
        super().__init__()
        self.panel = panel

    def compose(self) -> ComposeResult:
        yield self.panel
