"""Pilot tests of Plan mode: the core planner stepped forward and back, played, re-planned."""

from __future__ import annotations

from ccpp_tui.export import read_plan_csv
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner.ccost import CCostPlanner, plan_coverage
from ccpp_tui.ui.palette import allowed_bindings
from ccpp_tui.ui.widgets.map_view import COST_ZOOM
from ccpp_tui.ui.widgets.side_panel import PlanPanel
from tests.helpers import MAPS_DIR
from tests.ui.helpers import (
    SIZE,
    app_on,
    enter_plan_mode,
    panel_text,
    screen_of,
    settle,
    shown_costs,
    status_text,
    until,
    view_of,
)


def planner_costs(planner: CCostPlanner, grid: Grid) -> dict[tuple[int, int], str]:
    costs = {}
    for y in range(grid.height):
        for x in range(grid.width):
            cost = planner.cost(x, y)
            costs[(x, y)] = "∞" if cost is None else str(cost)
    return costs


def fresh_at(grid: Grid, step: int) -> CCostPlanner:
    """A new planner made to take ``step`` moves: the reference the view must match."""
    planner = CCostPlanner(grid)
    for _ in range(step):
        planner.step()
    return planner


async def test_stepping_forward_and_back_shows_the_planners_exact_costs() -> None:
    grid = load_map(MAPS_DIR / "paper-fig11.txt")
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        view = view_of(pilot)
        view.zoom = COST_ZOOM
        session = screen_of(pilot).session
        assert session is not None and session.total == 22
        for step in range(1, 15):
            await pilot.press("right" if step % 2 else "n")
            assert session.step == step
            assert shown_costs(view, grid) == planner_costs(fresh_at(grid, step), grid)
        for step in range(13, 2, -1):
            await pilot.press("left" if step % 2 else "b")
            assert session.step == step
            assert shown_costs(view, grid) == planner_costs(fresh_at(grid, step), grid)
        await pilot.press("end")
        assert session.step == 22
        assert shown_costs(view, grid) == planner_costs(fresh_at(grid, 22), grid)
        await pilot.press("home")
        assert session.step == 0
        assert shown_costs(view, grid) == planner_costs(fresh_at(grid, 0), grid)
        # Figure 1: the start corner (0, 0) costs 5 before any move.
        assert shown_costs(view, grid)[(0, 0)] == "5"


async def test_side_panel_reports_the_planners_metrics() -> None:
    grid = load_map(MAPS_DIR / "paper-fig11.txt")
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        await pilot.press("end")
        await until(pilot, lambda: screen_of(pilot).job is None)  # the jump, in the background
        await settle(pilot)
        panel = screen_of(pilot).query_one("#plan-panel", PlanPanel)
        text = panel_text(panel)
        stats = plan_coverage(grid).stats
        assert f"{stats.moves} of {stats.moves}" in text
        assert "100.0%" in text
        for label, value in (
            ("Revisits", stats.revisits),
            ("Turns", stats.turns),
            ("Backtracks", stats.backtracks),
        ):
            assert any(label in line and str(value) in line for line in text.splitlines())


class Clock:
    """A clock the test moves by hand, for Plan mode's playback."""

    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


async def test_play_batches_steps_and_pause_stops() -> None:
    async with app_on(MAPS_DIR / "room.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        screen.clock = clock = Clock()
        session = screen.session
        assert session is not None
        for _ in range(4):
            await pilot.press("plus")
        assert screen.playback.speed == 500
        await pilot.press("space")
        assert screen.playing
        clock.now += 0.2  # 100 steps owed at 500 a second
        await until(pilot, lambda: session.step == 100)
        await pilot.press("space")
        assert not screen.playing
        clock.now += 1.0
        for _ in range(5):
            await pilot.pause()
        assert session.step == 100
        # The view follows the planner: the robot is drawn where the planner is.
        robot = view_of(pilot).cell_look(session.planner.position)[0]
        assert robot.strip() in "●▲▼►◄"
        await pilot.press("minus")
        assert screen.playback.speed == 200


async def test_play_runs_to_the_end_and_stops() -> None:
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        screen.clock = clock = Clock()
        for _ in range(5):
            await pilot.press("plus")
        await pilot.press("space")
        clock.now += 0.2  # 200 steps owed at 1000 a second: more than the 22 there are
        await until(pilot, lambda: not screen.playing)
        assert screen.session.at_end
        assert "Done" in status_text(pilot)


async def test_next_backtrack_jumps_to_the_first_backtracking_move() -> None:
    grid = load_map(MAPS_DIR / "paper-fig11.txt")
    plan = plan_coverage(grid)
    first = next(k for k, kind in enumerate(plan.kinds) if kind.value == "backtrack")
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        await pilot.press("t")
        session = screen_of(pilot).session
        assert session.step == first
        assert session.last_move.kind.value == "backtrack"
        await pilot.press("t")
        assert "No backtrack" in status_text(pilot)


async def test_an_edit_makes_the_plan_stale_and_plan_mode_plans_again() -> None:
    app = app_on(Grid.blank(6, 4))
    async with app.run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        first = screen.session
        assert first.total == 23
        await pilot.press("f2")
        view_of(pilot).cursor = (3, 2)
        await pilot.press("space")
        await enter_plan_mode(pilot)
        assert screen.session is not first
        assert screen.session.planner.cost(3, 2) is None
        assert screen.session.total == plan_coverage(screen.document.grid).stats.moves
        # Undo returns to the content the first plan was made for: no need to plan again,
        # but a new one is equal to it.
        await pilot.press("f2", "ctrl+z")
        await enter_plan_mode(pilot)
        assert screen.session.total == first.total


async def test_order_and_start_from_the_settings_dialog() -> None:
    grid = load_map(MAPS_DIR / "paper-fig11.txt")
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        await pilot.press("d")
        dialog = pilot.app.screen
        dialog.query_one("#order").value = "ENWS"
        dialog.query_one("#start").value = "2,3"  # an obstacle: refused, the dialog stays
        await pilot.click("#ok")
        assert pilot.app.screen is dialog
        assert "obstacle" in str(dialog.query_one(".dialog-error").render())
        start = dialog.query_one("#start")
        start.value = "4,4"
        start.focus()
        await pilot.press("enter")
        await settle(pilot)
        assert screen.session.key.order == "ENWS" and screen.session.key.start == (4, 4)
        expected = plan_coverage(grid, (4, 4), "ENWS")
        assert screen.session.plan.path == expected.path
        assert screen.document.grid.start == (4, 4)


async def test_start_key_in_plan_mode_replans_from_the_cursor() -> None:
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        view_of(pilot).cursor = (2, 3)
        await pilot.press("s")
        assert "refused" in status_text(pilot)
        view_of(pilot).cursor = (4, 0)
        await pilot.press("s")
        await settle(pilot)
        assert screen.session.key.start == (4, 0)
        assert screen.session.planner.position == (4, 0)


async def test_export_writes_the_plan_csv(tmp_path) -> None:
    grid = load_map(MAPS_DIR / "paper-fig11.txt")
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        await pilot.press("ctrl+e")
        target = tmp_path / "fig11.csv"
        pilot.app.screen.query_one("#path").value = str(target)
        await pilot.press("enter")
        await pilot.pause()
        exported = read_plan_csv(target)
        assert exported.path == plan_coverage(grid).path
        assert "Exported 22 moves" in status_text(pilot)


async def test_palette_offers_only_what_the_mode_allows() -> None:
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        screen = screen_of(pilot)
        edit = {b.description for _, b in allowed_bindings(screen)}
        assert {"Draw", "Rect", "Start", "Plan", "Save"} <= edit
        assert not {"Step", "Play", "Undo", "Export"} & edit  # nothing to undo yet
        await enter_plan_mode(pilot)
        plan = {b.description for _, b in allowed_bindings(screen)}
        assert {"Step", "Back", "Play", "Export", "Edit", "Start"} <= plan
        assert not {"Draw", "Rect", "Undo"} & plan


async def test_tabs_and_keys_switch_modes_and_monitor_has_its_place() -> None:
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        screen = screen_of(pilot)
        await pilot.click("#mode-tabs #plan")
        await settle(pilot)
        assert screen.mode == "plan" and screen.session is not None
        assert "Plan mode" in pilot.app.sub_title
        await pilot.press("f4")
        assert screen.mode == "monitor"
        link_line = screen.monitor_panel.query_one("#monitor-link")
        assert screen.monitor_panel.display and "not connected" in str(link_line.render())
        await pilot.press("f2")
        assert screen.mode == "edit" and view_of(pilot).planner is None
        await pilot.press("p")
        await settle(pilot)
        assert screen.mode == "plan"
        await pilot.press("escape")
        assert screen.mode == "edit"


def test_session_plans_like_the_cli_and_can_be_cancelled() -> None:
    import pytest

    from ccpp_tui.ui.planning import PlanCancelled, PlanSession

    grid = load_map(MAPS_DIR / "room.txt")
    session = PlanSession(grid, grid.effective_start, "NSEW", revision=0)
    assert session.plan.path == plan_coverage(grid).path
    assert session.step == 0 and session.total == len(session.plan.path) - 1
    assert session.backtrack_starts and all(
        session.plan.kinds[k].value == "backtrack" for k in session.backtrack_starts
    )
    with pytest.raises(PlanCancelled):
        PlanSession(grid, grid.effective_start, "NSEW", revision=0, cancelled=lambda: True)


def test_playback_owes_steps_by_the_clock_and_caps_a_stall() -> None:
    from ccpp_tui.ui.planning import MAX_CATCH_UP, SPEEDS, Playback, faster, slower

    playback = Playback(500)
    playback.start(10.0)
    owed = [playback.due(10.0 + t / 30) for t in range(1, 31)]
    assert 499 <= sum(owed) <= 500 and set(owed) <= {16, 17}  # several steps per 30 Hz tick
    assert playback.due(20.0) == int(MAX_CATCH_UP * 500)  # a long stall does not leap ahead
    assert slower(SPEEDS[0]) == 1 and faster(SPEEDS[-1]) == SPEEDS[-1] >= 500


async def test_plan_mode_and_saving_are_refused_on_a_map_without_a_free_cell(tmp_path) -> None:
    target = tmp_path / "full.txt"
    async with app_on(Grid.blank(3, 3), target).run_test(size=SIZE) as pilot:
        screen = screen_of(pilot)
        view_of(pilot).cursor = (0, 0)
        await pilot.press("r", "space", "l", "l", "k", "k", "space")
        assert screen.document.grid.blocked.all()
        await pilot.press("f3")
        assert screen.mode == "edit"
        assert "no free cell" in status_text(pilot)
        await pilot.press("ctrl+s")
        assert "Not saved: the map has no free cell" in status_text(pilot)
        assert not target.exists()
