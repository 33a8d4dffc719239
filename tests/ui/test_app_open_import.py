"""ctrl+o on an image or a ROS map's PGM: the import settings are in the dialog."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from textual.widgets import Input, Select

from ccpp_tui.maps.document import MapDocument
from ccpp_tui.maps.occupancy import ImportSettings
from ccpp_tui.ui.app import CcppApp
from ccpp_tui.ui.screens.open_map import OpenMapDialog, PathSuggester
from tests.helpers import MAPS_DIR
from tests.maps.helpers import write_map_yaml, write_pgm
from tests.ui.helpers import app_on, screen_of, until


def error_of(dialog: OpenMapDialog) -> str:
    return " ".join(str(dialog.query_one(".dialog-error").render()).split())


async def open_dialog(pilot, path: Path) -> OpenMapDialog:  # type: ignore[no-untyped-def]
    await pilot.press("ctrl+o")
    await until(pilot, lambda: isinstance(pilot.app.screen, OpenMapDialog))
    dialog = pilot.app.screen
    assert isinstance(dialog, OpenMapDialog)
    dialog.query_one("#path", Input).value = str(path)
    return dialog


async def test_an_image_opens_with_the_resolution_typed_in_the_dialog(tmp_path: Path) -> None:
    image = write_pgm(tmp_path / "hall.pgm", np.full((40, 60), 254, dtype=np.uint8))
    async with app_on(MAPS_DIR / "room.txt").run_test(size=(80, 24)) as pilot:
        dialog = await open_dialog(pilot, image)
        await pilot.press("enter")
        await until(pilot, lambda: "resolution" in error_of(dialog))
        assert pilot.app.screen is dialog
        assert "hall.pgm is an image: give its resolution" in error_of(dialog)
        dialog.query_one("#resolution", Input).value = "0.1"
        dialog.query_one("#cell-size", Input).value = "0.5"
        dialog.query_one("#path", Input).focus()
        await pilot.press("enter")
        screen = screen_of(pilot)
        await until(pilot, lambda: screen.document.imported_from == image)
        # 60 x 40 pixels of 0.1 m: 6 x 4 m, in 0.5 m cells.
        assert screen.document.grid.size == (12, 8)
        assert screen.document.import_settings == ImportSettings(cell_size=0.5, resolution=0.1)


async def test_a_pgm_with_its_yaml_beside_points_to_the_yaml(tmp_path: Path) -> None:
    image = write_pgm(tmp_path / "depot.pgm", np.full((40, 60), 254, dtype=np.uint8))
    write_map_yaml(tmp_path, "depot.pgm", "depot.yaml")
    assert await PathSuggester().get_suggestion(f"{tmp_path}/dep") == f"{tmp_path}/depot.yaml"
    async with app_on(MAPS_DIR / "room.txt").run_test(size=(80, 24)) as pilot:
        dialog = await open_dialog(pilot, image)
        await pilot.press("enter")
        await until(pilot, lambda: "depot.yaml" in error_of(dialog))
        assert "open depot.yaml" in error_of(dialog)


async def test_the_dialog_starts_with_the_command_lines_import_settings(tmp_path: Path) -> None:
    settings = ImportSettings(cell_size=0.3, robot_radius=0.2, resolution=0.05, unknown_free=True)
    document = MapDocument.open(MAPS_DIR / "room.txt", settings)
    async with CcppApp(document).run_test(size=(80, 24)) as pilot:
        dialog = await open_dialog(pilot, MAPS_DIR / "room.txt")
        assert dialog.query_one("#cell-size", Input).value == "0.3"
        assert dialog.query_one("#radius", Input).value == "0.2"
        assert dialog.query_one("#resolution", Input).value == "0.05"
        assert dialog.query_one("#unknown", Select).value is True
        # The Open button is on screen at 80x24.
        ok = dialog.query_one("#ok")
        assert ok.region.bottom <= 24 and ok.region.height > 0
        dialog.query_one("#cell-size", Input).value = "-1"
        dialog.query_one("#path", Input).focus()
        await pilot.press("enter")
        await until(pilot, lambda: "cell size" in error_of(dialog))
        assert pilot.app.screen is dialog
