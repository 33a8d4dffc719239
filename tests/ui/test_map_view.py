"""Pilot tests of the map view: what it draws, where, and the messages it posts."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
from textual.app import App, ComposeResult

from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner.ccost import CCostPlanner
from ccpp_tui.ui.widgets.legend import PLAN_SWATCHES, Legend
from ccpp_tui.ui.widgets.map_view import COST_ZOOM, ZOOM_WIDTHS, Layer, MapView
from tests.helpers import MAPS_DIR
from tests.ui.helpers import MapApp, screen_lines


def fig11() -> Grid:
    return load_map(MAPS_DIR / "paper-fig11.txt")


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
        planner = CCostPlanner(grid)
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
        yield Legend(view, PLAN_SWATCHES)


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


def visible_cells(view: MapView) -> tuple[range, range]:
    """The map columns and rows fully inside the scrollable window now."""
    grid = view.grid
    assert grid is not None
    width, height = view.scrollable_content_region.size
    scroll_x, scroll_y = view.scroll_offset
    cw = view.cell_width
    columns = range(-(-scroll_x // cw), (scroll_x + width) // cw)
    rows = range(grid.height - scroll_y - height, grid.height - scroll_y)
    return columns, rows


async def test_cursor_moves_stop_at_the_edge_and_stay_in_view() -> None:
    grid = Grid.blank(120, 90)
    app = MapApp(grid)
    messages = app.received
    async with app.run_test(size=(30, 12)) as pilot:
        view = app.query_one(MapView)
        await pilot.pause()
        assert view.cursor == (0, 0)  # the default start: lowest, then leftmost
        columns, rows = visible_cells(view)
        assert 0 in columns and 0 in rows
        for dx, dy in [(1, 0)] * 40 + [(0, 1)] * 30 + [(7, 5)] * 6 + [(-3, 0)] * 2:
            view.move_cursor(dx, dy)
            columns, rows = visible_cells(view)
            assert view.cursor[0] in columns and view.cursor[1] in rows, view.cursor
        assert view.cursor == (76, 60)
        for zoom in (COST_ZOOM, 0, 1):
            view.zoom = zoom
            await pilot.pause()
            columns, rows = visible_cells(view)
            assert view.cursor[0] in columns and view.cursor[1] in rows
            # Scrolled by whole cells: the left column is never a cut cell.
            assert view.scroll_offset.x % view.cell_width == 0
        view.move_cursor(1000, -1000)
        assert view.cursor == (119, 0)
        await pilot.pause()
        # Fully right, and after a one-character scroll (the wheel): whole cells.
        assert view.scroll_offset.x == view.max_scroll_x
        assert view.scroll_offset.x % view.cell_width == 0
        view.scroll_left(animate=False)
        await pilot.pause()
        assert view.scroll_offset.x == view.max_scroll_x - view.cell_width
        moved = [m.cell for m in messages if isinstance(m, MapView.CursorMoved)]
        assert moved[-1] == (119, 0) and (40, 30) in moved


async def test_clicks_and_fast_drags_map_to_cells_with_scrolling_and_zoom() -> None:
    grid = Grid.blank(80, 60)
    app = MapApp(grid)
    messages = app.received
    async with app.run_test(size=(40, 16)) as pilot:
        view = app.query_one(MapView)
        view.zoom = 1  # 2 characters a cell
        view.cursor = (30, 40)
        await pilot.pause()
        scroll_x, scroll_y = view.scroll_offset
        assert scroll_x > 0 and scroll_y > 0
        # Character column 9 of the window is cell (9 + scroll_x) // 2.
        x0 = (9 + scroll_x) // 2
        y0 = grid.height - 1 - (3 + scroll_y)
        await pilot.mouse_down(MapView, offset=(9, 3))
        await pilot.hover(MapView, offset=(21, 7))  # 6 cells right, 4 down in one event
        await pilot.mouse_up(MapView, offset=(21, 7))
        await pilot.pause()
        clicked = [m for m in messages if isinstance(m, MapView.CellClicked)]
        dragged = [m.cell for m in messages if isinstance(m, MapView.CellDragged)]
        ended = [m for m in messages if isinstance(m, MapView.DragEnded)]
        assert [(m.cell, m.button) for m in clicked] == [((x0, y0), 1)]
        assert dragged[-1] == (x0 + 6, y0 - 4) == view.cursor
        # Continuous: each cell touches the one before (8-connected), no gaps.
        path = [(x0, y0), *dragged]
        assert all(max(abs(a[0] - b[0]), abs(a[1] - b[1])) == 1 for a, b in pairwise(path))
        assert len(dragged) == 6
        assert [(m.cell, m.button) for m in ended] == [((x0 + 6, y0 - 4), 1)]
        # A click and release without moving: one click, no drag, one end.
        messages.clear()
        await pilot.click(MapView, offset=(0, 0))
        await pilot.pause()
        kinds = [type(m) for m in messages if not isinstance(m, MapView.CursorMoved)]
        assert kinds == [MapView.CellClicked, MapView.DragEnded]


def expected_arrows(path: list[tuple[int, int]]) -> dict[tuple[int, int], str]:
    """Each cell's latest exit as the paper draws it; double arrows on revisited cells."""
    single = {(0, 1): "↑", (0, -1): "↓", (1, 0): "→", (-1, 0): "←"}
    double = {(0, 1): "⇑", (0, -1): "⇓", (1, 0): "⇒", (-1, 0): "⇐"}
    visits = {cell: path.count(cell) for cell in path}
    arrows = {}
    for here, there in pairwise(path):
        step = (there[0] - here[0], there[1] - here[1])
        arrows[here] = (double if visits[here] > 1 else single)[step]
    return arrows


def check_trail(view: MapView, planner: CCostPlanner) -> None:
    path = planner.path_cells()
    arrows = expected_arrows(path)
    grid = planner.grid
    for y in range(grid.height):
        for x in range(grid.width):
            glyph = view.cell_look((x, y))[0][0]
            if (x, y) == planner.position:
                assert glyph in "●▲▼►◄", (x, y)
            else:
                assert glyph == arrows.get((x, y), glyph if glyph in "·S " else "?"), (x, y)


async def test_trail_arrows_and_revisit_marks_follow_steps_and_step_back() -> None:
    grid = fig11()
    async with MapApp(grid).run_test(size=(30, 8)) as pilot:
        view = pilot.app.query_one(MapView)
        planner = CCostPlanner(grid)
        view.show_planner(planner)
        view.zoom = 1
        kinds = []
        while (move := planner.step()) is not None:
            view.follow_move(move)
            kinds.append(move)
            check_trail(view, planner)
        revisits = [move for move in kinds if move.revisit]
        assert len(kinds) == 22 and len(revisits) == 1  # the paper's Figure 11 path
        revisited = revisits[0].cell
        assert view.cell_look(revisited)[0][0] in "⇑⇓⇒⇐"
        revisit_style = view.get_component_rich_style("map-view--revisit")
        assert view.cell_look(revisited)[1].bgcolor == revisit_style.bgcolor
        # Back to before the revisit: the cell shows its first, single arrow again.
        while planner.steps >= revisits[0].step:
            view.undo_move(planner.step_back())
            check_trail(view, planner)
        assert view.cell_look(revisited)[0][0] in "↑↓→←"
        # The backtrack move's arrow is coloured.
        for _ in range(revisits[0].step + 1 - planner.steps):
            view.follow_move(planner.step())
        backtrack_style = view.get_component_rich_style("map-view--backtrack")
        left = planner.move_at(planner.steps - 1).cell
        assert view.cell_look(left)[1].color == backtrack_style.color
        # Moves the view was not told about are picked up, not drawn wrong.
        planner.step()
        planner.step()
        view.follow_move(planner.step())
        check_trail(view, planner)


class CountingMapView(MapView):
    """Records which screen lines Textual asked it to draw."""

    drawn: list[int]

    def render_line(self, y: int):  # type: ignore[no-untyped-def]
        self.drawn.append(y)
        return super().render_line(y)


class CountingApp(MapApp):
    def compose(self) -> ComposeResult:
        view = CountingMapView(self.grid)
        view.drawn = []
        yield view


async def test_a_step_repaints_only_the_rows_it_changed() -> None:
    grid = load_map(MAPS_DIR / "table2-100x100.txt")
    async with CountingApp(grid).run_test(size=(60, 40)) as pilot:
        view = pilot.app.query_one(CountingMapView)
        planner = CCostPlanner(grid)
        view.show_planner(planner)
        view.scroll_to_cell(planner.position, jump=True)
        await pilot.pause()
        for _ in range(5):
            before = planner.position
            move = planner.step()
            view.drawn.clear()
            view.follow_move(move)
            await pilot.pause()
            top = grid.height - 1 - view.scroll_offset.y
            changed = {top - y for y in (move.cell[1] - 1, move.cell[1], move.cell[1] + 1)}
            changed.add(top - before[1])
            assert view.drawn and set(view.drawn) <= changed, (view.drawn, changed)
        # A whole redraw after a jump draws every line.
        planner.run()
        view.drawn.clear()
        view.sync_planner()
        await pilot.pause()
        assert set(view.drawn) == set(range(view.size.height))


async def test_monitor_overlays() -> None:
    grid = Grid.from_rows(["....", "....", "...."])
    async with MapApp(grid).run_test(size=(20, 6)) as pilot:
        view = pilot.app.query_one(MapView)
        view.zoom = 1
        view.set_planned([(0, 0), (1, 0), (1, 1), (1, 2)])
        assert [view.cell_look(c)[0] for c in [(0, 0), (1, 0), (1, 1), (1, 2)]] == [
            "→ ",
            "↑ ",
            "↑ ",
            "∘ ",
        ]
        planned = view.get_component_rich_style("map-view--planned")
        assert view.cell_look((0, 0))[1].color == planned.color
        view.add_to_layer(Layer.REPORTED, [(0, 0), (1, 0)])
        view.set_layer(Layer.OFF_PLAN, [(3, 2)])
        view.add_to_layer(Layer.DISCOVERED, [(2, 1)])
        view.set_robot((1, 0), "n")
        reported = view.get_component_rich_style("map-view--reported")
        assert view.cell_look((0, 0))[1].bgcolor == reported.bgcolor
        off_plan = view.get_component_rich_style("map-view--off-plan")
        assert view.cell_look((3, 2))[1].bgcolor == off_plan.bgcolor
        assert view.cell_look((2, 1))[0] == "× "
        assert view.cell_look((1, 0))[0] == "▲ "
        # A discovered obstacle on the old plan shows as one; a reported cell's
        # arrow leaves the plan's colour for the covered look's.
        view.set_planned([(0, 0), (1, 0), (2, 0), (2, 1)])
        assert view.cell_look((2, 1))[0] == "× "
        assert view.cell_look((0, 0))[1].color != planned.color
        assert view.cell_look((2, 0))[1].color == planned.color
        view.zoom = COST_ZOOM  # no planner: no costs, the marker in the middle
        assert [view.cell_look(c)[0] for c in [(1, 0), (2, 0), (3, 0)]] == [" ▲ ", " ↑ ", " · "]
        view.set_robot(None)
        view.set_planned(None)
        view.zoom = 1
        assert view.cell_look((1, 0))[0] == "· "
        assert view.layer_cells(Layer.REPORTED).sum() == 2


async def test_a_fleet_draws_each_robots_ground_cover_and_marker_in_its_colour() -> None:
    grid = Grid.from_rows(["......", "......", "#....."])
    async with MapApp(grid).run_test(size=(30, 8)) as pilot:
        view = pilot.app.query_one(MapView)
        view.zoom = 1
        free = view.cell_look((5, 2))[1]
        owners = np.zeros((3, 6), dtype=np.int32)
        owners[:, :3] = 1
        owners[:, 3:] = 2
        owners[2, 0] = 9  # robot 9 shares robot 1's colour
        view.set_owners(owners)
        view.set_layer(Layer.COVERED, [(1, 1), (4, 1), (1, 0)])
        view.set_robots([((2, 1), "N"), ((3, 1), None)])
        ground_1, ground_2 = view.cell_look((1, 2))[1], view.cell_look((4, 2))[1]
        covered_1, covered_2 = view.cell_look((1, 1))[1], view.cell_look((4, 1))[1]
        assert len({free.bgcolor, ground_1.bgcolor, ground_2.bgcolor}) == 3
        assert len({ground_1.bgcolor, covered_1.bgcolor, covered_2.bgcolor}) == 3
        assert view.cell_look((0, 2))[1].bgcolor == ground_1.bgcolor
        assert view.cell_look((1, 0))[1].bgcolor == covered_1.bgcolor
        # An obstacle keeps its look on anyone's ground.
        obstacle = view.get_component_rich_style("map-view--obstacle")
        assert view.cell_look((0, 0))[1].bgcolor == obstacle.bgcolor
        marker_1, marker_2 = view.cell_look((2, 1)), view.cell_look((3, 1))
        assert (marker_1[0], marker_2[0]) == ("▲ ", "● ")
        # Robot 2's marker on robot 1's ground is robot 2's colour.
        owners[1, 3] = 1
        view.set_owners(owners)
        assert view.cell_look((3, 1))[1].bgcolor == marker_2[1].bgcolor
        assert marker_1[1].bgcolor not in {marker_2[1].bgcolor, covered_1.bgcolor}
        view.set_owners(None)
        view.set_robots(())
        assert view.cell_look((1, 2))[1] == free
        assert view.cell_look((2, 1))[0] == "· "
        legend = Legend(view, keys=PLAN_SWATCHES)
        await pilot.app.mount(legend)
        legend.robots = 10
        await pilot.pause()
        lines = legend.render().plain.splitlines()
        assert "robot" not in [line[3:] for line in lines]
        assert [line[3:] for line in lines if "robot" in line] == [
            "robots 1, 9",
            "robots 2, 10",
            *(f"robot {number}" for number in range(3, 9)),
        ]
        # The mode's other entries stay as they were, and no other mode's come in.
        assert len(lines) == len(PLAN_SWATCHES) - 1 + 8
