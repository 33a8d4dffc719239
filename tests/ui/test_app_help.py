"""Help lists the current mode's keys first and says how to close it; so does every dialog."""

from __future__ import annotations

import pytest
from textual.geometry import Region
from textual.widgets import Label, Static

from ccpp_tui.ui.screens.form import FormDialog
from ccpp_tui.ui.screens.help import HelpScreen
from tests.helpers import MAPS_DIR
from tests.ui.helpers import app_on, screen_of, until


def lines_of(widget: Static) -> list[str]:
    width, height = widget.size
    return [strip.text.strip() for strip in widget.render_lines(Region(0, 0, width, height))]


@pytest.mark.parametrize(
    ("key", "first", "meaning"),
    [
        ("f2", "Edit mode (now)", "Eraser"),
        ("f3", "Plan mode (now)", "Planner: planner, robots, direction order"),
        ("f4", "Monitor mode (now)", "Resume"),
    ],
)
async def test_help_puts_the_modes_keys_first_and_says_how_to_close(
    key: str, first: str, meaning: str
) -> None:
    async with app_on(MAPS_DIR / "room.txt").run_test(size=(80, 24)) as pilot:
        await pilot.press(key)
        await until(
            pilot, lambda: screen_of(pilot).mode == {"f2": "edit", "f3": "plan"}.get(key, "monitor")
        )
        await pilot.press("question_mark")
        await until(pilot, lambda: isinstance(pilot.app.screen, HelpScreen))
        help_screen = pilot.app.screen
        title = help_screen.query_one(".dialog-title", Label)
        assert "escape closes" in str(title.render())
        assert title.region.y < 24  # on screen, at the top
        shown = [line for line in lines_of(help_screen.query_one("#help-keys", Static)) if line]
        assert shown[0] == first
        # The first section's rows say what the keys mean now.
        assert any(meaning in line for line in shown[1:12])
        keys = " ".join(shown)
        assert "command palette: every command by name" in keys
        await pilot.press("escape")
        await until(pilot, lambda: pilot.app.screen is screen_of(pilot))


async def test_a_form_dialog_says_how_to_answer_it() -> None:
    async with app_on(MAPS_DIR / "room.txt").run_test(size=(80, 24)) as pilot:
        await pilot.press("ctrl+o")
        await until(pilot, lambda: isinstance(pilot.app.screen, FormDialog))
        keys = pilot.app.screen.query_one(".dialog-keys", Label)
        assert str(keys.render()) == "escape cancels"
        assert keys.region.bottom <= 24 and keys.region.width > 0
