"""The one input error: what the user gave that cannot be used, where, and what was expected.

Every bad input (a map file, an option value, a recording, a file that cannot
be written) raises :class:`InputError` or a kind of it, such as
:class:`MapError`; ``cli.main`` prints it as one line and
exits with status 2, never with a traceback.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class InputError(Exception):
    """Input that cannot be used: its ``source`` (a file, an option), what was found and expected.

    ``line`` and ``column`` are 1-based and ``None`` when the problem is not
    at a place in a file (a missing file, an option value).
    """

    source: str
    found: str
    expected: str
    line: int | None = None
    column: int | None = None

    def __post_init__(self) -> None:
        super().__init__(str(self))

    def __str__(self) -> str:
        where = self.source
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        return printable(f"{where}: found {self.found}, expected {self.expected}")


class MapError(InputError):
    """A map that cannot be used, with where and why (an :class:`InputError` about a map)."""


def printable(text: str) -> str:
    """``text`` with every control character shown as an escape (``\\n``, ``\\x1b``).

    An error is one line on the user's terminal: a newline, or an escape
    sequence in a file name or a value, must neither break it nor reach the
    terminal as a command.
    """
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in text)


#: The most characters of the user's input an error message quotes.
QUOTE_LIMIT = 60


def quoted(text: str, limit: int = QUOTE_LIMIT) -> str:
    """``repr(text)``, cut to about ``limit`` characters so one bad line stays one short line."""
    if len(text) <= limit:
        return repr(text)
    return f"{text[:limit]!r}... ({len(text):,} characters)"
