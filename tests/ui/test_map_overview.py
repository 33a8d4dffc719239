"""Pilot tests of the overview zoom: the whole map in the view, a glyph per block."""

from __future__ import annotations

import numpy as np

from ccpp_tui.maps.grid import Grid
from ccpp_tui.ui.drawing.look import Layer
from ccpp_tui.ui.widgets.map_view import OVERVIEW_ZOOM, ZOOM_WIDTHS, MapView
from tests.ui.helpers import SIZE, MapApp, app_on, screen_lines, settle, status_text, view_of


def glyph(view: MapView, cell: tuple[int, int]) -> str:
    """The character the overview shows for the block that holds ``cell``."""
    grid = view.grid
    assert grid is not None
    column, line = cell[0] // view.block, (grid.height - 1 - cell[1]) // view.block_height
    return view.render_line(line - view.scroll_offset.y).text[column - view.scroll_offset.x]


async def test_the_overview_fits_a_4096_map_and_shows_an_obstacles_block() -> None:
    grid = Grid.blank(4096, 4096)
    grid.blocked[1000, 3000] = True  # cell (3000, 1000)
    grid.start = (0, 0)
    async with app_on(grid).run_test(size=SIZE) as pilot:
        view = view_of(pilot)
        while view.zoom != OVERVIEW_ZOOM:
            await pilot.press("z")
        await pilot.pause()
        assert "overview" in status_text(pilot)
        width, height = view.scrollable_content_region.size
        assert view.virtual_size.width <= width and view.virtual_size.height <= height
        assert view.block * view.virtual_size.width >= 4096
        assert view.block_height * view.virtual_size.height >= 4096
        assert view.scroll_offset == (0, 0)
        assert glyph(view, (3000, 1000)) == " "  # the obstacle's solid block
        assert glyph(view, (2000, 2000)) == "·"  # free
        assert glyph(view, (0, 0)) == "S"
        # A frame of the whole overview with no strip cached draws every line.
        view.notify_style_update()
        assert len(screen_lines(view)) == view.size.height
        # The cursor moves by blocks; a click puts it on the block clicked.
        view.cursor = (2048, 2048)
        await pilot.press("right")
        assert view.cursor == (2048 + view.block, 2048)
        line = (4095 - 1000) // view.block_height
        gutter = view.styles.gutter
        offset = (gutter.left + 3000 // view.block, gutter.top + line)
        await pilot.click(MapView, offset=offset)
        await pilot.pause()
        assert view.cursor[0] // view.block == 3000 // view.block
        assert (4095 - view.cursor[1]) // view.block_height == line


async def test_the_overview_follows_edits_and_the_resize() -> None:
    grid = Grid.blank(487, 969)
    async with MapApp(grid).run_test(size=(60, 20)) as pilot:
        view = pilot.app.query_one(MapView)
        view.zoom = OVERVIEW_ZOOM
        await pilot.pause()
        block = view.block
        assert view.virtual_size.width <= view.size.width
        assert view.virtual_size.height <= view.size.height
        assert glyph(view, (100, 500)) == "·"
        grid.blocked[500, 100] = True
        view.refresh_cells([(100, 500)])
        await pilot.pause()
        assert glyph(view, (100, 500)) == " "
        await pilot.resize_terminal(120, 40)
        await pilot.pause()
        assert view.block < block
        assert view.virtual_size.height <= view.size.height
        assert glyph(view, (100, 500)) == " "


async def test_the_robots_block_shows_the_robot_over_everything() -> None:
    grid = Grid.blank(4096, 4096)
    grid.blocked[2000:2100, 1000:1100] = True
    async with MapApp(grid).run_test(size=(100, 40)) as pilot:
        view = pilot.app.query_one(MapView)
        view.zoom = OVERVIEW_ZOOM
        view.cursor = (0, 0)
        reported = np.zeros((4096, 4096), dtype=bool)
        reported[2000:2100, 1000:1100] = True
        view.set_layer(Layer.REPORTED, reported)
        view.set_robot((1050, 2050), "E")
        await pilot.pause()
        assert glyph(view, (1050, 2050)) == "►"
        text = view.cell_look((1050, 2050))[0]  # the cell itself, as at other zooms
        assert text == "►"
        view.set_robot((10, 10), "N")
        await pilot.pause()
        assert glyph(view, (10, 10)) == "▲"
        assert glyph(view, (1050, 2050)) != "►"


async def test_plan_mode_runs_at_the_overview() -> None:
    grid = Grid.blank(300, 200)
    grid.start = (0, 0)
    async with app_on(grid).run_test(size=SIZE) as pilot:
        view = view_of(pilot)
        view.zoom = OVERVIEW_ZOOM
        await pilot.press("f3")
        await settle(pilot)
        await pilot.press("end")
        await settle(pilot)
        trail = view.trail
        assert trail is not None and trail.position is not None
        assert glyph(view, trail.position) in "●▲▼►◄"
        assert len(ZOOM_WIDTHS) == OVERVIEW_ZOOM + 1


async def test_the_overview_keeps_the_maps_shape() -> None:
    """A glyph is b cells across and 2b down, as a character is twice as tall as it is
    wide: a 199x114 map (office_a_furnitures) looks wider than tall, as it is."""
    grid = Grid.blank(199, 114)
    async with MapApp(grid).run_test(size=(80, 24)) as pilot:
        view = pilot.app.query_one(MapView)
        view.zoom = OVERVIEW_ZOOM
        await pilot.pause()
        assert view.block_height == 2 * view.block
        columns, lines = view.virtual_size
        assert columns <= view.size.width and lines <= view.size.height
        # On screen a line is about two columns tall: the drawn shape's ratio is the map's.
        drawn = columns / (2 * lines)
        assert abs(drawn - 199 / 114) / (199 / 114) < 0.2, (columns, lines)
        view.cursor = (100, 100)
        view.move_cursor(1, -1)  # a block across is b cells, a block down 2b
        assert view.cursor == (100 + view.block, 100 - 2 * view.block)
