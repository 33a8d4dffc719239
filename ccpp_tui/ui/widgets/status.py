"""The status line: the cursor's cell on the left, the latest message on the right.

A message too long for the room beside the cursor's cell goes below it, over
the whole width, on up to two lines: at 80 columns a refusal's reason would
otherwise lose its end (``docs/app.md``).
"""

from __future__ import annotations

from rich.cells import cell_len
from rich.text import Text
from textual import events
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.widgets import Label

#: columns between the cursor's cell and the message (``#status-cursor``'s margin)
GAP = 4


class StatusBar(Horizontal):
    """Cursor position (x, y with y up) and what just happened, or why something was refused."""

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self._cursor = ""
        self._message = ""

    def compose(self) -> ComposeResult:
        yield Label("", id="status-cursor")
        yield Label("", id="status-message")

    def show_cursor(self, text: str) -> None:
        self._cursor = text
        label = self.query_one("#status-cursor", Label)
        label.update(text)
        label.display = bool(text)  # none (Monitor mode): the message has the whole line
        self._arrange()

    def show_message(self, text: str, error: bool = False) -> None:
        """Show ``text`` as it is: a message may quote a file name or a robot's line,
        whose ``[/b]`` must be neither read as markup nor able to crash the app."""
        self._message = text
        label = self.query_one("#status-message", Label)
        label.update(Text(text))
        label.set_class(error, "-error")
        self._arrange()

    def on_resize(self, event: events.Resize) -> None:
        self._arrange()

    def _arrange(self) -> None:
        """Below the cursor's cell if the message does not fit on the line beside it."""
        width = self.content_region.width
        if not width:
            return
        beside = width - cell_len(self._cursor) - (GAP if self._cursor else 0)
        self.set_class(cell_len(self._message) > beside, "-stacked")
