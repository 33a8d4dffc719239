"""Ask for the planner, the robots, the direction order and the start cell."""

from __future__ import annotations

from dataclasses import dataclass
from itertools import permutations

from textual import on
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.widgets import Input, Label, Select

from ccpp_tui.fleet import FLEET_PLANNER, MAX_ROBOTS
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.maps.load import parse_cell
from ccpp_tui.planner import DEFAULT_ORDER
from ccpp_tui.planner.registry import DEFAULT_PLANNER, PLANNERS
from ccpp_tui.ui.screens.form import FormDialog

#: every direction order the planner takes, the paper's NSEW first
ORDERS = tuple("".join(p) for p in permutations(DEFAULT_ORDER))


@dataclass(frozen=True)
class PlanSettings:
    """What Plan mode plans with: the dialog's answer."""

    order: str
    start: Cell
    planner: str
    #: robots in the fleet, 1 to ``MAX_ROBOTS`` (1: one robot, as without fleets)
    robots: int = 1


class PlanSettingsDialog(FormDialog[PlanSettings]):
    """The planner, the robots, the tie-break order (a permutation of NSEW) and the start.

    The start is robot 1's; the other robots' are chosen as ``plan --robots
    K`` chooses them.  As there, a fleet plans with ``drive`` unless told
    otherwise: typing a robots count above 1 over one robot's default
    planner picks ``drive`` (once; the planner can be picked back).
    """

    ok_label = "Plan"

    def __init__(self, grid: Grid, settings: PlanSettings) -> None:
        super().__init__("Planner settings")
        self.grid = grid
        self.settings = settings
        #: whether a robots count above 1 still picks the fleet's planner
        self._fleet_default = settings.robots == 1 and settings.planner == DEFAULT_PLANNER

    def compose_fields(self) -> ComposeResult:
        # Two rows and two notes, so that the buttons are on screen at 80x24.
        with Horizontal(classes="dialog-row"):
            yield Label("Planner ")
            yield Select(
                [(name, name) for name in PLANNERS],
                value=self.settings.planner,
                allow_blank=False,
                id="planner",
            )
            yield Label("  Robots ")
            yield Input(str(self.settings.robots), id="robots", placeholder=f"1-{MAX_ROBOTS}")
        yield Label(
            PLANNERS[self.settings.planner].summary, classes="dialog-note", id="planner-note"
        )
        with Horizontal(classes="dialog-row"):
            yield Label("Order ")
            yield Select(
                [(order, order) for order in ORDERS],
                value=self.settings.order,
                allow_blank=False,
                id="order",
            )
            yield Label("  Start x,y ")
            x, y = self.settings.start
            yield Input(f"{x},{y}", id="start", placeholder="x,y")
        yield Label(
            "ties between equal costs go to the first direction; y counts up from the bottom"
            " row; the start is robot 1's, the other robots' are chosen far apart",
            classes="dialog-note",
        )

    @on(Select.Changed, "#planner")
    def _planner_changed(self, event: Select.Changed) -> None:
        self.query_one("#planner-note", Label).update(PLANNERS[str(event.value)].summary)

    @on(Input.Changed, "#robots")
    def _robots_changed(self, event: Input.Changed) -> None:
        count = event.value.strip()
        if self._fleet_default and count.isdigit() and int(count) > 1:
            self._fleet_default = False
            planner = self.query_one("#planner", Select)
            if planner.value == DEFAULT_PLANNER:
                planner.value = FLEET_PLANNER

    def answer(self) -> PlanSettings:
        order = str(self.query_one("#order", Select).value)
        planner = str(self.query_one("#planner", Select).value)
        count = self.query_one("#robots", Input).value.strip()
        if not count.isdigit() or not 1 <= int(count) <= MAX_ROBOTS:
            raise ValueError(
                f"robots: expected a whole number from 1 to {MAX_ROBOTS}, got {count!r}"
            )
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
        return PlanSettings(order, (x, y), planner, int(count))
