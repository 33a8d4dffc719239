"""The side panel follows the mode, and the status line holds no prompt of a finished action.

The rule (docs/app.md): every mode writes its messages on the status line;
a message stays until the next one, switching mode shows the new mode's hint,
and an action that ends replaces its own prompt.
"""

from __future__ import annotations

import pytest
from textual.widgets import ContentSwitcher, Input

from ccpp_tui.maps.grid import Grid
from ccpp_tui.ui import app as app_module
from ccpp_tui.ui.widgets.side_panel import PlanPanel
from tests.helpers import MAPS_DIR
from tests.ui.helpers import (
    SIZE,
    app_on,
    enter_plan_mode,
    panel_text,
    screen_of,
    settle,
    status_text,
    told,
    until,
    view_of,
)


def side_panel(pilot) -> str | None:  # type: ignore[no-untyped-def]
    return screen_of(pilot).query_one("#side-panels", ContentSwitcher).current


async def test_s_in_plan_mode_keeps_the_plan_panel() -> None:
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        view_of(pilot).cursor = (4, 4)
        await pilot.press("s")
        await settle(pilot)
        assert screen_of(pilot).mode == "plan"
        assert side_panel(pilot) == "plan-panel"
        text = panel_text(screen_of(pilot).query_one("#plan-panel", PlanPanel))
        assert "Step" in text and "Coverage" in text and "(4, 4)" in text


async def test_the_start_from_the_settings_dialog_keeps_the_plan_panel() -> None:
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        await pilot.press("d")
        await pilot.pause()
        start = pilot.app.screen.query_one("#start", Input)
        start.value = "1,3"
        start.focus()
        await pilot.press("enter")
        await settle(pilot)
        assert side_panel(pilot) == "plan-panel"
        text = panel_text(screen_of(pilot).query_one("#plan-panel", PlanPanel))
        assert "Step" in text and "(1, 3)" in text


async def test_a_finished_rectangle_replaces_its_corner_prompt() -> None:
    async with app_on(Grid.blank(12, 8)).run_test(size=SIZE) as pilot:
        view_of(pilot).cursor = (2, 2)
        await pilot.press("r", "space")
        assert "corner at" in status_text(pilot)
        await pilot.press("right", "right", "up", "space")
        assert "corner at" not in status_text(pilot)
        assert "rectangle" in status_text(pilot)
        await pilot.press("space", "escape")  # a corner, then cancelled
        assert "corner at" not in status_text(pilot)


async def test_switching_modes_shows_the_new_modes_hint() -> None:
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        await pilot.press("f2")
        assert status_text(pilot).startswith("Edit mode")
        await pilot.press("f3")
        await settle(pilot)
        assert status_text(pilot).startswith("Plan mode")
        await pilot.press("f4")
        assert status_text(pilot).startswith("Monitor mode")


async def test_monitor_mode_writes_on_the_status_line_too() -> None:
    app = app_on(MAPS_DIR / "paper-fig11.txt")
    shown = told(app)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f4")
        await settle(pilot)
        await pilot.press("f")  # follow the robot, or not
        await pilot.pause()
        assert status_text(pilot) == "Not following the robot"
        assert not shown  # no toast for it


async def test_the_palette_finds_commands_by_the_words_people_type() -> None:
    from ccpp_tui.ui.palette import ScreenActionsProvider

    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        screen = screen_of(pilot)

        async def found(word: str) -> set[str]:
            provider = ScreenActionsProvider(screen)
            return {str(hit.text) async for hit in provider.search(word)}

        await enter_plan_mode(pilot)
        assert "Play" in await found("run")
        assert {"Faster", "Slower"} <= await found("speed")
        assert "Export" in await found("export")
        await pilot.press("f4")
        await settle(pilot)
        assert "Connect" in await found("connect")
        assert "New run" in await found("run")


async def test_a_first_run_compiles_the_kernels_in_the_background_and_says_so(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # The test process's cache is warm; what a first run sees is an empty one.
    monkeypatch.setattr(app_module, "needs_compiling", lambda: True)
    shown: list[str] = []
    show = app_module.MapScreen.status

    def status(screen: app_module.MapScreen, text: str, error: bool = False) -> None:
        shown.append(text)
        show(screen, text, error)

    monkeypatch.setattr(app_module.MapScreen, "status", status)
    async with app_on(MAPS_DIR / "room.txt").run_test(size=SIZE) as pilot:
        x, y = view_of(pilot).cursor
        await pilot.press("right")  # keys are answered meanwhile
        await until(pilot, lambda: "Planner kernels compiled and cached" in shown)
        assert view_of(pilot).cursor == (x + 1, y)
    compiling = "Compiling the planner kernels once, in the background (about "
    assert any(text.startswith(compiling) for text in shown)
