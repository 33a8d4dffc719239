"""The Compare view: every planner on the open map, side by side; pick one to step through."""

from __future__ import annotations

from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import DataTable, Label

from ccpp_tui.planner.compare import Comparison

#: the table's columns: heading and the metric that marks the best (None: no mark)
COLUMNS: tuple[tuple[str, str | None], ...] = (
    ("planner", None),
    ("moves", "moves"),
    ("turns", "turns"),
    ("revisits", "revisits"),
    ("cover", None),
    ("drive s", "drive_seconds"),
    ("×best", None),
    ("plan ms", "seconds"),
)


class CompareScreen(ModalScreen[str | None]):
    """The rows of ``ccpp-tui compare`` for one map; answers the planner picked, or ``None``."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "cancel", "Cancel"),
    ]

    def __init__(self, title: str, rows: list[Comparison], current: str) -> None:
        super().__init__()
        self.title_text = title
        self.rows = rows
        self.current = current

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog compare"):
            yield Label(self.title_text, classes="dialog-title")
            yield DataTable(cursor_type="row", zebra_stripes=True, id="compare-table")
            yield Label(
                "bold: the best on this map of the planners that cover every reachable cell",
                classes="dialog-note",
            )
            yield Label(
                "enter: step through the planner under the cursor · escape: keep ● ",
                classes="dialog-note",
            )

    def on_mount(self) -> None:
        table = self.query_one(DataTable)
        for heading, _ in COLUMNS:
            table.add_column(heading, key=heading)
        for row in self.rows:
            stats = row.stats
            drive_ratio = row.ratios.get("drive_seconds")
            values = {
                "planner": row.planner + (" ●" if row.planner == self.current else ""),
                "moves": f"{stats.moves:,}",
                "turns": f"{stats.turns:,}",
                "revisits": f"{stats.revisits:,}",
                "cover": f"{stats.coverage:.1%}",
                "drive s": f"{stats.drive_seconds:,.0f}",
                "×best": "" if drive_ratio is None else f"{drive_ratio:.2f}",
                "plan ms": f"{stats.seconds * 1000:,.1f}",
            }
            table.add_row(
                *(
                    f"[b]{values[heading]}[/b]" if metric in row.best else values[heading]
                    for heading, metric in COLUMNS
                ),
                key=row.planner,
            )
        names = [row.planner for row in self.rows]
        if self.current in names:
            table.move_cursor(row=names.index(self.current))
        table.focus()

    @on(DataTable.RowSelected)
    def _picked(self, event: DataTable.RowSelected) -> None:
        self.dismiss(str(event.row_key.value))

    def action_cancel(self) -> None:
        self.dismiss(None)
