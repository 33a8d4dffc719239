"""Long work runs in the background: the keys answer, escape cancels, a failure is a message."""

from __future__ import annotations

from ccpp_tui.grid import Grid
from ccpp_tui.planner import plan_coverage
from tests.ui.app_driver import SIZE, app_on, enter_plan_mode, screen_of, settle, until, view_of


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
