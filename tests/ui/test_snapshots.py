"""SVG snapshots of the two main looks (regenerate with ``pytest --snapshot-update`` on purpose)."""

from __future__ import annotations

from textual.pilot import Pilot

from ccpp_tui.ui.widgets.map_view import COST_ZOOM
from tests.helpers import MAPS_DIR
from tests.ui.app_driver import app_on, settle, view_of

#: one fixed size for every snapshot
TERMINAL = (120, 36)


def test_edit_mode_on_the_room(snap_compare) -> None:
    assert snap_compare(app_on(MAPS_DIR / "room.txt"), terminal_size=TERMINAL)


def test_plan_mode_part_way_through_figure_11_at_the_cost_zoom(snap_compare) -> None:
    async def nine_moves(pilot: Pilot) -> None:
        await pilot.press("f3")
        await settle(pilot)
        view_of(pilot).zoom = COST_ZOOM
        await pilot.press(*["n"] * 9)
        await pilot.pause(0.2)  # the side panel's next refresh

    assert snap_compare(
        app_on(MAPS_DIR / "paper-fig11.txt"), terminal_size=TERMINAL, run_before=nine_moves
    )
