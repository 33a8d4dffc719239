"""The robot's line protocol: bytes in, whole lines out, lines parsed into events.

Robot to host, one ASCII line per message, ending in ``\\n`` or ``\\r\\n``:

* ``READY``: the firmware has booted (it also follows every reset).
* ``POS,<x>,<y>``: the robot is now on cell (x, y), y up from the bottom.
* ``OBS,<x>,<y>``: the robot found an obstacle that is not on the map.
* ``DONE``: the robot has finished its path.
* Any other line is free text, shown in the log.

Case and the spaces around a line and around its fields are ignored.  A line
whose first field is one of the four keywords but does not fit it (``POS,3``,
``POS,a,b``, ``DONE,7``, a cell outside the map) is *malformed*: counted and
logged, never fatal.  Host to robot: :data:`COMMANDS`.

:class:`LineBuffer` does the byte framing itself rather than relying on
``Serial.readline()``, which with a timeout hands back partial lines
(pyserial #248): a chunk boundary may fall anywhere, even inside a UTF-8
sequence, and never changes the lines that come out.
"""

from __future__ import annotations

import unicodedata
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ccpp_tui.maps.grid import Cell

if TYPE_CHECKING:
    from ccpp_tui.planner import Plan

#: Host-to-robot commands, sent as ``COMMAND\n``.
COMMANDS = ("PAUSE", "RESUME", "STOP")

#: Longest line kept, in bytes; a protocol line is about 15.  Longer lines
#: (a robot printing binary junk with no newline) are cut here, so the
#: buffer's memory stays bounded whatever arrives.
MAX_LINE_BYTES = 4096


@dataclass(frozen=True, slots=True)
class Ready:
    pass


@dataclass(frozen=True, slots=True)
class Position:
    cell: Cell


@dataclass(frozen=True, slots=True)
class Obstacle:
    cell: Cell


@dataclass(frozen=True, slots=True)
class Done:
    pass


@dataclass(frozen=True, slots=True)
class Text:
    """A line that is not a protocol message: the robot's own chatter."""


@dataclass(frozen=True, slots=True)
class Malformed:
    """A protocol keyword whose fields do not fit; ``reason`` says how."""

    reason: str


@dataclass(frozen=True, slots=True)
class Corrupt:
    """A line that failed the version-2 check (:mod:`ccpp_tui.robot.feeder`): it changes nothing."""

    reason: str


@dataclass(frozen=True, slots=True)
class Control:
    """A checked version-2 line that changes no coverage (``ACK``, ``WAIT``, ``HERE``, ...)."""

    kind: str


@dataclass(frozen=True, slots=True)
class Drove:
    """The host's finding: the robot's step count proves it drove over these cells unreported."""

    cells: tuple[Cell, ...]


@dataclass(frozen=True, slots=True)
class Rerouted:
    """The host's finding: a new route from ``step``, replanned (``plan``) or resumed (``None``)."""

    route: int
    step: int
    reason: str
    obstacle: Cell | None
    plan: Plan | None


@dataclass(frozen=True, slots=True)
class SensorFault:
    """The host's finding: obstacles on every side the robot on ``cell`` could leave by.

    Taking ``obstacle``, the last of them, would wall the robot in; the host
    paused the robot instead (a bumper stuck closed reports every cell).
    """

    cell: Cell
    obstacle: Cell


Event = (
    Ready
    | Position
    | Obstacle
    | Done
    | Text
    | Malformed
    | Corrupt
    | Control
    | Drove
    | Rerouted
    | SensorFault
)


@dataclass(frozen=True, slots=True)
class Sent:
    """A command the host sent to the robot (``FeedLine.line`` is the command)."""


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """A line about the feed rather than from the robot, e.g. a command's stderr.

    ``warning`` marks one the user must see even when lines are not shown,
    such as a recording that stopped because the disk is full.
    """

    warning: bool = False


@dataclass(frozen=True, slots=True)
class FeedLine:
    """One line of the log: ``t`` seconds since the link started.

    ``cut`` is True for a line the reader cut for being longer than it keeps
    (``line`` is the head it kept, ``event`` is :class:`Malformed`).
    """

    t: float
    line: str
    event: Event | Sent | Diagnostic
    cut: bool = False

    @property
    def from_robot(self) -> bool:
        return not isinstance(self.event, Sent | Diagnostic | Drove | Rerouted | SensorFault)


_READY = Ready()
_DONE = Done()
_TEXT = Text()
_CELL_MESSAGES: dict[str, type[Position] | type[Obstacle]] = {"POS": Position, "OBS": Obstacle}
_BARE_MESSAGES: dict[str, Event] = {"READY": _READY, "DONE": _DONE}


def parse_line(line: str, size: tuple[int, int] | None = None) -> Event:
    """Parse one line (without its ending) into an event.

    ``size`` is the map's ``(width, height)``; with it, a cell outside the
    map makes the message malformed.  Never raises.
    """
    fields = line.split(",")
    keyword = fields[0].strip().upper()
    bare = _BARE_MESSAGES.get(keyword)
    if bare is not None:
        if len(fields) == 1:
            return bare
        return Malformed(f"{keyword} takes no fields")
    kind = _CELL_MESSAGES.get(keyword)
    if kind is None:
        return _TEXT
    if len(fields) != 3:
        return Malformed(f"{keyword} needs 2 fields, x and y, got {len(fields) - 1}")
    try:
        x = _whole_number(fields[1])
        y = _whole_number(fields[2])
    except ValueError:
        return Malformed(f"{keyword} fields must be whole numbers")
    if size is not None and not (0 <= x < size[0] and 0 <= y < size[1]):
        return Malformed(f"({x}, {y}) is outside the {size[0]}x{size[1]} map")
    return kind((x, y))


def _whole_number(field: str) -> int:
    text = field.strip()
    # int() alone would accept "1_0", "+1", and non-ASCII digits such as "٣".
    digits = text[1:] if text.startswith("-") else text
    if not digits.isascii() or not digits.isdigit():
        raise ValueError(field)
    return int(text)


def command_bytes(command: str) -> bytes:
    """The bytes that send ``command`` (one of :data:`COMMANDS`) to the robot."""
    normal = command.strip().upper()
    if normal not in COMMANDS:
        raise ValueError(f"unknown robot command {command!r}; expected one of {COMMANDS}")
    return normal.encode("ascii") + b"\n"


class LineBuffer:
    """Split a byte stream, delivered in chunks of any size, into lines.

    ``feed`` returns the whole lines completed by a chunk as ``(text, cut)``
    pairs: ``text`` has its ``\\n`` and any ``\\r`` before it removed and is
    decoded as UTF-8 with undecodable bytes replaced; ``cut`` is True when
    the line was longer than ``max_bytes`` and only its first ``max_bytes``
    were kept (the rest, up to the next ``\\n``, is discarded).  Memory
    stays under ``max_bytes`` plus one chunk.  The result never depends on
    how the stream was chunked.
    """

    def __init__(self, max_bytes: int = MAX_LINE_BYTES) -> None:
        if max_bytes < 1:
            raise ValueError("max_bytes must be at least 1")
        self.max_bytes = max_bytes
        self._pending = bytearray()
        # True while discarding the tail of a line that was already cut.
        self._cutting = False
        #: lines cut so far
        self.cut_count = 0

    @property
    def pending(self) -> int:
        """Bytes held that are not yet a whole line."""
        return len(self._pending)

    def feed(self, data: bytes) -> list[tuple[str, bool]]:
        lines: list[tuple[str, bool]] = []
        start = 0
        end = len(data)
        while start < end:
            newline = data.find(b"\n", start)
            stop = end if newline < 0 else newline
            if self._cutting:
                if newline >= 0:
                    self._cutting = False
            else:
                room = self.max_bytes - len(self._pending)
                if stop - start > room:
                    self._pending += data[start : start + room]
                    lines.append((self._take(), True))
                    self.cut_count += 1
                    self._cutting = newline < 0
                else:
                    self._pending += data[start:stop]
                    if newline >= 0:
                        lines.append((self._take(), False))
            if newline < 0:
                break
            start = newline + 1
        return lines

    def _take(self) -> str:
        raw = bytes(self._pending)
        self._pending.clear()
        return raw.rstrip(b"\r").decode("utf-8", errors="replace")


#: Unicode categories never written to a terminal as they are: control
#: characters (C0, DEL, C1: ESC starts colour, title and clipboard sequences,
#: and U+009B is an 8-bit CSI), format characters (bidi overrides that reorder
#: what is shown), line and paragraph separators, and lone surrogates (which
#: a recording's JSON may hold and no terminal encoding can write).
_HIDDEN_CATEGORIES = frozenset({"Cc", "Cf", "Zl", "Zp", "Cs"})


def _escape(char: str) -> str:
    code = ord(char)
    if code <= 0xFF:
        return f"\\x{code:02x}"
    return f"\\u{code:04x}" if code <= 0xFFFF else f"\\U{code:08x}"


#: ``str.translate`` table for the characters below U+00A0, built once:
#: the common case (ASCII with an ESC) never calls ``unicodedata``.
_LOW_ESCAPES = {
    code: _escape(chr(code)) for code in range(0xA0) if code < 0x20 or 0x7F <= code <= 0x9F
}


def visible(text: str) -> str:
    """``text`` with every control character shown as an escape (``\\x1b``), never raw.

    Whatever a robot, a command's standard error or a recording sends, the
    result is safe to print on a terminal: it holds no character of the
    :data:`_HIDDEN_CATEGORIES` (ESC becomes the four characters ``\\x1b``,
    U+202E becomes ``\\u202e``).  Other text, backslashes included, is kept.
    """
    shown = text.translate(_LOW_ESCAPES)
    if shown.isascii():
        return shown
    return "".join(
        _escape(char) if unicodedata.category(char) in _HIDDEN_CATEGORIES else char
        for char in shown
    )


def log_line(item: FeedLine) -> str:
    """How a log shows a line: ``>`` sent, ``!`` about the feed, ``x`` malformed, then the line.

    The app's Monitor log and ``monitor --echo`` both print lines this way.
    The line is passed through :func:`visible`, so bytes from the robot never
    reach the terminal as escape sequences.
    """
    event = item.event
    line = visible(item.line)
    if isinstance(event, Malformed):
        return f"{item.t:9.2f} x {line}    <- malformed: {visible(event.reason)}"
    if isinstance(event, Corrupt):
        # repr() shows control characters as escapes, as visible() does.
        return f"{item.t:9.2f} x {item.line!r}    <- corrupt: {visible(event.reason)}"
    about_the_feed = isinstance(event, Diagnostic | SensorFault)
    mark = ">" if isinstance(event, Sent) else "!" if about_the_feed else " "
    return f"{item.t:9.2f} {mark} {line}"
