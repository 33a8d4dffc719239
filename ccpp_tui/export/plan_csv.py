"""The paper's CSV file: the environment boundary, the known obstacles and the path.

Gajjar et al. load the planned path onto an Arduino Mega as a CSV file that
describes the environment boundary, the known obstacles and the path.
:func:`format_plan_csv` writes that file and :func:`read_plan_csv` reads it
back with Python's :mod:`csv` module; a bad file is an :class:`InputError`
naming the line.  The format is documented in ``docs/exporting.md``.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from ccpp_tui.errors import InputError
from ccpp_tui.export.csv_kernel import csv_rows, row_room
from ccpp_tui.files import write_atomic
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import MoveKind, Plan
from ccpp_tui.planner.kernels import warm_up
from ccpp_tui.planner.plan import BACK_ARRIVE, BACK_REVISIT, GREEDY, START, kinds_of

#: The header rows of the three sections, in file order.  Sections are
#: separated by one empty row, which :mod:`csv` reads as ``[]``.
BOUNDARY_HEADER = ("width", "height", "cell_size")
OBSTACLE_HEADER = ("obstacle_x", "obstacle_y")
PATH_HEADER = ("step", "x", "y", "kind")


@dataclass(frozen=True)
class ExportedPlan:
    """What a plan CSV file holds: the boundary, the obstacle cells and the path."""

    width: int
    height: int
    cell_size: float
    obstacles: list[Cell]
    path: list[Cell]
    kinds: list[MoveKind]

    def grid(self) -> Grid:
        """The map the plan was made on, with the path's first cell as its start."""
        blocked = np.zeros((self.height, self.width), dtype=bool)
        for x, y in self.obstacles:
            blocked[y, x] = True
        return Grid(blocked, start=self.path[0])


#: Rows per chunk of :func:`plan_csv_chunks`: big enough to write fast, small
#: enough that a 16-million-step path never sits in memory as one text.
CHUNK_ROWS = 50_000

#: each move code's kind as the path section names it, NUL-padded ASCII
_KIND_NAMES = np.array(
    [kind.value for kind in kinds_of(bytes((START, GREEDY, BACK_REVISIT, BACK_ARRIVE)))], dtype="S"
)
_KIND_NAMES = _KIND_NAMES.view(np.uint8).reshape(len(_KIND_NAMES), -1)
_NO_CODES = np.frombuffer(b"", dtype=np.uint8)


def plan_csv_chunks(plan: Plan, grid: Grid, cell_size: float = 0.25) -> Iterator[bytes]:
    """The plan as the paper's CSV, in ASCII chunks of at most :data:`CHUNK_ROWS` rows.

    Boundary, obstacles (bottom row first), path; :func:`format_plan_csv`
    joins them.  A writer streams them, so ``plan --csv - | head`` starts at once.
    The rows come from the plan's arrays by a compiled loop (:func:`csv_rows`),
    the same bytes as :mod:`csv`'s writer.
    """
    if grid.size != (plan.width, plan.height):
        raise ValueError(
            f"plan is for a {plan.width}x{plan.height} map, the grid is {grid.width}x{grid.height}"
        )
    out = io.StringIO()
    writer = csv.writer(out)
    writer.writerow(BOUNDARY_HEADER)
    writer.writerow((plan.width, plan.height, repr(float(cell_size))))
    writer.writerow(())
    writer.writerow(OBSTACLE_HEADER)
    yield out.getvalue().encode("ascii")
    ys, xs = np.nonzero(grid.blocked)
    for start in range(0, len(xs), CHUNK_ROWS):
        stop = start + CHUNK_ROWS
        yield _rows(np.column_stack((xs[start:stop], ys[start:stop])), _NO_CODES)
    yield b"\r\n" + ",".join(PATH_HEADER).encode("ascii") + b"\r\n"
    codes = np.frombuffer(plan.codes, dtype=np.uint8)
    for start in range(0, len(plan.xy), CHUNK_ROWS):
        stop = min(start + CHUNK_ROWS, len(plan.xy))
        steps = np.arange(start, stop, dtype=np.int64)
        yield _rows(np.column_stack((steps, plan.xy[start:stop])), codes[start:stop])


def _rows(numbers: np.ndarray, codes: np.ndarray) -> bytes:
    """The CSV rows of ``numbers`` (and the kind of each of ``codes``, if any)."""
    numbers = np.ascontiguousarray(numbers, dtype=np.int64)
    out = np.empty(len(numbers) * row_room(numbers.shape[1], _KIND_NAMES), dtype=np.uint8)
    return out[: csv_rows(numbers, codes, _KIND_NAMES, out)].tobytes()


def format_plan_csv(plan: Plan, grid: Grid, cell_size: float = 0.25) -> str:
    """The plan as the paper's CSV: boundary, obstacles (bottom row first), path."""
    return b"".join(plan_csv_chunks(plan, grid, cell_size)).decode("ascii")


def write_plan_csv(
    plan: Plan, grid: Grid, path: str | os.PathLike[str], cell_size: float = 0.25
) -> None:
    """Write the plan's CSV to ``path`` atomically (or stream it to ``-``), chunk by chunk."""
    write_atomic(path, plan_csv_chunks(plan, grid, cell_size))


def read_plan_csv(path: str | os.PathLike[str]) -> ExportedPlan:
    """Read a file written by :func:`write_plan_csv`; raises :class:`InputError` on bad content."""
    source = str(path)
    try:
        with open(path, newline="", encoding="ascii") as handle:
            return parse_plan_csv(handle, source)
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(source, _describe(error), "a plan CSV file") from None


def parse_plan_csv(lines: Iterator[str] | Sequence[str], source: str = "<csv>") -> ExportedPlan:
    """Parse the text of a plan CSV, given as lines (an open file works)."""
    rows = _numbered_rows(lines, source)
    width, height, cell_size = _boundary(rows, source)
    obstacles = [
        _cell_in(width, height, number, row, source)
        for number, row in _section(rows, OBSTACLE_HEADER, source)
    ]
    path: list[Cell] = []
    kinds: list[MoveKind] = []
    for number, row in _section(rows, PATH_HEADER, source, last=True):
        if len(row) != len(PATH_HEADER):
            raise InputError(source, f"{len(row)} fields", "step,x,y,kind", number)
        if _whole(row[0], number, source) != len(path):
            raise InputError(source, f"step {row[0]}", f"step {len(path)}", number)
        try:
            kind = MoveKind(row[3])
        except ValueError:
            raise InputError(
                source, repr(row[3]), "kind start, greedy or backtrack", number, 4
            ) from None
        path.append(_cell_in(width, height, number, row[1:3], source))
        kinds.append(kind)
    if not path:
        raise InputError(source, "no path rows", "at least the start cell")
    return ExportedPlan(width, height, cell_size, obstacles, path, kinds)


def _describe(error: Exception) -> str:
    if isinstance(error, UnicodeDecodeError):
        return "non-ASCII bytes"
    return getattr(error, "strerror", None) or str(error)


def _numbered_rows(
    lines: Iterator[str] | Sequence[str], source: str
) -> Iterator[tuple[int, list[str]]]:
    reader = csv.reader(lines, strict=True)
    try:
        for row in reader:
            yield reader.line_num, row
    except csv.Error as error:
        raise InputError(source, str(error), "well-formed CSV", reader.line_num) from None


def _boundary(rows: Iterator[tuple[int, list[str]]], source: str) -> tuple[int, int, float]:
    section = list(_section(rows, BOUNDARY_HEADER, source))
    if len(section) != 1 or len(section[0][1]) != len(BOUNDARY_HEADER):
        line = section[0][0] if section else None
        raise InputError(source, "a bad boundary section", "one row width,height,cell_size", line)
    number, (width_text, height_text, size_text) = section[0]
    width = _whole(width_text, number, source)
    height = _whole(height_text, number, source)
    try:
        cell_size = float(size_text)
    except ValueError:
        cell_size = -1.0
    if width < 1 or height < 1 or not cell_size > 0:
        raise InputError(
            source, f"{width_text},{height_text},{size_text}", "a positive size", number
        )
    return width, height, cell_size


def _section(
    rows: Iterator[tuple[int, list[str]]],
    header: tuple[str, ...],
    source: str,
    last: bool = False,
) -> Iterator[tuple[int, list[str]]]:
    """The rows of one section: its header row, then rows up to an empty row (or the end)."""
    for number, row in rows:
        if tuple(row) != header:
            raise InputError(source, repr(",".join(row)), f"the header {','.join(header)}", number)
        break
    else:
        raise InputError(source, "the end of the file", f"the header {','.join(header)}")
    for number, row in rows:
        if not row:
            if last:
                raise InputError(source, "an empty row", "nothing after the path", number)
            return
        yield number, row


def _whole(text: str, line: int, source: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise InputError(source, repr(text), "a whole number", line) from None


def _cell_in(width: int, height: int, line: int, fields: Sequence[str], source: str) -> Cell:
    if len(fields) != 2:
        raise InputError(source, f"{len(fields)} fields", "x,y", line)
    x, y = (_whole(text, line, source) for text in fields)
    if not (0 <= x < width and 0 <= y < height):
        raise InputError(source, f"cell ({x}, {y})", f"a cell of the {width}x{height} map", line)
    return x, y


@warm_up
def _compile() -> bytes:
    return _rows(np.zeros((1, 3), dtype=np.int64), np.frombuffer(bytes(1), dtype=np.uint8))
