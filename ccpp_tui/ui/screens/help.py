"""The key reference: every binding of every mode, built from the bindings themselves."""

from __future__ import annotations

from collections.abc import Iterable
from itertools import chain
from typing import ClassVar

from rich.cells import cell_len
from rich.console import Group, RenderableType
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
        # Rows by section, each section once (in the order it first comes), its title on a line
        # of its own: a title in the narrow key column was cut to "Ever…" at 80 columns.
        sections: dict[str, list[tuple[str, str]]] = {}
        for group, keys, text in [*self.rows, *self.mouse]:
            sections.setdefault(group, []).append((keys, text))
        key_width = max((cell_len(keys) for keys, _ in chain(*sections.values())), default=1)
        parts: list[RenderableType] = []
        for group, rows in sections.items():
            if parts:
                parts.append(Text(""))
            parts.append(Text(group, style="bold underline"))
            table = Table.grid(padding=(0, 2))
            table.add_column(style="bold", no_wrap=True, width=key_width)
            table.add_column()  # a long description wraps rather than being cut
            for keys, text in rows:
                table.add_row(keys, text)
            parts.append(table)
        with VerticalScroll(classes="dialog help"):
            yield Label("Keys (escape closes this)", classes="dialog-title")
            yield Static(Group(*parts), id="help-keys")
            yield Label("escape closes this", classes="dialog-note")
