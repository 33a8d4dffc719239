"""Monitor mode says what it checks against, what the robot is doing, and asks before harm."""

from __future__ import annotations

import sys

from textual.widgets import Static

from ccpp_tui.maps.document import MapDocument
from ccpp_tui.robot.link import LinkOptions, LinkState
from ccpp_tui.robot.sources import ExecSpec
from ccpp_tui.ui.app import CcppApp
from ccpp_tui.ui.modes.monitor_stats import Activity
from ccpp_tui.ui.screens.confirm import ConfirmDialog
from ccpp_tui.ui.widgets.key_bar import KeyBar
from tests.helpers import MAPS_DIR
from tests.ui.helpers import drawn, panel_text, status_text, told, until


def simulated_room(*options: str) -> ExecSpec:
    """``ccpp-tui simulate maps/room.txt`` as the robot: it follows ccost's plan."""
    return ExecSpec(
        f"{sys.executable} -m ccpp_tui simulate {MAPS_DIR / 'room.txt'} --stdout --boot 0 "
        + " ".join(options)
    )


def app_watching(robot: ExecSpec, planner: str = "ccost") -> CcppApp:
    document = MapDocument.open(MAPS_DIR / "room.txt")
    return CcppApp(document, planner=planner, link=LinkOptions(robot), mode="monitor")


def stats_of(app: CcppApp) -> str:
    return panel_text(app.map_screen.monitor_panel.query_one("#monitor-stats", Static))


async def test_the_panel_names_the_plan_it_checks_and_warns_when_most_is_off_it() -> None:
    # The last planner chosen was drive; the robot follows ccost's plan.
    app = app_watching(simulated_room("--rate 0"), planner="drive")
    shown = told(app)
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=(80, 24)) as pilot:
        await until(pilot, lambda: drawn(panel, lambda state: state.done))
        state = panel.state
        assert state is not None and state.off_plan_count * 2 > state.covered
        await until(pilot, lambda: "most!" in stats_of(app))
        stats = stats_of(app)
        assert "drive NSEW" in stats and f"from      {state.plan.start}" in stats
        said = " ".join(str(notification.message) for notification in shown)
        assert "Most cells are off the plan (drive NSEW from" in said
        assert "Pick it in Plan mode (F3, then d), then n here plans anew" in said


async def test_a_robot_on_the_plan_raises_no_warning() -> None:
    app = app_watching(simulated_room("--rate 0"))
    shown = told(app)
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=(80, 24)) as pilot:
        await until(pilot, lambda: drawn(panel, lambda state: state.done))
        await until(pilot, lambda: "done" in stats_of(app))
        assert "most!" not in stats_of(app) and not shown
        assert "ccost NSEW" in stats_of(app)


async def test_pause_resume_and_stop_say_what_happened_and_what_the_keys_do_now() -> None:
    app = app_watching(simulated_room("--rate 50"))
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=(80, 24)) as pilot:
        await until(pilot, lambda: drawn(panel, lambda state: state.covered >= 3))
        assert panel.activity is Activity.RUNNING
        assert panel.check_action("command", ("RESUME",)) is False  # nothing to resume
        await pilot.press("p")
        await until(pilot, lambda: status_text(pilot).startswith("PAUSE sent"))
        assert status_text(pilot).endswith("g resumes, S stops")
        await until(pilot, lambda: stats_of(app).startswith("state     paused"))
        await pilot.press("g")
        await until(pilot, lambda: status_text(pilot).startswith("RESUME sent"))
        assert status_text(pilot).endswith("p pauses, S stops")
        await pilot.press("S")
        # "STOP sent", then the simulated robot answers STOPPED: the panel and the keys follow.
        await until(pilot, lambda: panel.activity is Activity.STOPPED)
        await until(pilot, lambda: stats_of(app).startswith("state     stopped"))
        assert panel.check_action("command", ("PAUSE",)) is False
        assert panel.activity.keys() == "n starts a new run"


async def test_at_80x24_the_watched_counts_and_the_obstacle_keys_are_above_the_fold() -> None:
    app = app_watching(simulated_room("--rate 0 --obstacle 20,10"))
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=(80, 24)) as pilot:
        await until(pilot, lambda: drawn(panel, lambda state: state.done))
        await until(pilot, lambda: "k keeps, x drops" in stats_of(app))
        stats = panel.query_one("#monitor-stats", Static)
        side = panel.query_one("#monitor-side")
        shown = side.region.bottom - stats.region.y  # the rows of the panel on screen
        rows = stats_of(app).splitlines()
        for name in ("state", "covered", "obstacles", "replans", "rest", "off plan", "plan"):
            index = next(i for i, row in enumerate(rows) if row.startswith(name))
            assert index < shown, (name, index, shown)
        assert any("k keeps, x drops" in row for row in rows[:shown])
        assert any("e exports them" in row for row in rows[:shown])
        # And the key bar offers them, now that they apply.
        keys = str(app.map_screen.query_one(KeyBar).render())
        for entry in ("e Export rest", "k Keep found", "x Drop found", "? Help"):
            assert entry in keys, keys


async def test_the_numbers_never_show_half_an_applied_batch() -> None:
    # The numbers were refreshed on a timer from the live state while the applying
    # thread changed it: on a loaded machine they showed an obstacle found ("k keeps")
    # before its replan ("rest"), and kept showing it until the next tick.
    app = app_watching(simulated_room("--rate 0"))
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=(80, 24)) as pilot:
        await until(pilot, lambda: drawn(panel, lambda state: state.done))
        run, state = panel.run, panel.state
        assert run is not None and state is not None
        with run.lock:  # as the applying thread holds it while it changes the state
            state.obstacles.append((0, 0))  # an obstacle found, its replan still to come
            panel._show_stats()  # the timer's refresh
            assert "k keeps" not in stats_of(app)
        panel._show_stats()
        assert "k keeps, x drops" in stats_of(app)


async def test_d_asks_before_disconnecting_mid_run() -> None:
    app = app_watching(simulated_room("--rate 20"))
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=(80, 24)) as pilot:
        await until(pilot, lambda: drawn(panel, lambda state: state.covered >= 2))
        await pilot.press("d")
        await until(pilot, lambda: isinstance(app.screen, ConfirmDialog))
        await pilot.press("escape")
        await until(pilot, lambda: app.screen is app.map_screen)
        assert panel.status is not None and panel.status.state is LinkState.CONNECTED
        await pilot.press("d")
        await until(pilot, lambda: isinstance(app.screen, ConfirmDialog))
        await pilot.press("y")
        await until(
            pilot,
            lambda: panel.status is not None and panel.status.state is LinkState.DISCONNECTED,
        )
