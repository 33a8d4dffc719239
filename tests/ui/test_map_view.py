"""Pilot tests of the map view: what it draws, where, and the messages it posts."""

from __future__ import annotations

from pathlib import Path

from textual.app import App, ComposeResult

from ccpp_tui.grid import Grid
from ccpp_tui.maps import load_map
from ccpp_tui.planner import CoveragePlanner
from ccpp_tui.ui.widgets.legend import PLAN_KEYS, Legend
from ccpp_tui.ui.widgets.map_view import COST_ZOOM, ZOOM_WIDTHS, Layer, MapView

MAPS = Path(__file__).resolve().parents[2] / "maps"


class MapApp(App[None]):
    """A tiny host for one map view filling the screen."""

    CSS = "MapView { width: 1fr; height: 1fr; }"

    def __init__(self, grid: Grid) -> None:
        super().__init__()
        self.grid = grid

    def compose(self) -> ComposeResult:
        yield MapView(self.grid)


def screen_lines(view: MapView) -> list[str]:
    """The text of every line the view shows now."""
    return [view.render_line(y).text for y in range(view.size.height)]


def fig11() -> Grid:
    return load_map(MAPS / "paper-fig11.txt")


async def test_y_up_orientation_and_compact_glyphs() -> None:
    grid = Grid.from_rows(["#...", "....", "S..#"])
    async with MapApp(grid).run_test(size=(20, 6)) as pilot:
        view = pilot.app.query_one(MapView)
        view.zoom = 0
        view.cursor = (1, 1)
        await pilot.pause()
        lines = screen_lines(view)
        # The top screen line is the map's top row, y = height - 1.
        assert lines[0].startswith(" ···")
        assert lines[1].startswith("····")
        assert lines[2].startswith("S·· ")
        assert view.cell_look((0, 2))[0] == " "
        assert view.cell_look((3, 0))[0] == " "


async def test_zoom_widths_and_virtual_size() -> None:
    grid = Grid.blank(7, 3)
    async with MapApp(grid).run_test(size=(40, 6)) as pilot:
        view = pilot.app.query_one(MapView)
        for zoom, width in enumerate(ZOOM_WIDTHS):
            view.zoom = zoom
            await pilot.pause()
            assert view.cell_width == width
            assert view.virtual_size.width == 7 * width
            assert len(view.row_text(0)) == 7 * width
        view.zoom_in()
        assert view.zoom == len(ZOOM_WIDTHS) - 1
        view.zoom = 0
        view.zoom_out()
        assert view.zoom == 0


async def test_cost_zoom_shows_the_planners_costs_after_steps_and_back() -> None:
    grid = fig11()
    async with MapApp(grid).run_test(size=(40, 8)) as pilot:
        view = pilot.app.query_one(MapView)
        planner = CoveragePlanner(grid)
        view.show_planner(planner)
        view.zoom = COST_ZOOM
        moves = [planner.step() for _ in range(12)]
        for move in moves:
            view.follow_move(move)
        for _ in range(5):
            view.undo_move(planner.step_back())
        await pilot.pause()
        lines = screen_lines(view)
        for y in range(grid.height):
            line = lines[grid.height - 1 - y]
            for x in range(grid.width):
                shown = line[3 * x + 1]
                cost = planner.cost(x, y)
                assert shown == ("∞" if cost is None else str(cost)), (x, y)


class LegendApp(App[None]):
    def compose(self) -> ComposeResult:
        view = MapView(fig11())
        yield view
        yield Legend(view, PLAN_KEYS)


async def test_legend_lists_the_mode_entries_in_the_maps_colours() -> None:
    async with LegendApp().run_test(size=(60, 12)) as pilot:
        legend = pilot.app.query_one(Legend)
        view = pilot.app.query_one(MapView)
        text = legend.render()
        assert "revisited" in text.plain and "off the plan" not in text.plain
        covered = next(span for span in text.spans if text.plain[span.start] == "→")
        assert covered.style == view.get_component_rich_style("map-view--covered")


async def test_layers_draw_and_clear() -> None:
    grid = Grid.blank(6, 4)
    async with MapApp(grid).run_test(size=(20, 6)) as pilot:
        view = pilot.app.query_one(MapView)
        view.set_preview([(1, 1), (2, 1), (9, 9)])
        assert view.layer_cells(Layer.PREVIEW).sum() == 2
        preview = view.get_component_rich_style("map-view--preview")
        assert view.cell_look((1, 1))[1].bgcolor == preview.bgcolor
        view.set_preview(())
        assert not view.layer_cells(Layer.PREVIEW).any()
        assert view.cell_look((1, 1))[1].bgcolor != preview.bgcolor
