"""The key reference: every binding of every mode, built from the bindings themselves."""

from __future__ import annotations

from collections.abc import Iterable
from typing import ClassVar

from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Label, Static

#: (section, keys as shown, what they do)
HelpRow = tuple[str, str, str]


class HelpScreen(ModalScreen[None]):
    """A scrollable table of keys by mode; any of ``escape``, ``q``, ``?``, ``f1`` closes it."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape,q,question_mark,f1", "dismiss", "Close"),
    ]

    def __init__(self, rows: Iterable[HelpRow], mouse: Iterable[HelpRow] = ()) -> None:
        super().__init__()
        self.rows = list(rows)
        self.mouse = list(mouse)

    def compose(self) -> ComposeResult:
        table = Table.grid(padding=(0, 2))
        table.add_column(style="bold", no_wrap=True)
        table.add_column(no_wrap=True)
        section = None
        for group, keys, text in [*self.rows, *self.mouse]:
            if group != section:
                if section is not None:
                    table.add_row("", "")
                table.add_row(Text(group, style="bold underline"), "")
                section = group
            table.add_row(keys, text)
        with VerticalScroll(classes="dialog help"):
            yield Label("Keys", classes="dialog-title")
            yield Static(table)
            yield Label("escape closes this", classes="dialog-note")
