"""Unwrap the robot's UART lines from simavr's output, so an emulated Mega 2560 can be monitored.

``simavr -m atmega2560 -f 16000000 firmware.elf`` (simavr 1.6, Debian 12)
does not pass the UART's bytes through.  It collects them into a buffer and
prints the buffer on standard error when the firmware writes ``\\n`` or when
256 bytes have piled up, as ``ESC[32m`` + buffer + ``\\n`` + ``ESC[0m``,
with every byte below 0x20 (``\\r``, ``\\n``, ``ESC``, ...) shown as ``.``.
So the firmware's ``POS,3,4\\r\\n`` arrives as the line
``ESC[0m ESC[32m POS,3,4..`` (without the spaces), the ``ESC[0m`` being the
colour reset that closed the line before it.  On standard output simavr
prints its own banner lines (``Loaded 3276 .text at address 0x0``).

:class:`SimavrDecoder` undoes exactly that and nothing looser:

* A *UART chunk* is a line made of an optional ``ESC[0m``, then ``ESC[32m``,
  then a payload with no character below 0x20 in it.  A payload of 256
  bytes was (or may have been) cut by the buffer and continues in the next
  chunk; the pieces are joined before the line is handed on.  A shorter
  payload must end in ``.``, and ends a UART line: that ``.`` was the
  ``\\n``, and one more ``.`` before it was the ``\\r`` of ``\\r\\n``.
* simavr's own lines that it is known to print become free text
  ``simavr: ...``.
* Anything else (another colour, an escape inside the payload, text
  before the colour code, a payload without its line end) becomes free text
  ``simavr, not UART output: ...`` with control characters spelled out.

Free text never parses as a protocol message, so junk around or inside the
decorations can never turn into a valid ``POS``.  One ambiguity is simavr's
own: any control byte prints as ``.``, so a UART line that really ended in a
literal ``.`` or a control byte before its ``\\r\\n`` reads as if that byte
were the ``\\r``.  The firmware never sends such lines.
"""

from __future__ import annotations

import re

#: The colour simavr prints a UART chunk in, and the reset it prints after it.
UART_COLOUR = "\x1b[32m"
COLOUR_RESET = "\x1b[0m"
#: simavr prints its UART buffer when it holds this many bytes, newline or not.
CHUNK_BYTES = 256
#: Longest UART line put back together from chunks; longer ones are dropped.
MAX_LINE_BYTES = 4096
#: How simavr shows each byte below 0x20.
CONTROL_SHOWN_AS = "."

#: Text that marks a line as simavr's own or as not decodable (never a protocol keyword).
EMULATOR_PREFIX = "simavr: "
UNDECODED_PREFIX = "simavr, not UART output: "

#: simavr's own lines: the ELF loader's banner, its verbose start line, Ctrl-C.
EMULATOR_LINES = (
    re.compile(r"Loaded \d+ \.[a-z]+( at address 0x[0-9a-f]+)?"),
    re.compile(r"Starting [a-z0-9]+ - flashend [0-9a-f]+ ramend [0-9a-f]+ e2end [0-9a-f]+"),
    re.compile(r"signal caught, simavr terminating"),
)
#: What simavr prints when the firmware crashes (or with -g): it then waits for a
#: debugger and never exits by itself, so the line gets an explanation.
GDB_WAITING = re.compile(r"avr_gdb_init listening on port (\d+)")

#: Bytes simavr shows as "." (DEL and bytes from 0x80 up pass through as they are).
_SHOWN_AS_DOT = re.compile(r"[\x00-\x1f]")
_CONTROL = re.compile(r"[\x00-\x1f\x7f]")
_REPLACEMENT = "\ufffd"


def _spelled(text: str) -> str:
    """``text`` with control characters written as ``\\xNN``, so the log shows no colours."""
    return _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", text)


def _may_be_full_chunk(payload: str) -> bool:
    """Whether ``payload`` may have been exactly :data:`CHUNK_BYTES` bytes on the UART.

    The feed was decoded as UTF-8 with bad bytes replaced by U+FFFD, which
    stood for one to three bytes, so the byte count is a range.
    """
    encoded = len(payload.encode("utf-8"))
    replaced = payload.count(_REPLACEMENT)
    return encoded - 2 * replaced <= CHUNK_BYTES <= encoded


class SimavrDecoder:
    """A per-feed line decoder: one raw line of simavr's output in, the protocol lines it holds out.

    Stateful because a UART line longer than simavr's 256-byte buffer comes
    in several chunks; use one decoder per feed.
    """

    def __init__(self) -> None:
        self._held: list[str] = []
        self._held_bytes = 0
        # True while skipping the rest of a UART line that grew over MAX_LINE_BYTES.
        self._dropping = False

    def __call__(self, line: str) -> list[str]:
        payload = self._uart_payload(line)
        if payload is None:
            return self._not_uart(line)
        if _may_be_full_chunk(payload):
            return self._hold(payload)
        if payload.endswith(CONTROL_SHOWN_AS):
            return self._line_end(payload)
        # simavr ends a chunk short of 256 bytes only at a newline, shown as ".".
        return self._not_uart(line)

    @property
    def holding(self) -> bool:
        """Whether part of a long UART line is waiting for the rest."""
        return bool(self._held) or self._dropping

    def _uart_payload(self, line: str) -> str | None:
        rest = line.removeprefix(COLOUR_RESET)
        if not rest.startswith(UART_COLOUR):
            return None
        payload = rest[len(UART_COLOUR) :]
        if not payload or _SHOWN_AS_DOT.search(payload):
            return None
        return payload

    def _not_uart(self, line: str) -> list[str]:
        out = self._flush_held()
        text = line.removeprefix(COLOUR_RESET)
        if not text:
            return out  # the colour reset after the last UART chunk, alone at the end
        if any(pattern.fullmatch(text) for pattern in EMULATOR_LINES):
            out.append(EMULATOR_PREFIX + text)
        elif waiting := GDB_WAITING.fullmatch(text):
            out.append(
                f"{EMULATOR_PREFIX}{text}: the firmware crashed (or -g was given), and simavr"
                f" waits for avr-gdb on port {waiting.group(1)} instead of exiting"
            )
        else:
            out.append(UNDECODED_PREFIX + _spelled(line))
        return out

    def _hold(self, payload: str) -> list[str]:
        if self._dropping:
            return []
        self._held.append(payload)
        self._held_bytes += len(payload.encode("utf-8"))
        if self._held_bytes <= MAX_LINE_BYTES:
            return []
        self._held.clear()
        self._held_bytes = 0
        self._dropping = True
        return [f"{EMULATOR_PREFIX}a UART line over {MAX_LINE_BYTES} bytes was dropped"]

    def _line_end(self, payload: str) -> list[str]:
        if self._dropping:
            self._dropping = False
            return []
        text = "".join(self._held) + payload
        self._held.clear()
        self._held_bytes = 0
        text = text[:-1]  # the "\n"
        return [text.removesuffix(CONTROL_SHOWN_AS)]  # the "\r" of "\r\n", if there

    def _flush_held(self) -> list[str]:
        """A long UART line whose end never came (simavr went quiet): hand it on as cut."""
        self._dropping = False
        if not self._held:
            return []
        text = "".join(self._held)
        self._held.clear()
        self._held_bytes = 0
        return [f"{UNDECODED_PREFIX}a UART line without its end: {_spelled(text)}"]
