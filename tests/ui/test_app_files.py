"""Pilot tests of files: save, save as, a failing save, the unsaved-changes prompt, the launcher."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from ccpp_tui.cli import main
from ccpp_tui.maps.document import DEFAULT_SIZE, MapDocument
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.ui.screens.confirm import UnsavedChangesDialog
from tests.helpers import MAPS_DIR
from tests.ui.helpers import SIZE, app_on, screen_of, status_text, view_of


async def test_save_and_reload_round_trip(tmp_path: Path) -> None:
    target = tmp_path / "room.txt"
    target.write_bytes((MAPS_DIR / "room.txt").read_bytes())
    app = app_on(target)
    async with app.run_test(size=SIZE) as pilot:
        view = view_of(pilot)
        view.cursor = (5, 5)
        await pilot.press("space", "c", "space", "l", "l", "l", "k", "k", "k", "space")
        view.cursor = (30, 3)
        await pilot.press("s")
        assert "●" in app.title
        await pilot.press("ctrl+s")
        assert "●" not in app.title
        assert "Saved" in status_text(pilot)
        edited = screen_of(pilot).document.grid.copy()
    reloaded = load_map(target)
    assert reloaded == edited and reloaded.start == (30, 3)
    assert reloaded.comments == load_map(MAPS_DIR / "room.txt").comments
    async with app_on(target).run_test(size=SIZE) as pilot:
        assert screen_of(pilot).document.grid == edited
        assert view_of(pilot).cursor == (30, 3)


async def test_a_failing_write_leaves_the_old_file_intact(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "map.txt"
    target.write_text("; mine\n....\n.S..\n")
    before = target.read_bytes()

    def disk_full(src: object, dst: object) -> None:
        raise OSError(28, "No space left on device")

    app = app_on(target)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space")
        monkeypatch.setattr(os, "replace", disk_full)
        await pilot.press("ctrl+s")
        assert target.read_bytes() == before
        assert sorted(p.name for p in tmp_path.iterdir()) == ["map.txt"]
        assert "Not saved: No space left on device" in status_text(pilot)
        assert "●" in app.title  # still unsaved
        monkeypatch.undo()
        await pilot.press("ctrl+s")
        assert "●" not in app.title
    assert target.read_bytes() != before


async def test_save_as_asks_for_a_path_and_confirms_replacing(tmp_path: Path) -> None:
    app = app_on(Grid.blank(5, 3))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space", "ctrl+s")  # untitled: ctrl+s asks where
        dialog = pilot.app.screen
        path_input = dialog.query_one("#path")
        path_input.value = str(tmp_path / "missing-folder" / "a.txt")
        await pilot.press("enter")
        assert "no folder" in str(dialog.query_one(".dialog-error").render())
        existing = tmp_path / "taken.map"
        existing.write_text("x")
        path_input.value = str(existing)
        await pilot.press("enter")
        assert "exists" in str(dialog.query_one(".dialog-error").render())
        assert existing.read_text() == "x"
        await pilot.press("enter")
        await pilot.pause()
        assert pilot.app.screen is screen_of(pilot)
        assert load_map(existing).blocked.sum() == 1  # a MovingAI map, by its suffix
        assert app.title.startswith("taken.map")


async def test_quit_with_unsaved_changes_asks_first(tmp_path: Path) -> None:
    target = tmp_path / "m.txt"
    app = app_on(Grid.blank(4, 4), target)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space", "ctrl+q")
        assert isinstance(pilot.app.screen, UnsavedChangesDialog)
        await pilot.press("escape")  # cancel: nothing happens
        assert pilot.app.screen is screen_of(pilot)
        assert app.return_code is None
        await pilot.press("ctrl+q")
        await pilot.click("#save")
        await pilot.pause()
        assert app.return_code == 0
    assert load_map(target).blocked.sum() == 1


async def test_quit_can_discard_and_quits_at_once_when_saved(tmp_path: Path) -> None:
    target = tmp_path / "m.txt"
    app = app_on(Grid.blank(4, 4), target)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space", "ctrl+q")
        await pilot.press("d")
        await pilot.pause()
        assert app.return_code == 0
    assert not target.exists()
    clean = app_on(Grid.blank(4, 4))
    async with clean.run_test(size=SIZE) as pilot:
        await pilot.press("ctrl+q")
        await pilot.pause()
        assert clean.return_code == 0


async def test_new_map_asks_about_unsaved_changes_then_for_a_size() -> None:
    app = app_on(Grid.blank(4, 4))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space", "ctrl+n")
        assert isinstance(pilot.app.screen, UnsavedChangesDialog)
        await pilot.press("d")
        await pilot.pause()
        dialog = pilot.app.screen
        dialog.query_one("#width").value = "12"
        dialog.query_one("#height").value = "7"
        await pilot.press("enter")
        await pilot.pause()
        doc = screen_of(pilot).document
        assert doc.grid.size == (12, 7) and not doc.grid.blocked.any() and doc.path is None
        assert app.title.startswith("untitled")


def test_missing_file_opens_a_blank_map_to_be_saved_there(tmp_path: Path) -> None:
    doc = MapDocument.open(tmp_path / "new.txt")
    assert doc.grid.size == DEFAULT_SIZE and doc.path == tmp_path / "new.txt"
    assert not doc.dirty
    assert MapDocument.open(None).path is None


def test_a_bad_file_is_one_line_and_exit_2_before_the_app_starts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.txt"
    bad.write_text("....\n..x.\n")
    assert main([str(bad)]) == 2
    err = capsys.readouterr().err
    assert err == f"ccpp-tui: {bad}:2:3: found 'x', expected '.', '#' or 'S'\n"
    assert main([str(tmp_path / "no-folder" / "m.txt")]) == 2
    assert "no folder" in capsys.readouterr().err


async def test_a_file_name_that_looks_like_markup_is_shown_as_it_is(tmp_path: Path) -> None:
    # The status line used to read its messages as markup: "Saved ...[/b].txt"
    # raised a MarkupError and closed the app.
    (tmp_path / "maps[").mkdir()
    target = tmp_path / "maps[" / "b]room[dim].txt"  # its path holds "[/b]" and "[dim]"
    target.write_bytes((MAPS_DIR / "room.txt").read_bytes())
    app = app_on(target)
    async with app.run_test(size=SIZE) as pilot:
        view_of(pilot).cursor = (5, 5)
        await pilot.press("space", "ctrl+s")
        await pilot.pause()
        assert app.is_running
        assert "b]room[dim].txt" in status_text(pilot)
    assert load_map(target).blocked[5, 5]
