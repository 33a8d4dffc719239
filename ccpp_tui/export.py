"""Path export for the robot: the paper's CSV file and a C header for the Arduino sketch.

Gajjar et al. load the planned path onto an Arduino Mega as a CSV file that
describes the environment boundary, the known obstacles and the path.
:func:`format_plan_csv` writes that file and :func:`read_plan_csv` reads it
back with Python's :mod:`csv` module.  :func:`format_arduino_header` writes
the same path as arrays in flash for ``ccpp_follower.ino``, refusing a
path that would not leave room for the sketch in the Mega 2560's flash.

Both formats are documented in the README ("Exporting the path").
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ccpp_tui.grid import Cell, Grid
from ccpp_tui.maps import MapError, write_atomic
from ccpp_tui.planner import MoveKind, Plan, RobotModel

# -- the paper's CSV ---------------------------------------------------------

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


def format_plan_csv(plan: Plan, grid: Grid, cell_size: float = 0.25) -> str:
    """The plan as the paper's CSV: boundary, obstacles (bottom row first), path."""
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
    ys, xs = np.nonzero(grid.blocked)
    writer.writerows(zip(xs.tolist(), ys.tolist(), strict=True))
    writer.writerow(())
    writer.writerow(PATH_HEADER)
    writer.writerows(
        (step, x, y, kind.value)
        for step, ((x, y), kind) in enumerate(zip(plan.path, plan.kinds, strict=True))
    )
    return out.getvalue()


def write_plan_csv(
    plan: Plan, grid: Grid, path: str | os.PathLike[str], cell_size: float = 0.25
) -> None:
    """Write :func:`format_plan_csv` to ``path`` atomically."""
    write_atomic(Path(path), format_plan_csv(plan, grid, cell_size).encode("ascii"))


def read_plan_csv(path: str | os.PathLike[str]) -> ExportedPlan:
    """Read a file written by :func:`write_plan_csv`; raises :class:`MapError` on bad content."""
    source = str(path)
    try:
        with open(path, newline="", encoding="ascii") as handle:
            return parse_plan_csv(handle, source)
    except (OSError, UnicodeDecodeError) as error:
        raise MapError(source, _describe(error), "a plan CSV file") from None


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
            raise MapError(source, f"{len(row)} fields", "step,x,y,kind", number)
        if _whole(row[0], number, source) != len(path):
            raise MapError(source, f"step {row[0]}", f"step {len(path)}", number)
        try:
            kind = MoveKind(row[3])
        except ValueError:
            raise MapError(
                source, repr(row[3]), "kind start, greedy or backtrack", number, 4
            ) from None
        path.append(_cell_in(width, height, number, row[1:3], source))
        kinds.append(kind)
    if not path:
        raise MapError(source, "no path rows", "at least the start cell")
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
        raise MapError(source, str(error), "well-formed CSV", reader.line_num) from None


def _boundary(rows: Iterator[tuple[int, list[str]]], source: str) -> tuple[int, int, float]:
    section = list(_section(rows, BOUNDARY_HEADER, source))
    if len(section) != 1 or len(section[0][1]) != len(BOUNDARY_HEADER):
        line = section[0][0] if section else None
        raise MapError(source, "a bad boundary section", "one row width,height,cell_size", line)
    number, (width_text, height_text, size_text) = section[0]
    width = _whole(width_text, number, source)
    height = _whole(height_text, number, source)
    try:
        cell_size = float(size_text)
    except ValueError:
        cell_size = -1.0
    if width < 1 or height < 1 or not cell_size > 0:
        raise MapError(source, f"{width_text},{height_text},{size_text}", "a positive size", number)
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
            raise MapError(source, repr(",".join(row)), f"the header {','.join(header)}", number)
        break
    else:
        raise MapError(source, "the end of the file", f"the header {','.join(header)}")
    for number, row in rows:
        if not row:
            if last:
                raise MapError(source, "an empty row", "nothing after the path", number)
            return
        yield number, row


def _whole(text: str, line: int, source: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise MapError(source, repr(text), "a whole number", line) from None


def _cell_in(width: int, height: int, line: int, fields: Sequence[str], source: str) -> Cell:
    if len(fields) != 2:
        raise MapError(source, f"{len(fields)} fields", "x,y", line)
    x, y = (_whole(text, line, source) for text in fields)
    if not (0 <= x < width and 0 <= y < height):
        raise MapError(source, f"cell ({x}, {y})", f"a cell of the {width}x{height} map", line)
    return x, y


# -- the Arduino header ------------------------------------------------------

#: Flash of the ATmega2560 that a sketch may use: 256 KiB less the 8 KiB
#: stk500v2 bootloader (``upload.maximum_size`` of the Mega 2560 board).
MEGA2560_SKETCH_FLASH = 256 * 1024 - 8 * 1024
#: Kept free for the follower sketch, the Arduino core and the user's motor
#: code.  The bare sketch takes about 3.5 KB.
SKETCH_RESERVE = 16 * 1024
#: The most flash the path may take.
PATH_FLASH_LIMIT = MEGA2560_SKETCH_FLASH - SKETCH_RESERVE
#: Steps per PROGMEM array.  avr-gcc refuses objects over 32 KiB, so the path
#: is split into chunks of at most 4096 steps (16 KiB with 16-bit coordinates).
CHUNK_STEPS = 4096
#: Array elements per line of the generated header.
CELLS_PER_LINE = 12


class PathTooLarge(ValueError):
    """A path that does not fit the board's flash next to the sketch.

    ``found`` says what the path needs and ``expected`` what fits, so the
    command line can report it as any other bad input.
    """

    def __init__(self, found: str, expected: str) -> None:
        super().__init__(f"{found}, but {expected}")
        self.found = found
        self.expected = expected


def coordinate_bytes(width: int, height: int) -> int:
    """1 when every coordinate fits a byte (sides up to 256 cells), else 2."""
    return 1 if max(width, height) <= 256 else 2


def path_flash_bytes(plan: Plan) -> int:
    """Flash the path array takes: two coordinates per step."""
    return len(plan.path) * 2 * coordinate_bytes(plan.width, plan.height)


def check_path_fits(plan: Plan) -> None:
    """Raise :class:`PathTooLarge` when the path would crowd the sketch out of flash."""
    size = path_flash_bytes(plan)
    if size <= PATH_FLASH_LIMIT:
        return
    per_step = 2 * coordinate_bytes(plan.width, plan.height)
    raise PathTooLarge(
        f"a path of {len(plan.path):,} steps needing {size:,} bytes of flash"
        f" ({per_step} bytes a step)",
        f"at most {PATH_FLASH_LIMIT:,} bytes ({PATH_FLASH_LIMIT // per_step:,} steps) fit:"
        f" the Arduino Mega 2560 has {MEGA2560_SKETCH_FLASH:,} bytes for sketches"
        f" (256 KiB less its bootloader) and the follower keeps {SKETCH_RESERVE:,} of them;"
        " split the map or use a coarser cell",
    )


def format_arduino_header(
    plan: Plan, source: str, robot: RobotModel | None = None, guard: str = "CCPP_PATH_H"
) -> str:
    """The path as a C header for ``ccpp_follower.ino``.

    Defines ``CCPP_MAP_WIDTH``, ``CCPP_MAP_HEIGHT``, ``CCPP_STEPS``,
    ``CCPP_COORD_BYTES``, ``CCPP_CHUNK_STEPS``, the flash (``PROGMEM``) arrays
    ``ccppPath0``, ``ccppPath1``, ... of ``{x, y}`` pairs (``uint8_t`` or
    ``uint16_t``) and ``ccppChunkAddress(chunk)``, the far flash address of a
    chunk (paths longer than 64 KiB of flash need ``pgm_read_*_far``), and
    default hook timings ``CCPP_DRIVE_MS`` (one cell at the robot's speed) and
    ``CCPP_TURN_MS`` (a 90 degree turn).
    """
    check_path_fits(plan)
    _check_unit_steps(plan.path)
    robot = robot or RobotModel()
    coord = coordinate_bytes(plan.width, plan.height)
    ctype = "uint8_t" if coord == 1 else "uint16_t"
    chunks = [plan.path[i : i + CHUNK_STEPS] for i in range(0, len(plan.path), CHUNK_STEPS)]
    stats = plan.stats
    comment = [
        "Coverage path for ccpp_follower.ino, written by `ccpp-tui` (do not edit by hand).",
        f"Map: {_c_comment_text(source)} ({plan.width} x {plan.height} cells,"
        f" {robot.cell_size:g} m each); y is up from the bottom row.",
        f"Planner: Gajjar et al. C-cost CCPP, start ({plan.start[0]}, {plan.start[1]}),"
        f" direction order {plan.order}.",
        f"Robot model: {robot.speed:g} m/s, {robot.turn_seconds:g} s per 90 degree turn.",
        f"Metrics: {stats.moves:,} moves, {stats.covered:,} of {stats.reachable:,} reachable"
        f" cells covered ({stats.coverage:.1%}), {stats.unreachable:,} unreachable,"
        f" {stats.revisits:,} revisits, {stats.turns:,} turns, {stats.backtracks:,} backtracks,"
        f" about {stats.drive_seconds:,.0f} s of driving.",
        f"Flash: {path_flash_bytes(plan):,} bytes, {coord} byte(s) per coordinate,"
        f" in {len(chunks)} array(s) of up to {CHUNK_STEPS} steps.",
    ]
    lines = ["/*"]
    lines += [f" * {text}" for text in comment]
    lines += [
        " */",
        f"#ifndef {guard}",
        f"#define {guard}",
        "",
        "#include <avr/pgmspace.h>",
        "#include <stdint.h>",
        "",
        f"#define CCPP_MAP_WIDTH {plan.width}U",
        f"#define CCPP_MAP_HEIGHT {plan.height}U",
        f"#define CCPP_STEPS {len(plan.path)}UL",
        f"#define CCPP_COORD_BYTES {coord}",
        f"#define CCPP_CHUNK_STEPS {CHUNK_STEPS}UL",
        f"#define CCPP_CHUNKS {len(chunks)}",
        f"typedef {ctype} ccpp_coord_t;",
        "",
        "/* Default-hook timing from the robot model; a -D at build time overrides it. */",
        "#ifndef CCPP_DRIVE_MS",
        f"#define CCPP_DRIVE_MS {round(1000 * robot.cell_size / robot.speed)}UL",
        "#endif",
        "#ifndef CCPP_TURN_MS",
        f"#define CCPP_TURN_MS {round(1000 * robot.turn_seconds)}UL",
        "#endif",
        "",
    ]
    lines += [
        "/* The path lives in a .text section, after the sketch's code, instead of PROGMEM's",
        "   .progmem: a long path there would push the Arduino core's own PROGMEM tables",
        "   (pin maps) out of the low 64 KiB that pgm_read_byte reaches. */",
        '#define CCPP_PATH_FLASH __attribute__((section(".text.ccpp_path")))',
        "",
    ]
    for index, chunk in enumerate(chunks):
        lines.append(f"const ccpp_coord_t ccppPath{index}[][2] CCPP_PATH_FLASH = {{")
        for start in range(0, len(chunk), CELLS_PER_LINE):
            cells = chunk[start : start + CELLS_PER_LINE]
            lines.append("    " + ", ".join(f"{{{x}, {y}}}" for x, y in cells) + ",")
        lines.append("};")
        lines.append("")
    lines.append("/* Far address of chunk `chunk`: read it with pgm_read_*_far. */")
    lines.append("static inline uint_farptr_t ccppChunkAddress(uint16_t chunk) {")
    lines.append("  switch (chunk) {")
    for index in range(len(chunks) - 1):
        lines.append(f"    case {index}: return pgm_get_far_address(ccppPath{index});")
    lines.append(f"    default: return pgm_get_far_address(ccppPath{len(chunks) - 1});")
    lines.append("  }")
    lines.append("}")
    lines.append("")
    lines.append(f"#endif /* {guard} */")
    return "\n".join(lines) + "\n"


def write_arduino_header(
    plan: Plan, path: str | os.PathLike[str], source: str, robot: RobotModel | None = None
) -> None:
    """Write :func:`format_arduino_header` to ``path`` atomically."""
    write_atomic(Path(path), format_arduino_header(plan, source, robot).encode("ascii"))


def _check_unit_steps(path: Sequence[Cell]) -> None:
    # The sketch derives N/S/E/W from consecutive cells, so every move must be one.
    xy = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    jumps = np.flatnonzero(np.abs(np.diff(xy, axis=0)).sum(axis=1) != 1)
    if len(jumps):
        k = int(jumps[0])
        raise ValueError(
            f"path step {k + 1} from {path[k]} to {path[k + 1]} is not one cell N/S/E/W"
        )


def _c_comment_text(text: str) -> str:
    """``text`` safe inside a C block comment and in an ASCII file."""
    safe = text.encode("ascii", "backslashreplace").decode("ascii")
    return safe.replace("*/", "*\\/")
