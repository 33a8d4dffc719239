"""Planning for Plan mode is a background job as the others are: a timer, escape cancels."""

from __future__ import annotations

from ccpp_tui.maps.grid import Grid
from tests.ui.helpers import app_on, screen_of, status_text, until


async def test_planning_shows_its_time_and_escape_cancels_it() -> None:
    # A map big enough that planning takes seconds, even on a fast machine.
    async with app_on(Grid.blank(2000, 2000)).run_test(size=(80, 24)) as pilot:
        screen = screen_of(pilot)
        await pilot.press("f3")
        await until(pilot, lambda: "(escape cancels)" in status_text(pilot))
        assert status_text(pilot).startswith("Planning 2000x2000… ")
        shown = status_text(pilot)
        await until(pilot, lambda: status_text(pilot) != shown)  # the timer ticks
        assert status_text(pilot).endswith(" s (escape cancels)")
        await pilot.press("escape")
        await until(pilot, lambda: screen.mode == "edit")
        assert status_text(pilot) == "Planning cancelled: back in Edit mode (F3 plans again)"
        assert screen.session is None and not screen.planning
        await until(pilot, lambda: not any(w.group == "plan" for w in pilot.app.workers))
