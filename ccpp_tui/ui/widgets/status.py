"""The status line: the cursor's cell on the left, the latest message on the right."""

from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.widgets import Label


class StatusBar(Horizontal):
    """Cursor position (x, y with y up) and what just happened, or why something was refused."""

    def compose(self) -> ComposeResult:
        yield Label("", id="status-cursor")
        yield Label("", id="status-message")

    def show_cursor(self, text: str) -> None:
        self.query_one("#status-cursor", Label).update(text)

    def show_message(self, text: str, error: bool = False) -> None:
        """Show ``text`` as it is: a message may quote a file name or a robot's line,
        whose ``[/b]`` must be neither read as markup nor able to crash the app."""
        label = self.query_one("#status-message", Label)
        label.update(Text(text))
        label.set_class(error, "-error")
