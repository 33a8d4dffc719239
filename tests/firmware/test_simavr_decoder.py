"""Decoding simavr's UART output: exact unwrapping, and junk never becoming a protocol line."""

from __future__ import annotations

import re

from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.robot.protocol import Done, Obstacle, Position, Ready, Text, parse_line
from ccpp_tui.robot.simavr import (
    CHUNK_BYTES,
    EMULATOR_PREFIX,
    MAX_LINE_BYTES,
    UNDECODED_PREFIX,
    SimavrDecoder,
)

GREEN = "\x1b[32m"
RESET = "\x1b[0m"

#: Standard error of Debian 12's simavr 1.6 running a probe sketch on an atmega2560 that did
#: println("READY"); 300 letters a..z then println(); write("x\x01\x1f\x7f\x80\xfe\xffy\n").
CAPTURED = (
    b"\x1b[32mREADY..\n\x1b[0m\x1b[32m"
    + bytes((ord("a") + i % 26) for i in range(256))
    + b"\n\x1b[0m\x1b[32m"
    + bytes((ord("a") + i % 26) for i in range(256, 300))
    + b"..\n\x1b[0m\x1b[32mx..\x7f\x80\xfe\xffy.\n\x1b[0m"
)


def feed_lines(data: bytes) -> list[str]:
    """Split a byte stream into lines as the robot link does: on \\n, \\r stripped, UTF-8."""
    return [raw.rstrip(b"\r").decode("utf-8", errors="replace") for raw in data.split(b"\n")]


def decode_stream(data: bytes) -> list[str]:
    decoder = SimavrDecoder()
    return [line for raw in feed_lines(data) for line in decoder(raw)]


def render_like_simavr(uart: bytes) -> bytes:
    """A model of simavr 1.6's UART log: 256-byte buffer, bytes below 0x20 shown as '.'."""
    out = bytearray()
    buffer = bytearray()
    for byte in uart:
        buffer.append(0x2E if byte < 0x20 else byte)
        if byte == 0x0A or len(buffer) == CHUNK_BYTES:
            out += GREEN.encode() + buffer + b"\n" + RESET.encode()
            buffer.clear()
    return bytes(out)


def shown(line: bytes) -> str:
    """What simavr can tell of a UART line: control bytes become '.'."""
    return bytes(0x2E if b < 0x20 else b for b in line).decode("utf-8", errors="replace")


def test_the_captured_simavr_output() -> None:
    letters = "".join(chr(ord("a") + i % 26) for i in range(300))
    assert decode_stream(CAPTURED) == ["READY", letters, "x..\x7f\ufffd\ufffd\ufffdy"]
    # The model the property tests use renders that probe exactly as simavr did.
    probe = b"READY\r\n" + letters.encode() + b"\r\n" + b"x\x01\x1f\x7f\x80\xfe\xffy\n"
    assert render_like_simavr(probe) == CAPTURED[: -len(RESET)] + RESET.encode()


def test_protocol_lines_come_out_bare() -> None:
    decoder = SimavrDecoder()
    assert decoder(f"{GREEN}READY..") == ["READY"]
    assert decoder(f"{RESET}{GREEN}POS,3,4..") == ["POS,3,4"]
    assert decoder(f"{RESET}{GREEN}OBS,10,200.") == ["OBS,10,200"]  # a bare \n ending
    assert decoder(f"{RESET}{GREEN}DONE..") == ["DONE"]
    assert decoder(RESET) == []  # the reset after the last line, alone at the end
    assert not decoder.holding


def test_simavr_banner_lines_are_free_text() -> None:
    decoder = SimavrDecoder()
    assert decoder("Loaded 3276 .text at address 0x0") == [
        EMULATOR_PREFIX + "Loaded 3276 .text at address 0x0"
    ]
    assert decoder(f"{RESET}Loaded 30 .data") == [EMULATOR_PREFIX + "Loaded 30 .data"]
    assert decoder("signal caught, simavr terminating") == [
        EMULATOR_PREFIX + "signal caught, simavr terminating"
    ]


def test_a_crash_is_explained() -> None:
    (line,) = SimavrDecoder()("avr_gdb_init listening on port 1234")
    assert line.startswith(EMULATOR_PREFIX) and "crashed" in line and "1234" in line


def test_unknown_decorations_are_not_uart_lines() -> None:
    decoder = SimavrDecoder()
    for raw in [
        "POS,3,4",  # no colour at all
        "POS,3,4..",
        "\x1b[31mPOS,3,4..",  # another colour
        "\x1b[32 mPOS,3,4..",
        f"x{GREEN}POS,3,4..",  # text before the colour
        f"{GREEN}POS,3,4\x1b[0m..",  # an escape inside the payload
        f"{GREEN}POS,\t3,4..",
        f"{RESET}{RESET}{GREEN}POS,3,4..",
        f"{GREEN}",
        "Loaded 3276 .text at address 0x0 POS,1,2",
        f"{GREEN}POS,3,4",  # short of 256 bytes, yet no line end
    ]:
        out = decoder(raw)
        assert len(out) == 1 and out[0].startswith(UNDECODED_PREFIX), raw
        assert "\x1b" not in out[0]
        assert isinstance(parse_line(out[0], (5000, 5000)), Text)


def test_a_long_line_is_joined_from_its_chunks() -> None:
    decoder = SimavrDecoder()
    first = "POS,1,2" + " " * (CHUNK_BYTES - 7)
    assert decoder(GREEN + first) == []
    assert decoder.holding
    # The rest makes the whole line junk, whatever the first chunk looked like.
    assert decoder(RESET + GREEN + "junk..") == [first + "junk"]
    assert not decoder.holding


def test_a_full_chunk_ending_in_a_dot_may_continue() -> None:
    # 256 bytes ending in "." may be a cut at a "." or control byte: the next
    # chunk is joined, so a tail cannot pass for a line of its own.
    decoder = SimavrDecoder()
    assert decoder(GREEN + "x" * (CHUNK_BYTES - 1) + ".") == []
    assert decoder(RESET + GREEN + "POS,3,4..") == ["x" * (CHUNK_BYTES - 1) + ".POS,3,4"]


def test_a_cut_line_without_its_end_is_flagged() -> None:
    decoder = SimavrDecoder()
    assert decoder(GREEN + "a" * CHUNK_BYTES) == []
    out = decoder("signal caught, simavr terminating")
    assert out[0].startswith(UNDECODED_PREFIX) and "without its end" in out[0]
    assert out[1].startswith(EMULATOR_PREFIX)


def test_an_endless_line_is_dropped_and_decoding_recovers() -> None:
    decoder = SimavrDecoder()
    out: list[str] = []
    for _ in range(MAX_LINE_BYTES // CHUNK_BYTES + 3):
        out += decoder(GREEN + "z" * CHUNK_BYTES)
    assert out == [f"{EMULATOR_PREFIX}a UART line over {MAX_LINE_BYTES} bytes was dropped"]
    assert decoder(RESET + GREEN + "zz..") == []  # the end of the dropped line
    assert decoder(RESET + GREEN + "POS,0,0..") == ["POS,0,0"]


def could_be_protocol(line: str) -> bool:
    """Whether the protocol parser takes ``line`` for a message (valid or malformed)."""
    return not isinstance(parse_line(line), Text)


def is_message(line: str) -> bool:
    """Whether the protocol parser takes ``line`` for a valid READY, POS, OBS or DONE."""
    return isinstance(parse_line(line), Ready | Position | Obstacle | Done)


printable_ascii = st.binary().map(lambda b: bytes(c % 95 + 32 for c in b))
uart_line = st.one_of(
    st.tuples(st.integers(0, 4095), st.integers(0, 4095)).map(
        lambda c: f"POS,{c[0]},{c[1]}".encode()
    ),
    st.sampled_from([b"READY", b"DONE", b"OBS,1,2", b"PAUSED"]),
    printable_ascii,
    st.binary(max_size=600).map(lambda b: bytes(c % 128 for c in b).replace(b"\n", b"")),
)


@given(lines=st.lists(uart_line, max_size=12))
def test_any_ascii_uart_lines_round_trip(lines: list[bytes]) -> None:
    # Lines of n bytes with (n + 2) % 256 == 0 end on a full chunk, which the
    # decoder joins with the next line on purpose (see the test above).
    lines = [line for line in lines if (len(line) + 2) % CHUNK_BYTES]
    uart = b"".join(line + b"\r\n" for line in lines)
    assert decode_stream(render_like_simavr(uart)) == [shown(line) for line in lines]


@given(uart=st.binary(max_size=2000))
def test_no_byte_stream_makes_a_protocol_line_it_did_not_send(uart: bytes) -> None:
    sent = {shown(line) for line in re.split(rb"\r?\n", uart)}
    sent |= {s.removesuffix(".") for s in sent}  # the \r ambiguity simavr leaves
    for line in decode_stream(render_like_simavr(uart)):
        if could_be_protocol(line):
            assert line in sent


decorated = st.text(
    alphabet=st.sampled_from(list("\x1b[]032m.;POSBDNERYA,-19 \t\x00\x7f\ufffdé")), max_size=40
)


@given(lines=st.lists(decorated, max_size=8))
def test_decoding_junk_never_crashes_or_invents_a_message(lines: list[str]) -> None:
    decoder = SimavrDecoder()
    strict = re.compile(r"(\x1b\[0m)?\x1b\[32m([^\x00-\x1f]*)")
    for raw in lines:
        out = decoder(raw)
        assert all(isinstance(line, str) for line in out)
        for line in out:
            if line.startswith((EMULATOR_PREFIX, UNDECODED_PREFIX)):
                assert "\x1b" not in line
                assert not could_be_protocol(line)
            elif could_be_protocol(line):
                assert strict.fullmatch(raw) is not None, raw


def mutations() -> st.SearchStrategy[list[tuple[int, str, str]]]:
    edit = st.tuples(
        st.integers(0, 1000),
        st.sampled_from(["insert", "delete", "replace"]),
        st.sampled_from(list("\x1b[]0123m.;xP, \t\x00\r")),
    )
    return st.lists(edit, min_size=1, max_size=3)


def damaged(line: str, edits: list[tuple[int, str, str]]) -> str:
    for where, how, ch in edits:
        spot = where % (len(line) + 1)
        if how == "insert":
            line = line[:spot] + ch + line[spot:]
        elif how == "delete":
            line = line[:spot] + line[spot + 1 :]
        else:
            line = line[:spot] + ch + line[spot + 1 :]
    return line


#: What simavr prints for one UART line shorter than its buffer, and nothing else.
SIMAVR_LINE = re.compile(r"(?:\x1b\[0m)?\x1b\[32m([^\x00-\x1f]*)\.")


@given(x=st.integers(0, 999), y=st.integers(0, 999), edits=mutations())
def test_a_damaged_line_is_a_message_only_if_simavr_could_have_printed_it(
    x: int, y: int, edits: list[tuple[int, str, str]]
) -> None:
    raw = damaged(f"{RESET}{GREEN}POS,{x},{y}..", edits)
    out = SimavrDecoder()(raw)
    rendering = SIMAVR_LINE.fullmatch(raw)
    if rendering is not None:
        # A line simavr prints for some UART line: exactly that line comes out.
        assert out == [rendering.group(1).removesuffix(".")]
    else:
        # Anything else is free text, never a message, not even a malformed one.
        assert len(out) == 1
        assert not could_be_protocol(out[0]), raw
