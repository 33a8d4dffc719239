"""The key bar at the bottom: whole entries only, the mode's keys first, help and quit always."""

from __future__ import annotations

import re

import pytest
from textual.pilot import Pilot

from tests.helpers import MAPS_DIR
from tests.ui.helpers import app_on, settle


def screen_lines(pilot: Pilot) -> list[str]:
    """The terminal's text, line by line, as the user sees it."""
    strips = pilot.app.screen._compositor.render_strips()
    return [strip.text for strip in strips]


ENTRY = re.compile(r"(\S+) (\S.*?)(?=  |$)")


@pytest.mark.parametrize("width", [80, 100, 120])
@pytest.mark.parametrize("mode", ["f2", "f3", "f4"])
async def test_the_bottom_line_is_whole_entries_with_help_and_quit(width: int, mode: str) -> None:
    async with app_on(MAPS_DIR / "room.txt").run_test(size=(width, 30)) as pilot:
        await pilot.press(mode)
        await settle(pilot)
        bottom = screen_lines(pilot)[-1].rstrip()
        assert bottom.endswith("? Help  ^q Quit"), bottom
        entries = [match.group(0) for match in ENTRY.finditer(bottom.strip())]
        # Nothing but whole "key description" entries: no letter left of a cut one.
        assert "  ".join(entries) == re.sub(r" {3,}", "  ", bottom.strip()), bottom
        described = {
            f"{pilot.app.get_key_display(binding)} {binding.description}"
            for _, binding, _, _ in pilot.app.screen.active_bindings.values()
        } | {"? Help", "^q Quit"}
        assert set(entries) <= described, set(entries) - described


async def test_the_modes_own_keys_come_first() -> None:
    async with app_on(MAPS_DIR / "room.txt").run_test(size=(80, 30)) as pilot:
        await pilot.press("f3")
        await settle(pilot)
        assert screen_lines(pilot)[-1].startswith("→ Step")
        await pilot.press("f2")
        assert screen_lines(pilot)[-1].lstrip().startswith("space Draw")
        await pilot.press("f4")
        await pilot.pause()
        assert screen_lines(pilot)[-1].startswith("c Connect")
