"""Every terminal from 80x24 up: a usable map in every mode, and a message below 60x16."""

from __future__ import annotations

import pytest
from textual.widgets import Static

from ccpp_tui.ui.widgets.map_view import MapView
from tests.helpers import MAPS_DIR
from tests.ui.helpers import app_on, screen_of, settle


def map_of(pilot, mode: str) -> MapView:  # type: ignore[no-untyped-def]
    screen = screen_of(pilot)
    return screen.monitor_panel.view if mode == "f4" else screen.view


@pytest.mark.parametrize("mode", ["f2", "f3", "f4"])
async def test_at_80x24_each_mode_shows_40x12_cells_of_map(mode: str) -> None:
    async with app_on(MAPS_DIR / "table2-100x100.txt").run_test(size=(80, 24)) as pilot:
        await pilot.press(mode)
        await settle(pilot)
        view = map_of(pilot, mode)
        width, height = view.scrollable_content_region.size
        assert width >= 40 and height >= 12, (width, height)  # terminal columns and rows


async def test_ctrl_b_hides_and_shows_the_side_panel() -> None:
    async with app_on(MAPS_DIR / "room.txt").run_test(size=(80, 24)) as pilot:
        screen = screen_of(pilot)
        side = screen.query_one("#side")
        wide = screen.view.size.width
        await pilot.press("ctrl+b")
        await pilot.pause()
        assert not side.display or side.size.width == 0
        assert screen.view.size.width > wide
        await pilot.press("ctrl+b")
        await pilot.pause()
        assert screen.view.size.width == wide


async def test_below_60x16_one_line_says_so_and_the_layout_comes_back() -> None:
    async with app_on(MAPS_DIR / "room.txt").run_test(size=(59, 15)) as pilot:
        await pilot.pause()
        screen = screen_of(pilot)
        note = screen.query_one("#too-small", Static)
        assert note.display and "too small" in str(note.render())
        modes = screen.query_one("#modes")
        assert not modes.display
        await pilot.resize_terminal(80, 24)
        await pilot.pause()
        assert not note.display and modes.display
        assert screen.view.size.width >= 40


async def test_at_80x24_the_key_list_shows_every_section_title_whole() -> None:
    from textual.geometry import Region

    from ccpp_tui.ui.screens.help import HelpScreen

    async with app_on(MAPS_DIR / "room.txt").run_test(size=(80, 24)) as pilot:
        await pilot.press("question_mark")
        await settle(pilot)
        help_screen = pilot.app.screen
        assert isinstance(help_screen, HelpScreen)
        keys = help_screen.query_one("#help-keys", Static)
        width, height = keys.size
        text = "\n".join(strip.text for strip in keys.render_lines(Region(0, 0, width, height)))
        rows = help_screen.rows + help_screen.mouse
        sections = list(dict.fromkeys(group for group, _, _ in rows))
        titles = [line.strip() for line in text.splitlines() if line.strip() in sections]
        assert titles == sections  # each on a line of its own, whole, once, in order
        assert "…" not in text


async def test_at_80x24_a_dialog_note_wraps_rather_than_being_cut() -> None:
    from textual.geometry import Region
    from textual.widgets import Label

    async with app_on(MAPS_DIR / "room.txt").run_test(size=(80, 24)) as pilot:
        await pilot.press("ctrl+o")
        await settle(pilot)
        note = pilot.app.screen.query_one(".dialog-note", Label)
        assert note.parent is not None
        # Wider than the dialog, the note's end would be cut off at the dialog's edge.
        assert note.region.right <= note.parent.content_region.right
        width, height = note.size
        shown = " ".join(
            strip.text.strip() for strip in note.render_lines(Region(0, 0, width, height))
        )
        assert " ".join(shown.split()) == " ".join(str(note.content).split())
        assert "the completion" in shown


async def test_at_80x24_a_long_status_message_wraps_rather_than_being_cut(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from textual.geometry import Region
    from textual.widgets import Label

    from ccpp_tui.ui.widgets.status import StatusBar

    one = tmp_path / "one.txt"
    one.write_text("S\n")
    async with app_on(one).run_test(size=(80, 24)) as pilot:
        await pilot.press("space", "ctrl+s")  # all obstacles: refused, with the reason
        await settle(pilot)
        bar = screen_of(pilot).query_one("#status", StatusBar)
        message = bar.query_one("#status-message", Label)
        full = " ".join(str(message.render()).split())
        assert full.startswith("Not saved") and len(full) > 60  # longer than the line has room for
        assert message.region.right <= bar.content_region.right
        assert message.region.bottom <= bar.content_region.bottom
        width, height = message.size
        shown = " ".join(
            strip.text.strip() for strip in message.render_lines(Region(0, 0, width, height))
        )
        assert " ".join(shown.split()) == full
        view = map_of(pilot, "f2")
        assert view.scrollable_content_region.height >= 12
