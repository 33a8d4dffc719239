"""The dialogs and the status line at 80x24: nothing cut, buttons on screen, refusals in place."""

from __future__ import annotations

from pathlib import Path

from textual.geometry import Region
from textual.widgets import Input, Label, Select

from ccpp_tui.maps.document import MapDocument
from ccpp_tui.maps.grid import Grid
from ccpp_tui.ui.app import CcppApp
from ccpp_tui.ui.screens.connect import ConnectDialog
from ccpp_tui.ui.screens.plan_settings import PlanSettingsDialog
from ccpp_tui.ui.screens.save_as import PathDialog
from ccpp_tui.ui.widgets.status import StatusBar
from tests.helpers import MAPS_DIR
from tests.ui.helpers import app_on, enter_plan_mode, screen_of, status_text, until


def shown_text(label: Label) -> str:
    """The words a label shows on screen, in its region."""
    width, height = label.size
    lines = label.render_lines(Region(0, 0, width, height))
    return " ".join(" ".join(strip.text for strip in lines).split())


def whole_message(pilot) -> bool:  # type: ignore[no-untyped-def]
    bar = screen_of(pilot).query_one("#status", StatusBar)
    message = bar.query_one("#status-message", Label)
    return (
        message.region.right <= bar.content_region.right
        and message.region.bottom <= bar.content_region.bottom
        and shown_text(message) == " ".join(status_text(pilot).split())
    )


def error_of(pilot) -> str:  # type: ignore[no-untyped-def]
    return " ".join(str(pilot.app.screen.query_one(".dialog-error").render()).split())


async def test_the_export_dialog_checks_the_name_before_asking_to_replace(tmp_path: Path) -> None:
    other = tmp_path / "notes.txt"
    other.write_text("keep me")
    old_csv = tmp_path / "room.csv"
    old_csv.write_text("old")
    async with app_on(Grid.blank(6, 4)).run_test(size=(80, 24)) as pilot:
        await enter_plan_mode(pilot)
        await pilot.press("ctrl+e")
        await until(pilot, lambda: isinstance(pilot.app.screen, PathDialog))
        dialog = pilot.app.screen
        field = dialog.query_one("#path", Input)
        field.value = str(other)  # exists, and no export has the name
        await pilot.press("enter")
        await until(pilot, lambda: "expected a name ending in .csv" in error_of(pilot))
        assert "exists" not in error_of(pilot) and pilot.app.screen is dialog
        await pilot.press("enter")  # still refused, still open: type another name
        await until(pilot, lambda: "expected a name ending in .csv" in error_of(pilot))
        assert pilot.app.screen is dialog
        field.value = str(old_csv)
        await pilot.press("enter")
        await until(pilot, lambda: "exists: press enter again" in error_of(pilot))
        await pilot.press("enter")
        await until(pilot, lambda: status_text(pilot).startswith("Exported"))
    assert other.read_text() == "keep me" and "step,x,y,kind" in old_csv.read_text()


async def test_the_planner_dialog_fits_80x24() -> None:
    from textual.widgets._select import SelectOverlay

    async with app_on(MAPS_DIR / "room.txt").run_test(size=(80, 24)) as pilot:
        await enter_plan_mode(pilot)
        await pilot.press("d")
        await until(pilot, lambda: isinstance(pilot.app.screen, PlanSettingsDialog))
        dialog = pilot.app.screen
        form = dialog.query_one(".dialog")
        assert form.max_scroll_y == 0  # all of it on screen, the buttons too
        for button in ("#ok", "#cancel"):
            region = dialog.query_one(button).region
            assert region.height > 0 and region.bottom <= form.region.bottom, (button, region)
        await pilot.press("enter")  # the planner list opens
        overlay = dialog.query_one("#planner", Select).query_one(SelectOverlay)
        await until(pilot, lambda: overlay.display and overlay.size.height > 0)
        # One line per planner: "boustrophedon" does not wrap.
        assert overlay.virtual_size.height == overlay.option_count


async def test_the_connect_dialog_fits_80x24_with_a_fleets_list() -> None:
    app = CcppApp(MapDocument.open(MAPS_DIR / "room.txt"), mode="monitor")
    panel = app.map_screen.monitor_panel
    async with app.run_test(size=(80, 24)) as pilot:
        await until(pilot, lambda: panel.state is not None)
        panel.focus()
        await pilot.press("c")
        await until(pilot, lambda: isinstance(app.screen, ConnectDialog))
        dialog = app.screen
        form = dialog.query_one(".dialog")
        await until(pilot, lambda: form.size.height > 0)
        assert form.max_scroll_y == 0  # all of it on screen, the buttons too
        for field in ("#ports", "#url", "#baud", "#more", "#ok", "#cancel"):
            region = dialog.query_one(field).region
            assert region.height > 0 and region.bottom <= form.region.bottom, (field, region)


async def test_a_long_status_message_is_shown_whole_below_the_cursor() -> None:
    async with app_on(MAPS_DIR / "room.txt").run_test(size=(80, 24)) as pilot:
        screen = screen_of(pilot)
        screen.planner_name = "boustrophedon"
        await enter_plan_mode(pilot)
        await until(pilot, lambda: status_text(pilot).startswith("Planned"))
        assert len(status_text(pilot)) > 60
        await until(pilot, lambda: whole_message(pilot))
        assert screen.view.scrollable_content_region.height >= 12
