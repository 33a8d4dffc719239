"""Pilot tests of an imported occupancy map in the app: open, save elsewhere, export by name."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from ccpp_tui.errors import MapError
from ccpp_tui.maps.document import EditRefused, MapDocument
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.maps.occupancy import ImportSettings
from ccpp_tui.ui.app import CcppApp
from ccpp_tui.ui.widgets.side_panel import PlanPanel
from tests.maps.helpers import write_map_yaml, write_pgm
from tests.ui.helpers import (
    SIZE,
    enter_plan_mode,
    panel_text,
    screen_of,
    status_text,
    told,
    until,
)


def imported(tmp_path: Path) -> tuple[Path, MapDocument]:
    grey = np.full((20, 40), 254, dtype=np.uint8)
    grey[5:10, 10:20] = 0
    write_pgm(tmp_path / "lab.pgm", grey)
    yaml_path = write_map_yaml(tmp_path, "lab.pgm", name="lab.yaml", origin=[1.0, 2.0, 0.0])
    return yaml_path, MapDocument.open(yaml_path, ImportSettings(cell_size=0.2))


async def test_an_imported_map_saves_as_text_and_never_over_the_yaml(tmp_path: Path) -> None:
    yaml_path, document = imported(tmp_path)
    before = yaml_path.read_bytes(), (tmp_path / "lab.pgm").read_bytes()
    assert document.path is None and document.name == "lab.yaml (imported)"
    app = CcppApp(document)
    shown = told(app)
    async with app.run_test(size=SIZE) as pilot:
        assert "lab.yaml (imported)" in app.title
        await pilot.press("ctrl+s")  # no file of its own yet: asks, suggesting lab.txt
        path_input = pilot.app.screen.query_one("#path")
        assert path_input.value.endswith("lab.txt")
        path_input.value = str(yaml_path)
        await pilot.press("enter", "enter")  # it exists: enter again to replace it
        await pilot.pause()
        assert "ROS map YAML and images are only read" in status_text(pilot)
        assert (yaml_path.read_bytes(), (tmp_path / "lab.pgm").read_bytes()) == before
        await pilot.press("ctrl+s")
        pilot.app.screen.query_one("#path").value = str(tmp_path / "lab.txt")
        await pilot.press("enter")
        await pilot.pause()
        assert "Saved" in status_text(pilot)
        assert any("keep no metric frame" in str(n.message) for n in shown)
    saved = load_map(tmp_path / "lab.txt")
    assert saved == document.grid and saved.frame is None


async def test_plan_mode_exports_the_new_formats_by_name(tmp_path: Path) -> None:
    yaml_path, document = imported(tmp_path)
    async with CcppApp(document).run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        session = screen_of(pilot).session
        assert session is not None
        moves = len(session.plan.path)
        kinds = [kind.value for kind in session.plan.kinds]
        for name in ("lab.waypoints.csv", "path.yaml", "lab.png", "lab.geojson"):
            await pilot.press("ctrl+e")
            pilot.app.screen.query_one("#path").value = str(tmp_path / name)
            await pilot.press("enter")
            # An export is a job: with the edge passes to plan, it can take a moment.
            await until(pilot, lambda name=name: f"to {tmp_path / name}" in status_text(pilot))
        await pilot.press("ctrl+e")
        dialog = pilot.app.screen
        dialog.query_one("#path").value = str(yaml_path)
        await pilot.press("enter")  # refused before asking to replace it: the dialog stays
        await pilot.pause()
        assert pilot.app.screen is dialog
        assert "the map being planned" in str(dialog.query_one(".dialog-error").render())
    rows = list(csv.reader((tmp_path / "lab.waypoints.csv").open()))
    # The cell poses, and the edge passes of the imported map between them; a backtrack's
    # cells may be a straight link's instead.
    cell_rows = [row for row in rows[1:] if row[3] not in ("link", "edge", "pocket")]
    greedy = [row for row in cell_rows if row[3] != "backtrack"]
    assert len(greedy) == sum(kind != "backtrack" for kind in kinds)
    assert len(cell_rows) <= moves < len(rows) - 1
    assert float(rows[1][0]) == 1.0 + (document.grid.effective_start[0] + 0.5) * 0.2  # type: ignore[index]
    assert len(yaml.safe_load((tmp_path / "path.yaml").read_text())["poses"]) == len(rows) - 1
    with Image.open(tmp_path / "lab.png") as picture:
        assert picture.width > 20 * 30
    assert yaml_path.read_text().startswith("image: lab.pgm")


def test_no_map_is_saved_or_made_under_an_import_only_name(tmp_path: Path) -> None:
    document = MapDocument(Grid.blank(4, 3))
    for name in ("new.yaml", "new.png", "new.pgm"):
        with pytest.raises(EditRefused, match="saved as text"):
            document.save(tmp_path / name)
        with pytest.raises(MapError, match=r"new maps are \.txt or \.map files"):
            MapDocument.open(tmp_path / name)
    assert list(tmp_path.iterdir()) == []


async def test_the_plan_panel_shows_the_floor_the_whole_metric_path_sweeps(
    tmp_path: Path,
) -> None:
    _, document = imported(tmp_path)
    async with CcppApp(document).run_test(size=SIZE) as pilot:
        screen, session = await enter_plan_mode(pilot)
        panel = screen.query_one("#plan-panel", PlanPanel)
        await until(pilot, lambda: "Floor swept" in panel_text(panel))
        assert session.floor_covered is not None and 0.9 < session.floor_covered <= 1
        assert f"{session.floor_covered:.1%} (whole path)" in panel_text(panel)


async def test_the_plan_panel_of_a_text_map_has_no_floor(maps_dir: Path) -> None:
    document = MapDocument.open(maps_dir / "room.txt")
    async with CcppApp(document).run_test(size=SIZE) as pilot:
        screen, session = await enter_plan_mode(pilot)
        panel = screen.query_one("#plan-panel", PlanPanel)
        await until(pilot, lambda: "Coverage" in panel_text(panel))
        assert session.floor_covered is None and "Floor swept" not in panel_text(panel)
