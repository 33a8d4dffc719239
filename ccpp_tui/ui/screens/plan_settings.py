"""Ask for the planner, its direction order and the start cell."""

from __future__ import annotations

from itertools import permutations

from textual import on
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.widgets import Input, Label, Select

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.maps.load import parse_cell
from ccpp_tui.planner import DEFAULT_ORDER
from ccpp_tui.planner.registry import PLANNERS
from ccpp_tui.ui.screens.form import FormDialog

#: every direction order the planner takes, the paper's NSEW first
ORDERS = tuple("".join(p) for p in permutations(DEFAULT_ORDER))


class PlanSettingsDialog(FormDialog[tuple[str, Cell, str]]):
    """The planner, the tie-break order (a permutation of NSEW) and the start.

    Answers ``(order, start, planner)``.
    """

    ok_label = "Plan"

    def __init__(self, grid: Grid, order: str, start: Cell, planner: str) -> None:
        super().__init__("Planner settings")
        self.grid = grid
        self.order = order
        self.start = start
        self.planner = planner

    def compose_fields(self) -> ComposeResult:
        # Two rows and two notes, so that the buttons are on screen at 80x24.
        with Horizontal(classes="dialog-row"):
            yield Label("Planner ")
            yield Select(
                [(name, name) for name in PLANNERS],
                value=self.planner,
                allow_blank=False,
                id="planner",
            )
        yield Label(PLANNERS[self.planner].summary, classes="dialog-note", id="planner-note")
        with Horizontal(classes="dialog-row"):
            yield Label("Order ")
            yield Select(
                [(order, order) for order in ORDERS],
                value=self.order,
                allow_blank=False,
                id="order",
            )
            yield Label("  Start x,y ")
            yield Input(f"{self.start[0]},{self.start[1]}", id="start", placeholder="x,y")
        yield Label(
            "ties between equal costs go to the first direction; y counts up from the bottom row",
            classes="dialog-note",
        )

    @on(Select.Changed, "#planner")
    def _planner_changed(self, event: Select.Changed) -> None:
        self.query_one("#planner-note", Label).update(PLANNERS[str(event.value)].summary)

    def answer(self) -> tuple[str, Cell, str]:
        order = str(self.query_one("#order", Select).value)
        planner = str(self.query_one("#planner", Select).value)
        text = self.query_one("#start", Input).value
        try:
            x, y = parse_cell(text)
        except ValueError:
            raise ValueError(f"start: expected x,y (two whole numbers), got {text!r}") from None
        if not self.grid.in_bounds(x, y):
            raise ValueError(
                f"start ({x}, {y}) is outside the {self.grid.width}x{self.grid.height} map"
            )
        if self.grid.blocked[y, x]:
            raise ValueError(f"start ({x}, {y}) is an obstacle; pick a free cell")
        return order, (x, y), planner
