"""Map file formats: the project's text format and MovingAI ``.map`` files.

Text format (``maps/room.txt``)::

    ; a comment line
    #########
    #..S....#
    #########

``.`` free, ``#`` obstacle, ``S`` the start (a free cell).  Lines starting
with ``;`` are comments; blank lines are ignored.  The last grid line is
``y = 0``.

MovingAI format (Sturtevant 2012): a header ``type octile`` / ``height H`` /
``width W`` / ``map``, then ``H`` rows of ``W`` characters, top row first.
``.``, ``G`` and ``S`` are passable; ``@``, ``O``, ``T`` and ``W`` are blocked.

The format is told by the content (a first line ``type ...``), not by the
file name.  Every problem raises :class:`MapError` naming the file, line and
column, what was found and what was expected.  Reading a file of any kind
(and sniffing its format) is :mod:`ccpp_tui.maps.load`.
"""

from __future__ import annotations

import re
from collections.abc import Iterator

import numpy as np

from ccpp_tui.errors import MapError, quoted
from ccpp_tui.maps.grid import MAX_SIDE, Cell, Grid

TEXT_FREE = "."
TEXT_OBSTACLE = "#"
TEXT_START = "S"
TEXT_EXPECTED = "'.', '#' or 'S'"

MOVINGAI_PASSABLE = frozenset(".GS")
MOVINGAI_BLOCKED = frozenset("@OTW")
MOVINGAI_EXPECTED = "one of '.', 'G', 'S', '@', 'O', 'T', 'W'"

#: A MovingAI header number: ASCII digits only, and few enough of them that
#: ``int()`` is cheap (anything longer is far beyond the size limit anyway).
_HEADER_NUMBER = re.compile(r"[0-9]{1,9}")
#: What may pad a line besides its content: spaces and tabs, nothing else.
_PADDING = " \t"
_ROW_CELLS = TEXT_FREE + TEXT_OBSTACLE

#: Names of the characters people meet in text files by accident.
_CHARACTER_NAMES = {
    "\t": "a tab",
    "\r": "a carriage return",
    "\x0b": "a vertical tab",
    "\x0c": "a form feed",
    "\x1b": "an escape",
    "\x85": "a next-line character (NEL)",
    "\xa0": "a no-break space",
    "\u2028": "a line separator",
    "\u2029": "a paragraph separator",
    "\ufeff": "a byte-order mark",
}


def _show(ch: str) -> str:
    """A character as a message names it: ``'x'``, ``a form feed (U+000C)``."""
    if ch in _CHARACTER_NAMES:
        return f"{_CHARACTER_NAMES[ch]} (U+{ord(ch):04X})"
    if ch.isprintable():
        return repr(ch)
    return f"character U+{ord(ch):04X}"


def text_lines(text: str) -> Iterator[str]:
    """The lines of ``text``, split on ``\\n`` and ``\\r\\n`` only, one at a time.

    ``str.splitlines`` also splits on form feeds, vertical tabs, NEL, U+2028
    and a bare CR, which would put every later error on the wrong line; here
    they stay inside their line, and the parsers name them.  Lines are made
    as they are read, so a file of millions of empty lines costs no list.
    """
    start = 0
    while (end := text.find("\n", start)) >= 0:
        yield text[start:end].removesuffix("\r")
        start = end + 1
    if start < len(text):  # a last line without its newline
        yield text[start:].removesuffix("\r")


def parse_map_bytes(data: bytes, source: str = "<map>") -> Grid:
    """Decode and parse map file contents; binary data is a :class:`MapError`."""
    nul = data.find(b"\0")
    if nul >= 0:
        line, column = _line_column(data, nul)
        raise MapError(source, "binary data (a NUL byte)", "a text map", line, column)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line, column = _line_column(data, exc.start)
        raise MapError(
            source, f"binary data (byte 0x{data[exc.start]:02x})", "UTF-8 text", line, column
        ) from None
    return parse_map(text, source)


def _line_column(data: bytes, offset: int) -> tuple[int, int]:
    line_start = data.rfind(b"\n", 0, offset) + 1
    return data.count(b"\n", 0, offset) + 1, offset - line_start + 1


def parse_map(text: str, source: str = "<map>") -> Grid:
    """Parse map text, choosing the format by its first non-blank line."""
    text = text.removeprefix("\ufeff")
    for line in text_lines(text):
        if line.strip():
            if line.split(maxsplit=1)[0].lower() == "type":
                return parse_movingai(text, source)
            break
    return parse_text(text, source)


def parse_text(text: str, source: str = "<map>") -> Grid:
    """Parse the project's text format."""
    rows: list[str] = []
    row_lines: list[int] = []
    comments: list[str] = []
    start: tuple[int, int, int] | None = None  # (row index from the top, column, line)
    for number, raw in enumerate(text_lines(text), start=1):
        line = raw.rstrip(_PADDING)
        if not line:
            continue
        if line.startswith(";"):
            comments.append(line[1:])
            continue
        if len(line) > MAX_SIDE:
            raise MapError(
                source,
                f"a row of {len(line)} cells",
                f"at most {MAX_SIDE} (the size limit)",
                number,
                MAX_SIDE + 1,
            )
        # A row of free cells and obstacles only is checked in one C loop;
        # any other row cell by cell, for the start and a bad cell's column.
        if line.strip(_ROW_CELLS):
            for column, ch in enumerate(line, start=1):
                if ch == TEXT_START:
                    if start is not None:
                        raise MapError(
                            source,
                            "a second 'S'",
                            f"one start at most (first: line {start[2]}, column {start[1] + 1})",
                            number,
                            column,
                        )
                    start = (len(rows), column - 1, number)
                elif ch not in (TEXT_FREE, TEXT_OBSTACLE):
                    raise MapError(source, _show(ch), TEXT_EXPECTED, number, column)
        if rows and len(line) != len(rows[0]):
            raise MapError(
                source,
                f"a row of {len(line)} cells",
                f"{len(rows[0])} cells, as on line {row_lines[0]}",
                number,
                min(len(line), len(rows[0])) + 1,
            )
        rows.append(line)
        row_lines.append(number)
        if len(rows) > MAX_SIDE:
            raise MapError(
                source,
                f"more than {MAX_SIDE} rows",
                f"at most {MAX_SIDE} (the size limit)",
                number,
                1,
            )
    if not rows:
        raise MapError(source, "no grid rows", f"at least one row of {TEXT_EXPECTED}", 1, 1)
    height = len(rows)
    blocked = np.array(
        [np.frombuffer(row.encode("ascii"), dtype=np.uint8) for row in reversed(rows)]
    )
    blocked = blocked == ord(TEXT_OBSTACLE)
    if blocked.all():
        raise MapError(source, "no free cell", "at least one '.' or 'S'", row_lines[0], 1)
    start_cell: Cell | None = None if start is None else (start[1], height - 1 - start[0])
    return Grid(blocked, start_cell, comments)


def parse_movingai(text: str, source: str = "<map>") -> Grid:
    """Parse a MovingAI benchmark ``.map`` file."""
    lines = text_lines(text)  # the header loop reads up to 'map', the rows loop the rest
    header: dict[str, tuple[int, int]] = {}  # key -> (value, line)
    number = 0
    for number, raw in enumerate(lines, start=1):
        words = raw.split()
        if not words:
            continue
        key = words[0].lower()
        if key == "map" and len(words) == 1:
            break
        shown = quoted(raw.strip())
        if key == "type":
            if len(words) != 2:
                raise MapError(source, shown, "'type octile'", number, 1)
            continue
        if key not in ("height", "width"):
            raise MapError(source, shown, "'height N', 'width N' or 'map'", number, 1)
        if len(words) != 2 or not _HEADER_NUMBER.fullmatch(words[1]):
            raise MapError(
                source, shown, f"'{key} N' with N a whole number in ASCII digits", number, 1
            )
        value = int(words[1])
        if not 1 <= value <= MAX_SIDE:
            raise MapError(
                source,
                f"{key} {value}",
                f"a {key} from 1 to {MAX_SIDE} (the size limit)",
                number,
                len(raw) - len(raw.lstrip()) + len(key) + 2,
            )
        header[key] = (value, number)
    else:
        raise MapError(
            source, "the end of the header", "a line 'map' before the rows", number + 1, 1
        )
    for key in ("height", "width"):
        if key not in header:
            raise MapError(source, f"no '{key}' line", f"'{key} N' in the header", number, 1)
    height, height_line = header["height"]
    width, width_line = header["width"]
    # The rows: ``height`` lines, then only blank lines; more rows are counted, not kept.
    body: list[str] = []
    extra = blank_run = 0
    for raw in lines:
        if len(body) < height:
            body.append(raw)
        elif raw.strip(_PADDING):
            extra += blank_run + 1
            blank_run = 0
        else:
            blank_run += 1
    if not extra:
        while body and not body[-1].strip(_PADDING):
            body.pop()
    if len(body) + extra != height:
        raise MapError(
            source,
            f"{len(body) + extra} map row{'' if len(body) + extra == 1 else 's'}",
            f"{height}, as 'height' on line {height_line} says",
            number + min(len(body), height) + 1,
            1,
        )
    blocked = np.zeros((height, width), dtype=bool)
    for index, row in enumerate(body):
        line_number = number + 1 + index
        if len(row) != width:
            raise MapError(
                source,
                f"a row of {len(row)} cells",
                f"{width}, as 'width' on line {width_line} says",
                line_number,
                min(len(row), width) + 1,
            )
        y = height - 1 - index
        for column, ch in enumerate(row, start=1):
            if ch in MOVINGAI_BLOCKED:
                blocked[y, column - 1] = True
            elif ch not in MOVINGAI_PASSABLE:
                raise MapError(source, _show(ch), MOVINGAI_EXPECTED, line_number, column)
    if blocked.all():
        raise MapError(source, "no passable cell", "at least one '.', 'G' or 'S'", number + 1, 1)
    return Grid(blocked)


def format_text(grid: Grid) -> str:
    """The text format of ``grid``; :func:`parse_text` reads it back equal."""
    chars = np.where(grid.blocked, ord(TEXT_OBSTACLE), ord(TEXT_FREE)).astype(np.uint8)
    if grid.start is not None and grid.is_free(*grid.start):
        x, y = grid.start
        chars[y, x] = ord(TEXT_START)
    lines = [f";{comment}" for comment in grid.comments]
    lines.extend(row.tobytes().decode("ascii") for row in chars[::-1])
    return "\n".join(lines) + "\n"


def format_movingai(grid: Grid) -> str:
    """The MovingAI format of ``grid`` (comments and start are not kept)."""
    chars = np.where(grid.blocked, ord("@"), ord(".")).astype(np.uint8)
    rows = [row.tobytes().decode("ascii") for row in chars[::-1]]
    return f"type octile\nheight {grid.height}\nwidth {grid.width}\nmap\n" + "\n".join(rows) + "\n"
