"""Ask for a cell to move the cursor to: ``x,y`` (y up), on the map."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.widgets import Input, Label

from ccpp_tui.maps.grid import Cell
from ccpp_tui.maps.load import parse_cell
from ccpp_tui.ui.screens.form import FormDialog
from ccpp_tui.ui.widgets.map_view import MapView


class GoToDialog(FormDialog[Cell]):
    """A cell ``x,y`` inside a ``width`` x ``height`` map; answers ``(x, y)``."""

    ok_label = "Go"

    def __init__(self, size: tuple[int, int], cursor: Cell) -> None:
        super().__init__("Go to cell")
        self.map_size = size
        self.cursor = cursor

    def compose_fields(self) -> ComposeResult:
        # Empty, so typing replaces nothing; the cursor's cell is the hint.
        x, y = self.cursor
        yield Input("", placeholder=f"x,y (the cursor is at {x},{y})", id="cell")
        width, height = self.map_size
        yield Label(
            f"x from 0 to {width - 1}, y from 0 to {height - 1} (y counts up from the bottom)",
            classes="dialog-note",
        )

    def on_mount(self) -> None:
        self.query_one("#cell", Input).focus()

    def answer(self) -> Cell:
        text = self.query_one("#cell", Input).value
        try:
            x, y = parse_cell(text)
        except ValueError:
            raise ValueError(f"expected x,y (two whole numbers), got {text!r}") from None
        width, height = self.map_size
        if not (0 <= x < width and 0 <= y < height):
            raise ValueError(f"({x}, {y}) is outside the {width}x{height} map")
        return (x, y)


def go_to(view: MapView) -> None:
    """Ask for a cell and put ``view``'s cursor there (it scrolls into view)."""
    grid = view.grid
    if grid is None:
        return

    def chosen(cell: Cell | None) -> None:
        if cell is not None:
            view.cursor = cell

    view.app.push_screen(GoToDialog(grid.size, view.cursor), chosen)
