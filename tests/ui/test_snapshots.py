"""SVG snapshots of the main looks (regenerate with ``pytest --snapshot-update`` on purpose)."""

from __future__ import annotations

from textual.pilot import Pilot

from ccpp_tui.ui.widgets.map_view import COST_ZOOM
from ccpp_tui.ui.widgets.side_panel import PlanPanel
from tests.helpers import MAPS_DIR
from tests.ui.helpers import app_on, panel_text, screen_of, settle, until, view_of

#: one fixed size for every snapshot but the fleet's, at the smallest size the app is made for
TERMINAL = (120, 36)
SMALL = (80, 24)


def test_edit_mode_on_the_room(snap_compare) -> None:
    assert snap_compare(app_on(MAPS_DIR / "room.txt"), terminal_size=TERMINAL)


def test_plan_mode_part_way_through_figure_11_at_the_cost_zoom(snap_compare) -> None:
    async def nine_moves(pilot: Pilot) -> None:
        await pilot.press("f3")
        await settle(pilot)
        view_of(pilot).zoom = COST_ZOOM
        await pilot.press(*["n"] * 9)
        panel = screen_of(pilot).query_one("#plan-panel", PlanPanel)
        await until(pilot, lambda: "9 of 22" in panel_text(panel))  # its next refresh

    assert snap_compare(
        app_on(MAPS_DIR / "paper-fig11.txt"), terminal_size=TERMINAL, run_before=nine_moves
    )


def test_plan_mode_with_four_robots_part_way_through_the_room_at_80x24(snap_compare) -> None:
    async def forty_steps(pilot: Pilot) -> None:
        screen = screen_of(pilot)
        screen.robots, screen.planner_name = 4, "drive"
        await pilot.press("f3")
        await until(pilot, lambda: screen.fleet is not None)
        await pilot.press(*["n"] * 40)
        panel = screen.query_one("#plan-panel", PlanPanel)
        await until(pilot, lambda: "40 of 206" in panel_text(panel))  # its next refresh

    assert snap_compare(app_on(MAPS_DIR / "room.txt"), terminal_size=SMALL, run_before=forty_steps)
