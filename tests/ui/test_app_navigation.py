"""Moving around a big map: pages, row ends, go to a cell; and the start from the command line."""

from __future__ import annotations

import os
import threading
from pathlib import Path

import numpy as np
import pytest
from textual.pilot import Pilot
from textual.widgets import Input

from ccpp_tui.errors import MapError
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.ui.screens.go_to import GoToDialog
from ccpp_tui.ui.screens.open_map import OpenMapDialog
from tests.helpers import MAPS_DIR
from tests.maps.helpers import write_map_yaml, write_pgm
from tests.ui.helpers import (
    SIZE,
    app_on,
    enter_plan_mode,
    screen_of,
    settle,
    until,
    view_of,
)


async def test_pages_row_ends_and_go_to_in_edit_mode() -> None:
    async with app_on(Grid.blank(500, 400)).run_test(size=SIZE) as pilot:
        view = view_of(pilot)
        view.cursor = (10, 10)
        await pilot.press("pageup")
        page = view.cursor[1] - 10
        assert page >= 10
        await pilot.press("pagedown")
        assert view.cursor == (10, 10)
        await pilot.press("end")
        assert view.cursor == (499, 10)
        await pilot.press("home")
        assert view.cursor == (0, 10)
        await pilot.press("g")
        dialog = pilot.app.screen
        assert isinstance(dialog, GoToDialog)
        field = dialog.query_one("#cell", Input)
        field.value = "700,3"
        await pilot.press("enter")
        assert pilot.app.screen is dialog  # outside the map: it says so and stays
        assert "outside" in str(dialog.query_one(".dialog-error").render())
        field.value = "321,300"
        await pilot.press("enter")
        await pilot.pause()
        assert view.cursor == (321, 300)
        # The cell is on screen: the view scrolled to it.
        top = view.grid.height - 1 - view.scroll_offset.y  # type: ignore[union-attr]
        assert top - view.size.height < 300 <= top


async def test_go_to_in_plan_and_monitor_mode() -> None:
    async with app_on(MAPS_DIR / "room.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        await pilot.press("g")
        pilot.app.screen.query_one("#cell", Input).value = "20,5"
        await pilot.press("enter")
        await pilot.pause()
        assert view_of(pilot).cursor == (20, 5)
        await pilot.press("f4")
        await settle(pilot)
        await pilot.press("ctrl+g")
        pilot.app.screen.query_one("#cell", Input).value = "3,4"
        await pilot.press("enter")
        await pilot.pause()
        assert screen_of(pilot).monitor_panel.view.cursor == (3, 4)


async def test_start_from_the_command_line_is_where_plan_and_cursor_begin() -> None:
    from ccpp_tui.cli import build_app_parser
    from ccpp_tui.commands.launch import app_from

    args = build_app_parser().parse_args([str(MAPS_DIR / "room.txt"), "--start", "5,3"])
    app = app_from(args)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        screen = screen_of(pilot)
        assert view_of(pilot).cursor == (5, 3)
        assert screen.document.grid.start == (5, 3)
        assert not screen.document.dirty  # nothing to save: the file is as it was
        await enter_plan_mode(pilot)
        assert screen.session is not None and screen.session.key.start == (5, 3)
        assert screen.session.plan.path[0] == (5, 3)


async def test_ctrl_o_asks_about_unsaved_edits_then_opens_another_map(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from ccpp_tui.ui.screens.confirm import UnsavedChangesDialog

    bad = tmp_path / "bad.txt"
    bad.write_text("..x..\n")
    async with app_on(MAPS_DIR / "paper-fig11.txt").run_test(size=SIZE) as pilot:
        screen = screen_of(pilot)
        await enter_plan_mode(pilot)
        await pilot.press("f2", "space")  # an unsaved edit
        assert screen.document.dirty
        await pilot.press("ctrl+o")
        await pilot.pause()
        assert isinstance(pilot.app.screen, UnsavedChangesDialog)
        await pilot.click("#discard")
        await pilot.pause()
        dialog = pilot.app.screen
        assert isinstance(dialog, OpenMapDialog)
        field = dialog.query_one("#path", Input)
        field.value = str(bad)
        await pilot.press("enter")
        await until(pilot, lambda: dialog.importing is None)
        assert pilot.app.screen is dialog  # a bad map is reported here
        assert "bad.txt" in str(dialog.query_one(".dialog-error").render())
        field.value = str(MAPS_DIR / "room.txt")
        await pilot.press("enter")
        await until(pilot, lambda: pilot.app.screen is not dialog)
        assert screen.document.name == "room.txt" and not screen.document.dirty
        assert screen.view.grid is screen.document.grid and screen.session is None
        await enter_plan_mode(pilot)
        assert screen.session.grid.size == (40, 20)  # type: ignore[union-attr]


async def ask_the_dialog_for(pilot: Pilot, path: Path) -> OpenMapDialog:
    """ctrl+o, the path typed in, enter; the dialog, reading the map in its worker."""
    await pilot.press("ctrl+o")
    await pilot.pause()
    dialog = pilot.app.screen
    assert isinstance(dialog, OpenMapDialog)
    dialog.query_one("#path", Input).value = str(path)
    await pilot.press("enter")
    return dialog


async def open_through_the_dialog(pilot: Pilot, path: Path) -> OpenMapDialog:
    """:func:`ask_the_dialog_for` ``path``, once read; the dialog (open if the map was refused)."""
    dialog = await ask_the_dialog_for(pilot, path)
    await until(pilot, lambda: dialog.importing is None)
    await pilot.pause()
    return dialog


async def test_the_open_dialog_shows_a_bad_map_yaml_as_the_command_line_does(
    tmp_path: Path,
) -> None:
    write_pgm(tmp_path / "room.pgm", np.full((20, 20), 254, dtype=np.uint8))
    path = write_map_yaml(tmp_path, "room.pgm")
    path.write_text(path.read_text() + "resolution: 0.2\n")
    shown = await the_dialog_shows_the_load_error(path)
    assert "found a second 'resolution' key" in shown


async def the_dialog_shows_the_load_error(path: Path) -> str:
    """Open ``path`` through the dialog; assert it shows what ``load_map`` raises; that text."""
    with pytest.raises(MapError) as caught:
        load_map(path)
    async with app_on(MAPS_DIR / "room.txt").run_test(size=SIZE) as pilot:
        dialog = await open_through_the_dialog(pilot, path)
        assert pilot.app.screen is dialog
        shown = str(dialog.query_one(".dialog-error").render())
        assert " ".join(shown.split()) == str(caught.value)
        return shown


async def test_the_path_completes_from_the_files() -> None:
    from ccpp_tui.ui.screens.open_map import PathSuggester

    suggester = PathSuggester()
    folder = str(MAPS_DIR)
    assert await suggester.get_suggestion(f"{folder}/ro") == f"{folder}/room.txt"
    assert await suggester.get_suggestion(f"{folder}/nothing-like-this") is None


async def test_the_open_dialog_imports_with_the_settings_the_app_was_started_with(
    tmp_path: Path,
) -> None:
    """`ccpp-tui first.yaml --cell-size 0.5`, then ctrl+o on another YAML: 0.5 m cells
    again (not the default 0.25 m), and an import warning shows in the status line."""
    from ccpp_tui.maps.document import MapDocument
    from ccpp_tui.maps.occupancy import ImportSettings
    from ccpp_tui.ui.app import CcppApp

    grey = np.full((40, 60), 254, dtype=np.uint8)  # 6 x 4 m at 0.1 m a pixel
    grey[:5, :5] = 205  # the saver's unknown: the trinary import warns of it
    write_pgm(tmp_path / "first.pgm", grey)
    write_pgm(tmp_path / "second.pgm", grey)
    first = write_map_yaml(tmp_path, "first.pgm", "first.yaml")
    second = write_map_yaml(tmp_path, "second.pgm", "second.yaml")
    settings = ImportSettings(cell_size=0.5)
    document = MapDocument.open(first, settings)
    assert document.grid.size == (12, 8)
    async with CcppApp(document).run_test(size=SIZE) as pilot:
        await open_through_the_dialog(pilot, second)
        screen = screen_of(pilot)
        assert screen.document.imported_from == second
        assert screen.document.grid.size == (12, 8)
        assert screen.document.import_settings == settings
        status = str(screen.query_one("#status-message").render())
        assert "Opened second.yaml" in status and "warning" in status


async def test_the_open_dialog_reads_in_a_worker_and_escape_stops_waiting(tmp_path: Path) -> None:
    """A FIFO waits for its writer (a large image takes seconds): the app keeps drawing,
    says what it waits for, and escape gives up on it, keeping the map it had."""
    fifo = tmp_path / "slow.txt"
    os.mkfifo(fifo)
    released = threading.Event()

    def write_when_released() -> None:
        released.wait(60)  # bounds a run where the app never came back to release it
        with fifo.open("w") as pipe:
            pipe.write("....\n.S..\n")

    writer = threading.Thread(target=write_when_released, daemon=True)
    writer.start()
    async with app_on(MAPS_DIR / "room.txt").run_test(size=SIZE) as pilot:
        screen = screen_of(pilot)
        before = screen.document
        dialog = await ask_the_dialog_for(pilot, fifo)

        def says(text: str) -> bool:
            return text in str(dialog.query_one(".dialog-error").render())

        await until(pilot, lambda: says("Opening slow.txt… (escape cancels)"), seconds=30)
        worker = dialog.importing
        assert worker is not None and not worker.is_finished
        await pilot.press("escape")
        await until(pilot, lambda: pilot.app.screen is screen)
        released.set()
        writer.join(30)
        await until(pilot, lambda: worker.is_finished)
        await pilot.pause()
        assert screen.document is before and screen.document.name == "room.txt"


@pytest.mark.parametrize("bomb", ["aliases", "depth"])
async def test_the_open_dialog_shows_a_yaml_bomb_in_one_line(tmp_path: Path, bomb: str) -> None:
    """An alias bomb once froze the app (its import ran on the UI thread) and a value
    500 deep crashed it with a RecursionError."""
    write_pgm(tmp_path / "room.pgm", np.full((20, 20), 254, dtype=np.uint8))
    lines = ['l0: &l0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    lines += [f"l{n}: &l{n} [" + ", ".join([f"*l{n - 1}"] * 9) + "]" for n in range(1, 9)]
    origin = "*l8" if bomb == "aliases" else "[" * 500 + "]" * 500
    path = write_map_yaml(tmp_path, "room.pgm", origin=origin)
    path.write_text("\n".join(lines) + "\n" + path.read_text())
    shown = await the_dialog_shows_the_load_error(path)
    assert "found values nested" in shown or "found more than 1,000 values" in shown
