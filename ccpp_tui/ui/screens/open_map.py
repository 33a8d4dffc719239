"""Open another map: a path, completed from the files as it is typed (right arrow takes it)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from textual import on
from textual.app import ComposeResult
from textual.suggester import Suggester
from textual.widgets import Input, Label
from textual.worker import Worker, WorkerState

from ccpp_tui.errors import InputError
from ccpp_tui.maps.document import MapDocument

if TYPE_CHECKING:
    from ccpp_tui.maps.occupancy import ImportSettings
from ccpp_tui.ui.screens.form import FormDialog

#: files worth offering first when completing a name
MAP_SUFFIXES = (".txt", ".map", ".pgm", ".yaml", ".png")


class PathSuggester(Suggester):
    """Completes the last part of a path from what is in its folder (folders get a ``/``)."""

    def __init__(self) -> None:
        super().__init__(use_cache=False, case_sensitive=True)

    async def get_suggestion(self, value: str) -> str | None:
        folder, _, stem = value.rpartition("/")
        if value.startswith("/") and not folder:
            base = Path("/")
        else:
            base = Path(os.path.expanduser(folder or "."))
        try:
            names = sorted(entry.name for entry in os.scandir(base) if entry.name.startswith(stem))
        except OSError:
            return None
        if not names or (stem == "" and not folder):
            return None
        # Maps first, then folders, then the rest; hidden files only when asked for.
        names = [n for n in names if stem.startswith(".") or not n.startswith(".")]
        names.sort(key=lambda n: (not n.endswith(MAP_SUFFIXES), not (base / n).is_dir(), n))
        if not names:
            return None
        name = names[0] + ("/" if (base / names[0]).is_dir() else "")
        return f"{folder}/{name}" if folder or value.startswith("/") else name


class OpenMapDialog(FormDialog[MapDocument]):
    """A map file to open; a bad one is reported here and the dialog stays.

    An occupancy map is imported with ``settings`` (the command line's, which
    the open document keeps); the import's warnings are kept in
    :attr:`warnings` for the status line, as stderr is the screen's.

    The file is read in a thread worker: a large image takes seconds and a
    FIFO waits for its writer, and the app must keep drawing meanwhile.
    Escape (or Cancel) then stops waiting and closes the dialog, keeping the
    map the app had; the thread's late result is dropped.
    """

    ok_label = "Open"

    def __init__(self, suggestion: str = "", settings: ImportSettings | None = None) -> None:
        super().__init__("Open a map")
        self.suggestion = suggestion
        self.settings = settings
        self.warnings: list[str] = []
        #: the worker reading the map, while it runs
        self.importing: Worker[MapDocument | str] | None = None

    def compose_fields(self) -> ComposeResult:
        yield Input(
            self.suggestion, placeholder="maps/room.txt", id="path", suggester=PathSuggester()
        )
        yield Label(
            "text maps, MovingAI .map, ROS .yaml/.pgm, images; → takes the completion",
            classes="dialog-note",
        )

    def on_mount(self) -> None:
        self.query_one("#path", Input).focus()

    def chosen_path(self) -> Path:
        """The path typed in; ``ValueError`` for none or one with nothing there."""
        text = self.query_one("#path", Input).value.strip()
        if not text:
            raise ValueError("enter the map's file name")
        path = Path(text).expanduser()
        try:
            there = path.exists()
        except OSError as error:  # a name over 255 bytes, say
            raise ValueError(f"{path}: {(error.strerror or str(error)).lower()}") from None
        if not there or path.is_dir():
            raise ValueError(f"there is no file {path}")
        return path

    def submit_answer(self) -> None:
        if self.importing is not None:
            return  # one read at a time; escape gives up on it
        try:
            path = self.chosen_path()
        except ValueError as error:
            self.show_error(str(error))
            return
        self.show_error(f"Opening {path.name}… (escape cancels)")
        settings = self.settings

        def read() -> MapDocument | str:
            warnings: list[str] = []
            try:
                document = MapDocument.open(path, settings, warnings.append)
            except InputError as error:
                return str(error)
            except OSError as error:
                return f"{path}: {error.strerror or error}"
            self.warnings = warnings
            return document

        self.importing = self.run_worker(
            read, name=f"Opening {path.name}", group="open", thread=True, exit_on_error=False
        )

    @on(Worker.StateChanged)
    def _read(self, event: Worker.StateChanged) -> None:
        if event.worker is not self.importing or not event.worker.is_finished:
            return
        self.importing = None
        result = event.worker.result
        if event.state is WorkerState.SUCCESS and isinstance(result, MapDocument):
            self.dismiss(result)
        elif event.state is WorkerState.SUCCESS:
            self.show_error(str(result))
        elif event.state is WorkerState.ERROR:
            self.show_error(f"Not opened: {event.worker.error}")
