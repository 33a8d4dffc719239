"""Ask for a map size: the Resize and New map dialogs."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.widgets import Input, Label

from ccpp_tui.maps.document import check_size
from ccpp_tui.maps.grid import MAX_SIDE
from ccpp_tui.ui.screens.form import FormDialog


class SizeDialog(FormDialog[tuple[int, int]]):
    """Width and height in cells, from 1 to ``MAX_SIDE``; answers ``(width, height)``."""

    def __init__(self, title: str, size: tuple[int, int], note: str = "") -> None:
        super().__init__(title)
        self.size_now = size
        self.note = note

    def compose_fields(self) -> ComposeResult:
        if self.note:
            yield Label(self.note, classes="dialog-note")
        with Horizontal(classes="dialog-row"):
            yield Label("Width ")
            yield Input(str(self.size_now[0]), type="integer", id="width", max_length=4)
            yield Label(" Height ")
            yield Input(str(self.size_now[1]), type="integer", id="height", max_length=4)
        yield Label(f"cells, 1 to {MAX_SIDE} each", classes="dialog-note")

    def answer(self) -> tuple[int, int]:
        values = []
        for name in ("width", "height"):
            text = self.query_one(f"#{name}", Input).value.strip()
            if not text.lstrip("-").isdigit():
                raise ValueError(f"{name}: enter a whole number")
            values.append(int(text))
        width, height = values
        check_size(width, height)
        return width, height
