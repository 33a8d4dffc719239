"""Ask for a file to write: save the map as, or export the plan to."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from textual.app import ComposeResult
from textual.widgets import Input, Label

from ccpp_tui.ui.screens.form import FormDialog

MAP_FORMATS = ".txt (or any name): text format;  .map: MovingAI format"


class PathDialog(FormDialog[Path]):
    """A file path in an existing folder; replacing another existing file needs a second enter.

    ``current`` is the file already being written (the map's own file), which
    is replaced without asking.  ``check(path)`` refuses a name with
    ``ValueError`` (an export's name with no format): the dialog shows the
    reason and stays open, before it would ask about replacing the file.
    ``writes(path)`` names the files an answer writes, if not ``path`` alone
    (a fleet's export writes one a robot): replacing any of them asks.
    """

    ok_label = "Save"

    def __init__(
        self,
        title: str,
        suggestion: Path | None,
        *,
        current: Path | None = None,
        note: str = MAP_FORMATS,
        placeholder: str = "maps/my-room.txt",
        check: Callable[[Path], object] | None = None,
        writes: Callable[[Path], list[Path]] | None = None,
    ) -> None:
        super().__init__(title)
        self.suggestion = suggestion
        self.current = current
        self.note = note
        self.placeholder = placeholder
        self.check = check
        self.writes = writes
        self._confirmed: Path | None = None

    def compose_fields(self) -> ComposeResult:
        yield Input(
            "" if self.suggestion is None else str(self.suggestion),
            placeholder=self.placeholder,
            id="path",
        )
        if self.note:
            yield Label(self.note, classes="dialog-note")

    def answer(self) -> Path:
        text = self.query_one("#path", Input).value.strip()
        if not text:
            raise ValueError("enter a file name")
        path = Path(text).expanduser()
        if path.is_dir():
            raise ValueError(f"{path} is a folder; add a file name")
        folder = path.parent if str(path.parent) else Path(".")
        if not folder.is_dir():
            raise ValueError(f"there is no folder {folder}")
        if self.check is not None:
            self.check(path)
        written = [path] if self.writes is None else self.writes(path)
        existing = [file for file in written if file.exists() and file != self.current]
        if existing and self._confirmed != path:
            self._confirmed = path
            if len(existing) == 1:
                raise ValueError(f"{existing[0]} exists: press enter again to replace it")
            raise ValueError(
                f"{existing[0]} and {len(existing) - 1} more exist:"
                " press enter again to replace them"
            )
        return path
