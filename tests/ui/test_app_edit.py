"""Pilot tests of Edit mode: toggling, dragging, shapes, the start, undo and redo."""

from __future__ import annotations

import numpy as np
from textual.widgets import OptionList

from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.shapes import ellipse_cells
from tests.ui.helpers import SIZE, app_on, screen_of, status_text, until, view_of


def blocked_cells(grid: Grid) -> set[tuple[int, int]]:
    ys, xs = np.nonzero(grid.blocked)
    return set(zip(xs.tolist(), ys.tolist(), strict=True))


async def test_space_toggles_and_undo_redo_walk_the_history() -> None:
    app = app_on(Grid.blank(10, 6))
    async with app.run_test(size=SIZE) as pilot:
        doc = screen_of(pilot).document
        view = view_of(pilot)
        view.cursor = (2, 3)
        await pilot.press("space", "l", "space", "l", "l", "space")
        assert blocked_cells(doc.grid) == {(2, 3), (3, 3), (5, 3)}
        assert "●" in app.title
        await pilot.press("ctrl+z")
        assert blocked_cells(doc.grid) == {(2, 3), (3, 3)}
        await pilot.press("ctrl+z", "ctrl+z")
        assert not doc.grid.blocked.any()
        assert "●" not in app.title  # back to what is on disk (nothing was changed)
        await pilot.press("ctrl+y", "ctrl+y")
        assert blocked_cells(doc.grid) == {(2, 3), (3, 3)}
        # The view draws what the document holds.
        assert view.cell_look((3, 3))[0].strip() == ""
        assert view.cell_look((5, 3))[0].strip() == "·"


async def test_arrows_and_hjkl_move_the_cursor_with_y_up() -> None:
    app = app_on(Grid.blank(10, 6))
    async with app.run_test(size=SIZE) as pilot:
        view = view_of(pilot)
        view.cursor = (4, 2)
        await pilot.press("up", "k", "right", "l", "down", "h", "left", "left")
        assert view.cursor == (3, 3)
        await pilot.press("shift+right")
        assert view.cursor == (9, 3)  # stops at the edge
        assert "x 9, y 3" in str(screen_of(pilot).query_one("#status-cursor").render())


async def test_a_drag_paints_a_line_and_is_one_undo_step() -> None:
    app = app_on(Grid.blank(20, 8))
    async with app.run_test(size=SIZE) as pilot:
        doc = screen_of(pilot).document
        view = view_of(pilot)
        width = view.cell_width
        top = doc.grid.height - 1

        def offset(x: int, y: int) -> tuple[int, int]:
            return (x * width + 1, top - y + 1)  # + 1: the view's border

        await pilot.mouse_down("#map", offset=offset(2, 5))
        for x in range(3, 9):
            await pilot.hover("#map", offset=offset(x, 5))
        await pilot.mouse_up("#map", offset=offset(8, 5))
        await pilot.pause()
        assert blocked_cells(doc.grid) == {(x, 5) for x in range(2, 9)}
        assert doc.undo_label == "paint"
        await pilot.press("ctrl+z")
        assert not doc.grid.blocked.any()
        # A click is a one-cell stroke: it toggles.
        await pilot.click("#map", offset=offset(4, 2))
        await pilot.pause()
        assert blocked_cells(doc.grid) == {(4, 2)}


async def test_ellipse_tool_by_keyboard_previews_then_draws_one_step() -> None:
    app = app_on(Grid.blank(20, 12))
    async with app.run_test(size=SIZE) as pilot:
        screen = screen_of(pilot)
        doc = screen.document
        view = view_of(pilot)
        view.cursor = (2, 2)
        await pilot.press("o", "space")
        for _ in range(8):
            await pilot.press("l")
        for _ in range(6):
            await pilot.press("k")
        xs, ys = ellipse_cells((2, 2), (10, 8))
        expected = set(zip(xs.tolist(), ys.tolist(), strict=True))
        preview = view.layer_cells(1)  # Layer.PREVIEW
        assert blocked_cells(Grid(preview)) == expected
        assert not doc.grid.blocked.any()  # nothing drawn before the second corner
        await pilot.press("space")
        assert blocked_cells(doc.grid) == expected
        assert not view.layer_cells(1).any()
        assert doc.undo_label == "draw ellipse"
        await pilot.press("ctrl+z")
        assert not doc.grid.blocked.any()


async def test_rectangle_by_mouse_drag_and_eraser() -> None:
    app = app_on(Grid.blank(20, 10))
    async with app.run_test(size=SIZE) as pilot:
        doc = screen_of(pilot).document
        view = view_of(pilot)
        top = doc.grid.height - 1

        def offset(x: int, y: int) -> tuple[int, int]:
            return (x * view.cell_width + 1, top - y + 1)

        await pilot.press("r")
        await pilot.mouse_down("#map", offset=offset(1, 1))
        await pilot.hover("#map", offset=offset(4, 3))
        await pilot.hover("#map", offset=offset(6, 4))
        await pilot.mouse_up("#map", offset=offset(6, 4))
        await pilot.pause()
        box = {(x, y) for x in range(1, 7) for y in range(1, 5)}
        assert blocked_cells(doc.grid) == box
        await pilot.press("x")  # the eraser: shapes paint free cells
        view.cursor = (6, 4)
        await pilot.press("space", "l", "l")
        # The preview shows only what would change: the one obstacle under the eraser.
        assert blocked_cells(Grid(view.layer_cells(1))) == {(6, 4)}
        await pilot.press("escape")
        view.cursor = (2, 2)
        await pilot.press("space", "l", "space")
        assert blocked_cells(doc.grid) == box - {(2, 2), (3, 2)}


async def test_start_is_set_at_the_cursor_and_refused_on_an_obstacle() -> None:
    app = app_on(Grid.from_rows(["....", ".#..", "S..."]))
    async with app.run_test(size=SIZE) as pilot:
        doc = screen_of(pilot).document
        view = view_of(pilot)
        assert view.cursor == (0, 0)  # the app opens with the cursor on the start
        view.cursor = (1, 1)
        await pilot.press("s")
        assert doc.grid.start == (0, 0)
        assert "obstacle" in status_text(pilot) and "refused" in status_text(pilot)
        view.cursor = (3, 2)
        await pilot.press("s")
        assert doc.grid.start == (3, 2)
        assert view.cell_look((3, 2))[0].startswith("S")
        await pilot.press("ctrl+z")
        assert doc.grid.start == (0, 0)


async def test_resize_dialog_keeps_cells_and_refuses_bad_sizes() -> None:
    app = app_on(Grid.from_rows(["#...", "S..#"]))
    async with app.run_test(size=SIZE) as pilot:
        screen = screen_of(pilot)
        await pilot.press("ctrl+r")
        dialog = pilot.app.screen
        dialog.query_one("#width").value = "0"
        await pilot.press("enter")
        assert pilot.app.screen is dialog
        assert "width must be from 1" in str(dialog.query_one(".dialog-error").render())
        dialog.query_one("#width").value = "6"
        dialog.query_one("#height").value = "3"
        await pilot.click("#ok")
        await pilot.pause()
        grid = screen.document.grid
        assert grid.size == (6, 3)
        assert grid.blocked[1, 0] and grid.blocked[0, 3] and grid.start == (0, 0)
        assert view_of(pilot).virtual_size.width == 6 * view_of(pilot).cell_width
        assert "6×3" in pilot.app.sub_title


async def test_help_lists_every_key_of_every_mode() -> None:
    from textual.binding import Binding

    from ccpp_tui.ui.keys import EDIT_KEYS, GLOBAL_KEYS, PLAN_KEYS
    from ccpp_tui.ui.screens.help import HelpScreen

    app = app_on(Grid.blank(5, 5))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("question_mark")
        help_screen = pilot.app.screen
        assert isinstance(help_screen, HelpScreen)
        listed = {text.split(":")[0] for _, _, text in help_screen.rows}
        for binding in Binding.make_bindings([*GLOBAL_KEYS, *EDIT_KEYS, *PLAN_KEYS]):
            if binding.description:
                assert binding.description in listed
        await pilot.press("escape")
        assert pilot.app.screen is screen_of(pilot)


async def test_command_palette_runs_an_allowed_command() -> None:
    from ccpp_tui.ui.screens.resize import SizeDialog

    app = app_on(Grid.blank(5, 5))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("ctrl+p")
        await pilot.pause()
        await pilot.press(*"resize")
        palette = pilot.app.screen
        # The palette searches in a worker: wait for its hit, then take it.
        results = palette.query_one("CommandList", OptionList)
        await until(pilot, lambda: results.option_count > 0)
        await pilot.press("enter")
        await until(pilot, lambda: isinstance(pilot.app.screen, SizeDialog))


async def test_cost_zoom_in_edit_mode_shows_initial_costs_that_follow_edits() -> None:
    app = app_on(Grid.blank(6, 5))
    async with app.run_test(size=SIZE) as pilot:
        view = view_of(pilot)
        await pilot.press("z")  # normal -> cost zoom
        assert view.cell_width == 3

        def cost_shown(cell: tuple[int, int]) -> str:
            return "".join(ch for ch in view.cell_look(cell)[0] if ch.isdigit() or ch == "∞")

        assert cost_shown((0, 0)) == "5"  # Figure 1: a corner cell
        assert cost_shown((2, 2)) == "0"
        view.cursor = (2, 3)
        await pilot.press("space")
        await pilot.pause()
        assert cost_shown((2, 3)) == "∞"
        # The rows above and below the new obstacle are redrawn with new
        # costs: one more for each neighbour (the top row is also by the wall).
        for neighbour in [(1, 2), (2, 2), (3, 2), (1, 3), (3, 3)]:
            assert cost_shown(neighbour) == "1", neighbour
        for neighbour in [(1, 4), (2, 4), (3, 4)]:
            assert cost_shown(neighbour) == "4", neighbour
        assert cost_shown((5, 3)) == "3"
