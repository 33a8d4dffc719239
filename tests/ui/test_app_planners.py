"""Plan mode with each planner: the settings dialog's choice and the Compare view."""

from __future__ import annotations

import threading

import pytest

from ccpp_tui.planner import compare as compare_module
from ccpp_tui.planner.registry import plan_with, planner_names
from ccpp_tui.ui.screens.compare import CompareScreen
from ccpp_tui.ui.widgets.map_view import COST_ZOOM
from tests.helpers import MAPS_DIR
from tests.ui.helpers import (
    SIZE,
    app_on,
    enter_plan_mode,
    screen_of,
    settle,
    shown_costs,
    status_text,
    until,
    view_of,
)


async def test_the_settings_dialog_picks_the_planner_and_plan_mode_steps_it() -> None:
    async with app_on(MAPS_DIR / "room.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        await pilot.press("d")
        dialog = pilot.app.screen
        dialog.query_one("#planner").value = "boustrophedon"
        await pilot.pause()
        assert "first uncovered neighbour" in str(dialog.query_one("#planner-note").render())
        await pilot.click("#ok")
        await settle(pilot)
        session = screen.session
        assert session is not None and session.key.planner == "boustrophedon"
        expected = plan_with("boustrophedon", session.grid, session.key.start)
        assert session.total == expected.stats.moves
        assert "with boustrophedon" in status_text(pilot)
        for _ in range(5):
            await pilot.press("right")
        assert session.step == 5
        assert session.last_move.cell == expected.path[5]
        await pilot.press("left")
        assert session.step == 4
        # No C-costs at the cost zoom: this planner does not plan by them.
        view = view_of(pilot)
        view.zoom = COST_ZOOM
        await pilot.pause()
        assert not any(shown.isdigit() for shown in shown_costs(view, session.grid).values())


async def test_the_compare_view_lists_every_planner_and_steps_the_one_picked() -> None:
    async with app_on(MAPS_DIR / "room.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        await pilot.press("c")
        await settle(pilot)
        compare = pilot.app.screen
        assert isinstance(compare, CompareScreen)
        assert [row.planner for row in compare.rows] == planner_names()
        drive = next(row for row in compare.rows if row.planner == "drive")
        assert "drive_seconds" in drive.best  # the least drive time on the room
        # The cursor starts on the planner being stepped (ccost); down to drive, enter.
        await pilot.press("down", "enter")
        await settle(pilot)
        assert pilot.app.screen is screen
        session = screen.session
        assert session is not None and session.key.planner == "drive"
        assert session.final_stats.drive_seconds == drive.stats.drive_seconds
        await pilot.press("end")
        assert session.at_end and session.planner.covered_count == session.final_stats.reachable


async def test_escape_leaves_the_compare_view_and_keeps_the_planner() -> None:
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        before = screen.session
        await pilot.press("c")
        await settle(pilot)
        assert isinstance(pilot.app.screen, CompareScreen)
        await pilot.press("escape")
        await settle(pilot)
        assert pilot.app.screen is screen
        assert screen.session is before and before.key.planner == "ccost"


async def test_escape_cancels_the_comparison_and_plans_no_further_planner(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # The second planner waits until the test lets it go on, as a long plan
    # of a 4096x4096 map would keep it.
    going_on = threading.Event()
    planned: list[str] = []

    def held_plan_with(name, *args, **kwargs):  # type: ignore[no-untyped-def]
        planned.append(name)
        if len(planned) == 2:
            going_on.wait(timeout=60)
        return plan_with(name, *args, **kwargs)

    monkeypatch.setattr(compare_module, "plan_with", held_plan_with)
    async with app_on(MAPS_DIR / "room.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        try:
            await pilot.press("c")
            await until(pilot, lambda: len(planned) == 2)
            assert screen.job is not None
            await pilot.press("escape")
            await until(pilot, lambda: screen.job is None)
            assert "Cancelled: Comparing the planners" in status_text(pilot)
        finally:
            going_on.set()
        await pilot.app.workers.wait_for_complete()
        await pilot.pause()
        assert pilot.app.screen is screen  # the dropped comparison's table never shows
        assert planned == planner_names()[:2]  # and the planners after it were not planned
        await pilot.press("right")  # Plan mode goes on as before
        assert screen.session is not None and screen.session.step == 1
