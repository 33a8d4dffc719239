"""Long work runs in the background: the keys answer, escape cancels, a failure is a message."""

from __future__ import annotations

import threading

import pytest

from ccpp_tui.grid import Grid
from ccpp_tui.planner import plan_coverage
from ccpp_tui.ui import app as app_module
from tests.ui.app_driver import (
    SIZE,
    app_on,
    enter_plan_mode,
    screen_of,
    settle,
    status_text,
    until,
    view_of,
)


async def test_end_runs_in_the_background_and_hands_the_view_a_finished_trail() -> None:
    grid = Grid.blank(60, 40)
    async with app_on(grid).run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        session = screen.session
        assert session is not None
        screen.action_end()
        assert screen.job is not None  # a job, not work done on the UI thread
        await settle(pilot)
        assert screen.job is None and session.at_end
        trail = view_of(pilot).trail
        assert trail is not None and len(trail) == session.total + 1
        assert session.trail is trail
        assert screen.session.plan.path == plan_coverage(grid, (0, 0)).path


async def test_back_in_plan_mode_after_home_the_view_shows_move_0_not_the_end() -> None:
    async with app_on(Grid.blank(60, 40)).run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        session = screen.session
        assert session is not None
        screen.action_end()
        await until(pilot, lambda: screen.job is None)
        await pilot.press("home")
        assert session.step == 0
        await pilot.press("f2")
        await pilot.press("f3")
        await until(pilot, lambda: screen.mode == "plan")
        trail = view_of(pilot).trail
        assert trail is not None and len(trail) == 1  # the start, not the whole run
        assert session.trail is trail


async def test_escape_cancels_a_jump_where_it_got_to() -> None:
    async with app_on(Grid.blank(700, 700)).run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        session = screen.session
        assert session is not None
        screen.action_end()
        assert screen.job is not None
        assert screen.check_action("step", (1,)) is None  # shown, but waits for the job
        assert screen.check_action("cancel_job", ()) is True
        screen.action_cancel_job()  # as escape does; the worker stops at its next look
        await until(pilot, lambda: screen.job is None)
        await pilot.pause()
        assert screen.job is None
        assert 0 < session.step < session.total
        assert "Stopped at move" in str(screen.status_bar.query_one("#status-message").render())
        trail = view_of(pilot).trail
        assert trail is not None and len(trail) == session.step + 1
        assert screen.mode == "plan"  # escape stopped the job, it did not leave Plan mode


async def test_a_failing_job_is_a_notification_and_the_app_lives_on() -> None:
    async with app_on(Grid.blank(5, 5)).run_test(size=SIZE) as pilot:
        screen = screen_of(pilot)

        def broken(cancelled: object) -> int:
            raise RuntimeError("disk on fire")

        screen.run_job("Checking the disk", broken, lambda result, cancelled: None)
        await settle(pilot)
        assert pilot.app.is_running and screen.job is None
        messages = [n.message for n in pilot.app._notifications]
        assert any("Checking the disk failed: disk on fire" in m for m in messages)


async def test_escape_ends_monitor_planning_at_once_and_leaves_the_app_usable(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Making the run's state is one piece that cannot stop half-way (seconds
    # on a 4096x4096 map): here it waits until the test lets it go on.
    going_on = threading.Event()
    real_prepare = app_module.prepare_run

    def slow_prepare(*args, **kwargs):  # type: ignore[no-untyped-def]
        going_on.wait(timeout=60)
        return real_prepare(*args, **kwargs)

    monkeypatch.setattr(app_module, "prepare_run", slow_prepare)
    async with app_on(Grid.blank(30, 20)).run_test(size=SIZE) as pilot:
        screen = screen_of(pilot)
        panel = screen.monitor_panel
        try:
            await pilot.press("f4")
            await until(pilot, lambda: screen.job is not None)
            await pilot.press("escape")
            await until(pilot, lambda: screen.job is None, seconds=30)
            assert panel.state is None and screen.mode == "monitor"
            assert "planning was cancelled" in str(panel.query_one("#monitor-link").render())
            assert "Cancelled: Planning 30x20 for the monitor" in status_text(pilot)
        finally:
            going_on.set()
        await pilot.app.workers.wait_for_complete()
        await pilot.pause()
        assert panel.state is None  # the dropped job's run never arrives
        panel.focus()
        await pilot.press("n")  # plans again: a new job, which runs to the end
        await until(pilot, lambda: panel.state is not None)
        assert panel.state.plan.start == (0, 0) and screen.job is None
    assert pilot.app.return_code is None
