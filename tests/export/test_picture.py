"""The PNG picture of a plan: its size, its colours where the map says, its legend."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from ccpp_tui.cli import main
from ccpp_tui.export.picture import (
    BACKTRACK,
    GREEDY,
    OBSTACLE,
    START,
    UNREACHABLE,
    auto_px_per_cell,
    picture_bytes,
    render_plan,
)
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner.ccost import plan_coverage
from tests.helpers import MAPS_DIR


def colour_at(image: Image.Image, grid: Grid, cell: tuple[int, int], scale: int) -> tuple:
    """The picture's colour at a cell's corner pixel (away from lines and arrows)."""
    margin = (image.width - grid.width * scale) // 2 if image.width > grid.width * scale else 0
    x = margin + cell[0] * scale + 1
    y = margin + (grid.height - 1 - cell[1]) * scale + 1
    return image.getpixel((x, y))


def test_auto_scale_for_small_and_huge_maps() -> None:
    assert auto_px_per_cell(5, 5) == 48
    assert auto_px_per_cell(40, 20) == 30
    assert auto_px_per_cell(4096, 4096) == 1


def test_figure_11_picture_shows_obstacles_path_start_and_backtracking() -> None:
    grid = load_map(MAPS_DIR / "paper-fig11.txt")
    plan = plan_coverage(grid, grid.effective_start)
    image = render_plan(plan, grid, title="fig11")
    scale = 48
    pixels = np.asarray(image)
    margin = 13  # font 13 for a picture this small
    map_part = pixels[margin : margin + 5 * scale, margin : margin + 5 * scale]
    colours = {tuple(c) for c in map_part.reshape(-1, 3).tolist()}
    assert {GREEDY, BACKTRACK, START, OBSTACLE} <= colours
    assert image.height > 5 * scale + 2 * margin  # the legend below the map
    ox, oy = grid.effective_start
    cx = margin + ox * scale + scale // 2
    cy = margin + (grid.height - 1 - oy) * scale + scale // 2
    assert image.getpixel((cx, cy)) == START


def test_unreachable_cells_are_tinted() -> None:
    grid = Grid.from_rows(["S.#..", "..#.."])
    plan = plan_coverage(grid, (0, 0))
    assert plan.unreachable
    pixels = np.asarray(render_plan(plan, grid, px_per_cell=20))
    assert (pixels.reshape(-1, 3) == UNREACHABLE).all(axis=1).any()


def test_a_4096_map_draws_a_pixel_a_cell(tmp_path: Path) -> None:
    blocked = np.zeros((4096, 4096), dtype=bool)
    blocked[:, 1:] = True  # one free column keeps the plan short
    grid = Grid(blocked)
    plan = plan_coverage(grid, (0, 0))
    data = picture_bytes(plan, grid)
    image = Image.open(io.BytesIO(data))
    assert image.width >= 4096 and image.height > 4096
    assert data[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_picture_too_large_is_one_line_that_says_expected_once_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "room.png"
    csv = tmp_path / "room.csv"
    room = str(MAPS_DIR / "room.txt")
    assert main(["plan", room, "--csv", str(csv), "--png", str(out), "--px-per-cell", "500"]) == 2
    assert capsys.readouterr().err == (
        "ccpp-tui: --px-per-cell: found 500, expected 1 to 409 pixels a cell for a 40x20 map"
        " (pictures up to 16384 pixels a side)\n"
    )
    assert not out.exists() and not csv.exists()
