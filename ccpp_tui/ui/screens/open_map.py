"""Open another map: a path, completed from the files as it is typed (right arrow takes it),
and the settings an occupancy map is imported with."""

from __future__ import annotations

import math
import os
from dataclasses import replace
from pathlib import Path

from textual import on
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.suggester import Suggester
from textual.widgets import Input, Label, Select
from textual.worker import Worker, WorkerState

from ccpp_tui.errors import InputError
from ccpp_tui.maps.document import MapDocument
from ccpp_tui.maps.load import IMAGE_SUFFIXES
from ccpp_tui.maps.occupancy import ImportSettings
from ccpp_tui.maps.ros_yaml import YAML_SUFFIXES
from ccpp_tui.ui.screens.form import FormDialog

#: files worth offering first when completing a name, in this order when two share a
#: stem (``depot.yaml`` before the ``depot.pgm`` it points to)
MAP_SUFFIXES = (".txt", ".map", ".yaml", ".yml", ".png", ".pgm")


def _completion_rank(base: Path, name: str) -> tuple[bool, bool, str, int]:
    stem, dot, suffix = name.rpartition(".")
    ending = f"{dot}{suffix}"
    rank = MAP_SUFFIXES.index(ending) if ending in MAP_SUFFIXES else len(MAP_SUFFIXES)
    return (ending not in MAP_SUFFIXES, not (base / name).is_dir(), stem or name, rank)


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
        names.sort(key=lambda n: _completion_rank(base, n))
        if not names:
            return None
        name = names[0] + ("/" if (base / names[0]).is_dir() else "")
        return f"{folder}/{name}" if folder or value.startswith("/") else name


def map_yaml_beside(image: Path) -> Path | None:
    """The ROS map YAML of the same name beside an image (``depot.yaml`` for ``depot.pgm``)."""
    for suffix in YAML_SUFFIXES:
        candidate = image.with_suffix(suffix)
        if candidate.is_file():
            return candidate
    return None


def _optional_metres(text: str, what: str) -> float | None:
    """A positive number of metres typed in a field; ``None`` for a blank one."""
    return _metres(text, what) if text.strip() else None


def _metres(text: str, what: str) -> float:
    """A positive number of metres typed in a field."""
    text = text.strip()
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{what}: expected a number of metres above 0, got {text!r}")
    return value


class OpenMapDialog(FormDialog[MapDocument]):
    """A map file to open and how to import an occupancy map; a bad one is reported here
    and the dialog stays.

    The import settings (resolution, cell size, robot radius, unknown space)
    start as ``settings`` (the command line's, which the open document keeps)
    and apply to ROS map YAMLs and images only; the import's warnings are
    kept in :attr:`warnings` for the status line, as stderr is the screen's.

    The file is read in a thread worker: a large image takes seconds and a
    FIFO waits for its writer, and the app must keep drawing meanwhile.
    Escape (or Cancel) then stops waiting and closes the dialog, keeping the
    map the app had; the thread's late result is dropped.
    """

    ok_label = "Open"

    def __init__(self, suggestion: str = "", settings: ImportSettings | None = None) -> None:
        super().__init__("Open a map")
        self.suggestion = suggestion
        self.settings = settings or ImportSettings()
        self.warnings: list[str] = []
        #: the worker reading the map, while it runs
        self.importing: Worker[MapDocument | str] | None = None

    def compose_fields(self) -> ComposeResult:
        settings = self.settings
        yield Input(
            self.suggestion, placeholder="maps/room.txt", id="path", suggester=PathSuggester()
        )
        yield Label(
            "text maps, MovingAI .map, ROS map .yaml, images (.png, .pgm: give the resolution);"
            " → takes the completion",
            classes="dialog-note",
        )
        yield Label("Importing a ROS map or an image:", classes="dialog-note")
        with Horizontal(classes="dialog-row"):
            yield Label("Resolution m/px ")
            yield Input(_number(settings.resolution), id="resolution", placeholder="YAML's")
            yield Label(" Cell size m ")
            yield Input(_number(settings.cell_size), id="cell-size")
        with Horizontal(classes="dialog-row"):
            yield Label("Robot radius m  ")
            yield Input(_number(settings.robot_radius), id="radius", placeholder="cell/2")
            yield Label(" Unknown ")
            yield Select(
                [("occupied", False), ("free", True)],
                value=settings.unknown_free,
                allow_blank=False,
                id="unknown",
            )

    def on_mount(self) -> None:
        self.query_one("#path", Input).focus()

    def import_settings(self) -> ImportSettings:
        """The settings the fields say (the thresholds stay the command line's)."""
        field = self.query_one
        return replace(
            self.settings,
            resolution=_optional_metres(field("#resolution", Input).value, "resolution"),
            cell_size=_metres(field("#cell-size", Input).value, "cell size"),
            robot_radius=_optional_metres(field("#radius", Input).value, "robot radius"),
            unknown_free=bool(field("#unknown", Select).value),
        )

    def chosen(self) -> tuple[Path, ImportSettings]:
        """The path typed in and the import settings; ``ValueError`` for what cannot be read."""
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
        settings = self.import_settings()
        if path.suffix.lower() in IMAGE_SUFFIXES and settings.resolution is None:
            yaml = map_yaml_beside(path)
            if yaml is not None:
                raise ValueError(
                    f"{path.name} is the image of {yaml.name}, which holds its resolution and"
                    f" origin: open {yaml.name}, or give the resolution"
                )
            raise ValueError(f"{path.name} is an image: give its resolution (metres a pixel)")
        return path, settings

    def submit_answer(self) -> None:
        if self.importing is not None:
            return  # one read at a time; escape gives up on it
        try:
            path, settings = self.chosen()
        except ValueError as error:
            self.show_error(str(error))
            return
        self.show_error(f"Opening {path.name}… (escape cancels)")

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


def _number(value: float | None) -> str:
    return "" if value is None else f"{value:g}"
