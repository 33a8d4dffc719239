"""Pilot tests: a save never ends the app, keeps any comment, and writes through symlinks.

Issue 14, defects 1 and 12: a save that fails is a message and the edit stays;
the quit dialog's Save does the same.
"""

from __future__ import annotations

import os
from pathlib import Path

from ccpp_tui.maps.load import load_map
from ccpp_tui.ui.screens.confirm import UnsavedChangesDialog
from tests.ui.helpers import SIZE, app_on, screen_of, status_text

CAFE = "; café ☕\n....\n.S..\n"


async def test_saving_a_map_with_a_non_ascii_comment_keeps_it_as_utf8(tmp_path: Path) -> None:
    target = tmp_path / "k.txt"
    target.write_text(CAFE, encoding="utf-8")
    app = app_on(target)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space", "ctrl+s")
        await pilot.pause()
        assert app.return_code is None  # still running
        assert "Saved" in status_text(pilot)
        assert not screen_of(pilot).document.dirty
    assert target.read_text(encoding="utf-8").startswith("; café ☕\n")
    assert load_map(target).blocked.sum() == 1


async def test_the_quit_dialogs_save_keeps_a_non_ascii_comment_then_quits(tmp_path: Path) -> None:
    target = tmp_path / "k.txt"
    target.write_text(CAFE, encoding="utf-8")
    app = app_on(target)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space", "ctrl+q")
        assert isinstance(pilot.app.screen, UnsavedChangesDialog)
        await pilot.press("s")
        await pilot.pause()
        assert app.return_code == 0
    assert load_map(target).comments == [" café ☕"]
    assert load_map(target).blocked.sum() == 1


async def test_a_refused_save_is_a_message_and_the_edit_stays(tmp_path: Path) -> None:
    target = tmp_path / "m.txt"
    target.write_text("....\n.S..\n")
    app = app_on(target)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space")
        # Someone puts a FIFO where the map was: writing it would block or replace it.
        target.unlink()
        os.mkfifo(target)
        await pilot.press("ctrl+s")
        await pilot.pause()
        assert app.return_code is None
        assert "Not saved" in status_text(pilot) and "FIFO" in status_text(pilot)
        assert screen_of(pilot).document.dirty
        # The quit dialog's Save fails the same way: the app stays, with the edit.
        await pilot.press("ctrl+q")
        assert isinstance(pilot.app.screen, UnsavedChangesDialog)
        await pilot.press("s")
        await pilot.pause()
        assert app.return_code is None
        assert pilot.app.screen is screen_of(pilot)
        assert "Not saved" in status_text(pilot)
        assert screen_of(pilot).document.dirty
        # Once the file is a file again, the same edit saves.
        target.unlink()
        await pilot.press("ctrl+s")
        await pilot.pause()
        assert not screen_of(pilot).document.dirty
    assert load_map(target).blocked.sum() == 1


async def test_saving_a_map_opened_through_a_symlink_updates_the_real_file(
    tmp_path: Path,
) -> None:
    real = tmp_path / "real.txt"
    real.write_text("....\n.S..\n")
    link = tmp_path / "link.txt"
    link.symlink_to(real.name)
    app = app_on(link)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space", "ctrl+s")
        await pilot.pause()
        assert "Saved" in status_text(pilot)
    assert link.is_symlink()
    assert load_map(real).blocked.sum() == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.txt", "real.txt"]
