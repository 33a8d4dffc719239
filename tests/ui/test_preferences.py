"""Preferences kept between runs: read back exactly, and never broken by a bad file."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ccpp_tui.maps.document import MapDocument
from ccpp_tui.ui.app import CcppApp
from ccpp_tui.ui.preferences import Preferences, load_preferences, save_preferences
from tests.helpers import MAPS_DIR
from tests.ui.helpers import SIZE, screen_of, view_of


def test_a_saved_file_reads_back(tmp_path: Path) -> None:
    path = tmp_path / "deep" / "folder" / "preferences.json"
    prefs = Preferences(theme="nord", zoom=2, speed=500, side_panel=False)
    assert save_preferences(prefs, path)
    assert load_preferences(path) == prefs


@pytest.mark.parametrize(
    "text",
    [
        None,  # no file yet
        "",
        "not json {",
        "[1, 2]",
        '{"zoom": "big", "speed": 7, "side_panel": "yes", "theme": 3}',
        '{"zoom": true, "speed": 1e9}',
        "\xff\xfe",
    ],
)
def test_a_missing_or_bad_file_gives_the_defaults(tmp_path: Path, text: str | None) -> None:
    path = tmp_path / "preferences.json"
    if text is not None:
        path.write_text(text, encoding="latin-1")
    assert load_preferences(path) == Preferences()


def test_good_values_survive_beside_bad_ones(tmp_path: Path) -> None:
    path = tmp_path / "preferences.json"
    path.write_text(json.dumps({"zoom": 0, "speed": "fast", "extra": 1}))
    assert load_preferences(path) == Preferences(zoom=0)


def test_a_folder_that_cannot_be_written_is_no_error(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert not save_preferences(Preferences(), blocker / "preferences.json")


async def test_the_app_remembers_zoom_speed_side_panel_and_theme(tmp_path: Path) -> None:
    path = tmp_path / "preferences.json"
    app = CcppApp(MapDocument.open(MAPS_DIR / "room.txt"), preferences=path)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("z")  # normal -> cost zoom
        await pilot.press("f3")
        await pilot.app.workers.wait_for_complete()
        await pilot.press("plus", "ctrl+b")
        app.theme = "nord"
        await pilot.pause()
    assert load_preferences(path) == Preferences(theme="nord", zoom=2, speed=50, side_panel=False)

    again = CcppApp(MapDocument.open(MAPS_DIR / "room.txt"), preferences=path)
    async with again.run_test(size=SIZE) as pilot:
        await pilot.pause()
        assert again.theme == "nord" and view_of(pilot).zoom == 2
        screen = screen_of(pilot)
        assert screen.playback.speed == 50 and screen.has_class("-no-side")
