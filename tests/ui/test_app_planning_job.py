"""Planning for Plan mode is a background job as the others are: a timer, escape cancels."""

from __future__ import annotations

import threading
from collections.abc import Callable

import pytest

from ccpp_tui.maps.grid import Grid
from ccpp_tui.ui.modes import plan as plan_mode
from ccpp_tui.ui.planning import PlanCancelled
from tests.ui.helpers import app_on, screen_of, status_text, until


def planning_until_cancelled(*_args: object, cancelled: Callable[[], bool], **_kw: object) -> None:
    """A planner that plans for as long as it takes the user to press escape."""
    asked = threading.Event()
    while not cancelled():
        asked.wait(0.01)
    raise PlanCancelled


async def test_planning_shows_its_time_and_escape_cancels_it(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Planning lasts until escape however fast the compiled planner is on this machine.
    monkeypatch.setattr(plan_mode, "PlanSession", planning_until_cancelled)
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
