"""Pilot tests: a save never ends the app, keeps any comment, and writes through symlinks.

Issue 14, defects 1 and 12: a save that fails is a message and the edit stays;
the quit dialog's Save does the same.
"""

from __future__ import annotations

import os
from pathlib import Path

from ccpp_tui.maps.load import load_map
from ccpp_tui.ui.screens.confirm import ChangedOnDiskDialog, UnsavedChangesDialog
from tests.ui.helpers import SIZE, app_on, screen_of, status_text, until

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


def small_map(folder: Path) -> Path:
    """``m.txt``, a 4 x 2 map with its start, to edit and save."""
    target = folder / "m.txt"
    target.write_text("....\n.S..\n")
    return target


async def test_a_refused_save_is_a_message_and_the_edit_stays(tmp_path: Path) -> None:
    target = small_map(tmp_path)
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


async def test_a_save_asks_before_replacing_what_another_program_wrote(tmp_path: Path) -> None:
    """Issue 23, item 18: a save once replaced, without a word, what another program
    had written to the map since it was opened.  Here the other program's map is even
    the same size, so only its modification time tells."""
    target = small_map(tmp_path)
    app = app_on(target)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space")  # an obstacle at the cursor
        theirs = "....\n..S.\n"
        target.write_text(theirs)
        await pilot.press("ctrl+s")
        await until(pilot, lambda: isinstance(pilot.app.screen, ChangedOnDiskDialog))
        await pilot.press("escape")  # keep theirs
        await until(pilot, lambda: pilot.app.screen is screen_of(pilot))
        assert target.read_text() == theirs
        assert screen_of(pilot).document.dirty
        assert "Not saved: m.txt changed on disk" in status_text(pilot)
        await pilot.press("ctrl+s")
        await until(pilot, lambda: isinstance(pilot.app.screen, ChangedOnDiskDialog))
        await pilot.click("#yes")
        await until(pilot, lambda: not screen_of(pilot).document.dirty)
        assert load_map(target).blocked.sum() == 1
        # Its own save is no change: the next one asks nothing.
        await pilot.press("space", "ctrl+s")
        await until(pilot, lambda: not screen_of(pilot).document.dirty)
        assert pilot.app.screen is screen_of(pilot)


async def test_the_quit_dialogs_save_asks_too_and_quits_once_replaced(tmp_path: Path) -> None:
    target = small_map(tmp_path)
    app = app_on(target)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space")
        target.write_text("........\n.S......\n")
        await pilot.press("ctrl+q")
        assert isinstance(pilot.app.screen, UnsavedChangesDialog)
        await pilot.press("s")
        await until(pilot, lambda: isinstance(pilot.app.screen, ChangedOnDiskDialog))
        assert app.return_code is None
        await pilot.click("#yes")
        await until(pilot, lambda: app.return_code == 0)
    assert load_map(target).size == (4, 2)


async def test_a_map_made_where_a_new_one_would_be_saved_is_asked_about(tmp_path: Path) -> None:
    target = tmp_path / "new.txt"
    app = app_on(target)  # no file yet: a blank map to be saved there
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space")
        target.write_text("..\n.S\n")  # another program makes the file meanwhile
        await pilot.press("ctrl+s")
        await until(pilot, lambda: isinstance(pilot.app.screen, ChangedOnDiskDialog))
        await pilot.press("escape")
        await until(pilot, lambda: pilot.app.screen is screen_of(pilot))
    assert target.read_text() == "..\n.S\n"
