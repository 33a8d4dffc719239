"""Long work runs in the background: the keys answer, escape cancels, a failure is a message."""

from __future__ import annotations

import threading

import pytest

from ccpp_tui.bench.suite import random_obstacles
from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import ccost, plan, stepping
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.ui import app as app_module
from ccpp_tui.ui.drawing import trail as trail_module
from ccpp_tui.ui.drawing.trail import Trail
from ccpp_tui.ui.modes import plan as plan_mode
from ccpp_tui.ui.widgets.side_panel import PlanPanel
from tests.ui.helpers import (
    SIZE,
    app_on,
    enter_plan_mode,
    panel_text,
    same_trail,
    screen_of,
    settle,
    status_text,
    told,
    until,
    view_of,
)


async def test_end_runs_in_the_background_and_hands_the_view_a_finished_trail() -> None:
    grid = Grid.blank(60, 40)
    async with app_on(grid).run_test(size=SIZE) as pilot:
        screen, session = await enter_plan_mode(pilot)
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
        screen, session = await enter_plan_mode(pilot)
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
        screen, session = await enter_plan_mode(pilot)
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


#: planner moves between two looks at escape, and moves between two of the plan's
#: running counts, in the test below: small, so that a small map has many of them
SLICE, CHUNK = 100, 128


async def test_escape_during_end_leaves_one_slice_of_work_and_shows_exactly_that_move(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # On a 4096x4096 map escape waited seconds after the job saw it: the job then
    # built the trail of the whole path so far, and the panel counted the turns of
    # the whole path on the UI thread.  What is left after escape must be one
    # slice of moves and one chunk of counts, however far the jump got; here, the
    # moves the trail is extended by and the turn counts are worked out for.
    monkeypatch.setattr(plan_mode, "CANCEL_CHECK_MOVES", SLICE)
    monkeypatch.setattr(plan, "PREFIX_CHUNK", CHUNK)
    worked = [0]

    def counting(function):  # type: ignore[no-untyped-def]
        def counted(xy, *args):  # type: ignore[no-untyped-def]
            worked[0] += max(len(xy) - 1, 0)
            return function(xy, *args)

        return counted

    monkeypatch.setattr(trail_module, "push_moves", counting(trail_module.push_moves))
    for module in (ccost, stepping, plan):  # every caller of count_turns
        monkeypatch.setattr(module, "count_turns", counting(module.count_turns))
    async with app_on(random_obstacles(150, 120, 0.1, 3)).run_test(size=SIZE) as pilot:
        screen, session = await enter_plan_mode(pilot)
        planner = session.planner
        # The job stops at three quarters of the way until escape has been pressed.
        halt = session.total * 3 // 4
        halted, going_on = threading.Event(), threading.Event()
        advance = planner.advance

        def advance_halting(moves: int) -> int:
            if planner.steps >= halt and not halted.is_set():
                halted.set()
                going_on.wait(timeout=60)
            return advance(moves)

        monkeypatch.setattr(planner, "advance", advance_halting)
        try:
            await pilot.press("end")
            await until(pilot, halted.is_set)
            await pilot.press("escape")
            assert "Cancelling: Jumping to move" in status_text(pilot)
            stopped_from = planner.steps
            worked[0] = 0
        finally:
            going_on.set()
        await until(pilot, lambda: "Stopped at move" in status_text(pilot))
        assert worked[0] <= SLICE + 2 * CHUNK, f"{worked[0]:,} moves of work after escape"
        assert screen.job is None
        step = session.step
        assert stopped_from < step <= stopped_from + SLICE < session.total
        # The map, the trail, the panel and the status line all show that move.
        assert planner.steps == step and view_of(pilot).planner is planner
        trail = view_of(pilot).trail
        assert trail is not None and session.trail is trail
        assert same_trail(trail, Trail.of_planner(planner))
        assert status_text(pilot) == f"Stopped at move {step:,}"
        assert session.stats() == planner.stats(session.seconds, session.robot)
        shown = panel_text(screen.query_one("#plan-panel", PlanPanel))
        assert f"{step:,} of {session.total:,}" in shown
        assert f"Turns       {session.stats().turns:,} " in shown
        # Home, then End to the end: the trail is the whole plan's.
        await pilot.press("home")
        assert session.step == 0 and len(view_of(pilot).trail) == 1
        await pilot.press("end")
        await until(pilot, lambda: screen.job is None)
        assert session.at_end and status_text(pilot) == f"At the last move, {session.total:,}"
        assert same_trail(view_of(pilot).trail, Trail.of_planner(planner))


async def test_a_failing_job_is_a_notification_and_the_app_lives_on() -> None:
    app = app_on(Grid.blank(5, 5))
    shown = told(app)
    async with app.run_test(size=SIZE) as pilot:
        screen = screen_of(pilot)

        def broken(cancelled: object) -> int:
            raise RuntimeError("disk on fire")

        screen.run_job("Checking the disk", broken, lambda result, cancelled: None)
        await settle(pilot)
        assert pilot.app.is_running and screen.job is None
        messages = [n.message for n in shown]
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
