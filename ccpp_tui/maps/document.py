"""The map being edited: a :class:`MapDocument` with undo and redo, and the shape tools.

Pure Python and numpy, no Textual, so the editor's behaviour is tested without a
terminal and the app stays a thin layer of key and mouse handling.

Shapes are rasterised as the paper places its obstacles on the grid: a cell is
blocked when the shape covers the cell's *centre*.  Two picked cells span a
shape whose box runs from the outer edge of one to the outer edge of the other,
so a rectangle fills every cell of its box and an ellipse is inscribed in it.

Every edit is one undo step holding only what changed (the flat indices of the
changed cells with their old and new values, and the start cell), so 200 and
more steps stay small even on a 4096x4096 map.  A brush stroke or a shape is one
step however many cells it paints; a resize keeps the two whole grids.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ccpp_tui.errors import MapError
from ccpp_tui.files import FileStamp, check_output, file_stamp, same_file
from ccpp_tui.maps.grid import MAX_SIDE, Cell, Grid
from ccpp_tui.maps.load import IMAGE_SUFFIXES, check_map_name, load_map, save_map
from ccpp_tui.maps.shapes import Tool, clip_cells, line_cells, shape_cells

if TYPE_CHECKING:
    from ccpp_tui.maps.occupancy import ImportSettings, Warn

#: undo levels kept; older steps are forgotten first
UNDO_LEVELS = 500

#: size of the map ``ccpp-tui`` opens with no file, or with a file that does not exist yet
DEFAULT_SIZE = (40, 20)


class EditRefused(ValueError):
    """An edit that would make the map invalid; the message says why, for the status line."""


class ChangedOnDisk(Exception):
    """A save would replace a file that changed since the document read (or last saved) it.

    Another program wrote it meanwhile; ``save(replace_changed=True)`` replaces it anyway.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        super().__init__(f"{path} changed on disk since it was opened")


@dataclass(frozen=True)
class CellsEdit:
    """Cells that changed (flat indices into ``blocked``) and the start before and after."""

    label: str
    index: np.ndarray
    before: np.ndarray
    after: np.ndarray
    start_before: Cell | None
    start_after: Cell | None
    serial: int

    def rows(self, width: int) -> set[int]:
        """The map rows (``y``) this edit touches."""
        rows = set(np.unique(self.index // width).tolist())
        for start in (self.start_before, self.start_after):
            if start is not None:
                rows.add(start[1])
        return rows


@dataclass(frozen=True)
class GridEdit:
    """A whole-grid change (resize): both grids are kept."""

    label: str
    before: Grid
    after: Grid
    serial: int


Edit = CellsEdit | GridEdit


@dataclass
class Stroke:
    """A brush drag in progress: the original value of every cell it painted."""

    label: str
    value: bool
    start_before: Cell | None
    original: dict[int, bool] = field(default_factory=dict)
    last: Cell | None = None


class MapDocument:
    """The map the app edits, its file, undo history and saved state.

    ``grid`` is changed in place by cell edits (so a view holding it sees the
    change) and replaced by a resize; callers re-read ``grid`` after an edit
    whose result is a :class:`GridEdit`.  ``revision`` names the current
    content: it changes with every edit, and undo and redo return to the
    revision the content had before, so a plan made for a revision is valid
    whenever the revision is the same again.
    """

    def __init__(
        self, grid: Grid, path: str | Path | None = None, *, undo_levels: int = UNDO_LEVELS
    ) -> None:
        self.grid = grid
        self.path: Path | None = None if path is None else Path(path)
        #: The occupancy map (ROS YAML or image) the grid was imported from; it is
        #: never saved over, so an imported document has no ``path`` until saved.
        self.imported_from: Path | None = None
        #: How occupancy maps are cut into cells for this document (the
        #: command line's options), kept for the next map the app opens.
        self.import_settings: ImportSettings | None = None
        self._undo: deque[Edit] = deque(maxlen=undo_levels)
        self._redo: list[Edit] = []
        self._serial = 0
        self._saved_revision = 0
        # The revision under the oldest step kept: the first edit's, once old steps drop off.
        self._base_revision = 0
        self._stroke: Stroke | None = None
        #: ``path`` as this document last read or wrote it (``None``: nothing was there)
        self._disk_stamp: FileStamp | None = None if self.path is None else file_stamp(self.path)

    @classmethod
    def blank(cls, width: int, height: int, path: str | Path | None = None) -> MapDocument:
        return cls(Grid.blank(width, height), path)

    @classmethod
    def open(
        cls,
        path: str | Path | None,
        settings: ImportSettings | None = None,
        warn: Warn | None = None,
    ) -> MapDocument:
        """The map in ``path``; a blank map of :data:`DEFAULT_SIZE` if there is none yet.

        A path that does not exist gives a blank map that will be saved
        there, if its folder exists.  A bad file raises :class:`MapError`.
        An occupancy map is imported with ``settings`` and saved elsewhere:
        the document's ``path`` stays ``None`` and ``imported_from`` names it.
        ``warn`` receives the import's warnings (default: stderr).
        """
        document = cls._open(path, settings, warn)
        document.import_settings = settings
        return document

    @classmethod
    def _open(
        cls, path: str | Path | None, settings: ImportSettings | None, warn: Warn | None
    ) -> MapDocument:
        if path is None:
            return cls.blank(*DEFAULT_SIZE)
        check_map_name(str(path))
        target = Path(path)
        try:
            missing = not target.exists() and not target.is_symlink()
        except OSError as error:  # a name too long, say
            reason = (error.strerror or str(error)).lower()
            raise MapError(str(path), reason, "a map file") from None
        if missing:
            if _import_only(target):
                raise MapError(
                    str(path), "no such file", "an existing map (new maps are .txt or .map files)"
                )
            folder = target.parent if str(target.parent) else Path(".")
            if not folder.is_dir():
                raise MapError(
                    str(path),
                    f"no folder {folder}",
                    "a map file, or a new one in an existing folder",
                )
            return cls.blank(*DEFAULT_SIZE, path=target)
        stamp = file_stamp(target)  # before the read: a change during it is a change too
        grid = load_map(target, settings, warn)
        if grid.frame is None:
            document = cls(grid, target)
            document._disk_stamp = stamp
            return document
        document = cls(grid)
        document.imported_from = target
        return document

    # -- state -------------------------------------------------------------

    @property
    def revision(self) -> int:
        return self._undo[-1].serial if self._undo else self._base_revision

    @property
    def dirty(self) -> bool:
        """True when the content differs from the file (or was never saved)."""
        return self.revision != self._saved_revision

    @property
    def name(self) -> str:
        if self.path is not None:
            return self.path.name
        if self.imported_from is not None:
            return f"{self.imported_from.name} (imported)"
        return "untitled"

    def source_files(self) -> list[Path]:
        """The files this map was read from, which no export may replace."""
        files = [p for p in (self.path, self.imported_from) if p is not None]
        if self.imported_from is not None:
            from ccpp_tui.maps.ros_yaml import image_named_by

            image = image_named_by(self.imported_from)
            if image is not None:
                files.append(image)
        return files

    @property
    def save_suggestion(self) -> Path | None:
        """Where a save should go by default: the file, or a text map beside the import."""
        if self.path is None and self.imported_from is not None:
            return self.imported_from.with_suffix(".txt")
        return self.path

    @property
    def can_undo(self) -> bool:
        return bool(self._undo) and self._stroke is None

    @property
    def can_redo(self) -> bool:
        return bool(self._redo) and self._stroke is None

    @property
    def undo_label(self) -> str | None:
        return self._undo[-1].label if self._undo else None

    @property
    def redo_label(self) -> str | None:
        return self._redo[-1].label if self._redo else None

    # -- edits -------------------------------------------------------------

    def toggle(self, cell: Cell) -> CellsEdit | None:
        """Flip one cell between free and obstacle."""
        x, y = self._check_cell(cell)
        return self.fill_cells([x], [y], not self.grid.blocked[y, x], "toggle cell")

    def fill_shape(self, tool: Tool, a: Cell, b: Cell, value: bool = True) -> CellsEdit | None:
        """Draw shape ``tool`` between corners ``a`` and ``b`` (clipped to the map) as one step."""
        xs, ys = shape_cells(tool, a, b)
        verb = "draw" if value else "erase"
        return self.fill_cells(xs, ys, value, f"{verb} {tool.value}")

    def fill_cells(
        self,
        xs: Sequence[int] | np.ndarray,
        ys: Sequence[int] | np.ndarray,
        value: bool,
        label: str,
    ) -> CellsEdit | None:
        """Set the given cells (outside ones are skipped) to ``value`` as one undo step.

        Returns the edit, or ``None`` when nothing changed (no step is recorded).
        """
        xs, ys = clip_cells(xs, ys, self.grid.width, self.grid.height)
        index = ys * self.grid.width + xs
        index = np.unique(index)
        flat = self.grid.blocked.reshape(-1)
        index = index[flat[index] != value]
        return self._commit_cells(label, index, value)

    def set_start(self, cell: Cell) -> CellsEdit | None:
        """Make ``cell`` the start; refused (:class:`EditRefused`) on an obstacle."""
        x, y = self._check_cell(cell)
        if self.grid.blocked[y, x]:
            raise EditRefused(f"({x}, {y}) is an obstacle; the start must be a free cell")
        if self.grid.start == (x, y):
            return None
        return self._record_cells("set start", np.empty(0, dtype=np.int64), False, (x, y))

    def clear(self) -> CellsEdit | None:
        """Make every cell free (the start is kept)."""
        index = np.flatnonzero(self.grid.blocked)
        return self._commit_cells("clear map", index, False)

    def resize(self, width: int, height: int) -> GridEdit | None:
        """Change the map's size; cells keep their (x, y) where they fit, new cells are free.

        The bottom-left corner stays put because ``y`` counts from the bottom,
        so every cell that fits keeps its coordinates.
        """
        check_size(width, height)
        old = self.grid
        if (width, height) == old.size:
            return None
        blocked = np.zeros((height, width), dtype=bool)
        keep_h, keep_w = min(height, old.height), min(width, old.width)
        blocked[:keep_h, :keep_w] = old.blocked[:keep_h, :keep_w]
        start = old.start
        if start is not None and not (start[0] < width and start[1] < height):
            start = None
        new = Grid(blocked, start, list(old.comments), old.frame)
        edit = GridEdit(f"resize to {width}x{height}", old, new.copy(), self._next_serial())
        self._push(edit)
        self.grid = new
        return edit

    # -- brush strokes -----------------------------------------------------

    @property
    def stroking(self) -> bool:
        return self._stroke is not None

    def begin_stroke(self, cell: Cell, value: bool | None = None) -> list[Cell]:
        """Start a brush drag at ``cell`` painting ``value`` (default: the opposite of the cell).

        Returns the cells painted so far.  Cells change at once, so the view
        shows the stroke; :meth:`end_stroke` records it as one undo step.
        """
        x, y = self._check_cell(cell)
        if self._stroke is not None:
            self.end_stroke()
        if value is None:
            value = not self.grid.blocked[y, x]
        self._stroke = Stroke("paint" if value else "erase", value, self.grid.start)
        return self.stroke_to(cell)

    def stroke_to(self, cell: Cell) -> list[Cell]:
        """Paint the line from the stroke's last cell to ``cell``; returns the cells changed."""
        stroke = self._stroke
        if stroke is None:
            raise RuntimeError("no brush stroke in progress")
        start = stroke.last if stroke.last is not None else cell
        grid = self.grid
        flat = grid.blocked.reshape(-1)
        changed: list[Cell] = []
        for x, y in line_cells(start, cell):
            if not grid.in_bounds(x, y):
                continue
            i = y * grid.width + x
            if flat[i] != stroke.value:
                stroke.original.setdefault(i, bool(flat[i]))
                flat[i] = stroke.value
                changed.append((x, y))
        stroke.last = cell
        if stroke.value and grid.start is not None and grid.blocked[grid.start[1], grid.start[0]]:
            grid.start = None
        return changed

    def end_stroke(self) -> CellsEdit | None:
        """Finish the drag: one undo step for all it painted (none if it changed nothing)."""
        stroke, self._stroke = self._stroke, None
        if stroke is None:
            return None
        flat = self.grid.blocked.reshape(-1)
        index = np.array(
            [i for i, old in stroke.original.items() if flat[i] != old], dtype=np.int64
        )
        index.sort()
        if not len(index) and self.grid.start == stroke.start_before:
            return None
        before = np.array([stroke.original[i] for i in index.tolist()], dtype=bool)
        edit = CellsEdit(
            stroke.label,
            index,
            before,
            flat[index].copy(),
            stroke.start_before,
            self.grid.start,
            self._next_serial(),
        )
        self._push(edit)
        return edit

    # -- history -----------------------------------------------------------

    def undo(self) -> Edit | None:
        """Take back the last edit and return it (``None`` if there is none)."""
        if not self.can_undo:
            return None
        edit = self._undo.pop()
        self._apply(edit, forward=False)
        self._redo.append(edit)
        return edit

    def redo(self) -> Edit | None:
        """Do again the last undone edit and return it."""
        if not self.can_redo:
            return None
        edit = self._redo.pop()
        self._apply(edit, forward=True)
        self._undo.append(edit)
        return edit

    # -- files -------------------------------------------------------------

    def changed_on_disk(self, target: str | Path | None = None) -> bool:
        """Whether ``target`` (default: the document's file) is the document's file and
        another program changed, replaced or made it since this document read or last
        saved it.  A file removed meanwhile holds nothing a save would lose: not changed."""
        if self.path is None:
            return False
        if target is not None and Path(target) != self.path and not same_file(target, self.path):
            return False
        now = file_stamp(self.path)
        return now is not None and now != self._disk_stamp

    def save(self, path: str | Path | None = None, *, replace_changed: bool = False) -> Path:
        """Write the map atomically to ``path`` (default: its own file) and mark it saved.

        On any error (``OSError``) the old file is untouched and the document
        stays unsaved; the caller reports the error.  A map without a free cell
        is refused (:class:`EditRefused`): no map file may be all obstacles.
        The document's own file, changed on disk by another program since it
        was read, is refused with :class:`ChangedOnDisk` unless ``replace_changed``.
        """
        target = self.path if path is None else Path(path)
        if target is None:
            raise ValueError("the map has no file yet; give a path")
        if self.grid.blocked.all():
            # The file formats refuse such a map, so it could never be opened again.
            raise EditRefused("the map has no free cell; a map needs at least one")
        if _import_only(target):
            raise EditRefused(
                f"{target.name}: maps are saved as text (.txt) or MovingAI (.map);"
                " ROS map YAML and images are only read"
            )
        if self.imported_from is not None and same_file(target, self.imported_from):
            raise EditRefused(
                f"{target.name} is the imported map; save the grid as a text (.txt) or .map file"
            )
        check_output(str(target))  # a FIFO there now is refused, not asked about
        if not replace_changed and self.changed_on_disk(target):
            raise ChangedOnDisk(target)
        save_map(self.grid, target)
        self.path = target
        self._disk_stamp = file_stamp(target)
        self._saved_revision = self.revision
        return target

    # -- internals ---------------------------------------------------------

    def _check_cell(self, cell: Cell) -> Cell:
        x, y = int(cell[0]), int(cell[1])
        if not self.grid.in_bounds(x, y):
            raise EditRefused(f"({x}, {y}) is outside the {self.grid.width}x{self.grid.height} map")
        return x, y

    def _commit_cells(self, label: str, index: np.ndarray, value: bool) -> CellsEdit | None:
        start = self.grid.start
        if (
            value
            and start is not None
            and start[1] * self.grid.width + start[0] in set(index.tolist())
        ):
            # An obstacle drawn over the start removes it: a start must be free.
            start = None
        if not len(index) and start == self.grid.start:
            return None
        return self._record_cells(label, index, value, start)

    def _record_cells(
        self, label: str, index: np.ndarray, value: bool, start: Cell | None
    ) -> CellsEdit:
        flat = self.grid.blocked.reshape(-1)
        before = flat[index].copy()
        edit = CellsEdit(
            label,
            index,
            before,
            np.full(len(index), value, dtype=bool),
            self.grid.start,
            start,
            self._next_serial(),
        )
        self._apply(edit, forward=True)
        self._push(edit)
        return edit

    def _apply(self, edit: Edit, forward: bool) -> None:
        if isinstance(edit, GridEdit):
            self.grid = (edit.after if forward else edit.before).copy()
            return
        flat = self.grid.blocked.reshape(-1)
        flat[edit.index] = edit.after if forward else edit.before
        self.grid.start = edit.start_after if forward else edit.start_before

    def _push(self, edit: Edit) -> None:
        if len(self._undo) == self._undo.maxlen:
            self._base_revision = self._undo[0].serial
        self._undo.append(edit)
        self._redo.clear()

    def _next_serial(self) -> int:
        self._serial += 1
        return self._serial


def check_size(width: int, height: int) -> None:
    """Refuse a map size outside 1..MAX_SIDE with :class:`EditRefused`."""
    for name, value in (("width", width), ("height", height)):
        if not 1 <= value <= MAX_SIDE:
            raise EditRefused(f"{name} must be from 1 to {MAX_SIDE}, got {value}")


__all__ = [
    "DEFAULT_SIZE",
    "UNDO_LEVELS",
    "CellsEdit",
    "EditRefused",
    "GridEdit",
    "MapDocument",
    "check_size",
]


def _import_only(path: Path) -> bool:
    """True for names the import reads but a save never writes (a ROS map YAML, an image)."""
    from ccpp_tui.maps.ros_yaml import YAML_SUFFIXES

    suffix = path.suffix.lower()
    return suffix in YAML_SUFFIXES or suffix in IMAGE_SUFFIXES
