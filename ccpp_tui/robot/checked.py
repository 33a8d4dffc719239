"""Checked lines: ``$BODY*HH``, NMEA 0183's framing with a CRC-8 for its check.

``HH`` is the CRC-8 of ``BODY`` in two upper-case hex digits: polynomial
0x07, initial value 0, no reflection, no final XOR (the ``crc`` library's
``Crc8.CCITT``, whose check value for ``123456789`` is 0xF4).  ``BODY`` is
printable ASCII without ``$`` or ``*``.  The CRC rather than NMEA's XOR:
it catches every error of an odd number of bits and every burst of up to 8
bits, where the XOR misses two flips of the same bit in different bytes;
other errors pass with a chance of 1 in 256.  Protocol version 2
(:mod:`ccpp_tui.robot.feeder`) sends every line this way.
"""

from __future__ import annotations

from crc import Calculator, Crc8

_CHECK = Calculator(Crc8.CCITT.value, optimized=True)
#: Upper case only: a case flip in a hex letter is a flipped bit, and must not pass.
_HEX = frozenset("0123456789ABCDEF")
#: The bytes a body may hold: printable ASCII but the framing's own ``$`` and ``*``.
_BODY_BYTES = frozenset(range(0x20, 0x7F)) - {ord("$"), ord("*")}


def checksum(body: str) -> int:
    """The CRC-8 of ``body`` (ASCII) that a checked line carries."""
    return int(_CHECK.checksum(body.encode("ascii")))


def frame(body: str) -> str:
    """The checked line ``$BODY*HH`` (without its line end)."""
    if not body.isascii() or any(ord(c) not in _BODY_BYTES for c in body):
        raise ValueError(f"a checked line's body is printable ASCII without $ or *: {body!r}")
    return f"${body}*{checksum(body):02X}"


def looks_checked(line: str) -> bool:
    """True for a line framed as a checked one, whether its check holds or not.

    That is ``$`` first or ``*`` third from last: one flipped bit cannot
    take both away, so a corrupted checked line still looks checked.
    """
    text = line[:-1] if line.endswith("\r") else line
    return text.startswith("$") or text[-3:-2] == "*"


def unframe(line: str) -> str | None:
    """The body of a checked line whose check holds; ``None`` for any other line.

    Never raises.  A ``\\r`` left at the end (a line ending in ``\\r\\r\\n``)
    is allowed; nothing else around the frame is.
    """
    text = line[:-1] if line.endswith("\r") else line
    if len(text) < 4 or text[0] != "$" or text[-3] != "*":
        return None
    body, digits = text[1:-3], text[-2:]
    if not (digits[0] in _HEX and digits[1] in _HEX):
        return None
    if any(ord(c) not in _BODY_BYTES for c in body):
        return None
    if int(digits, 16) != checksum(body):
        return None
    return body
