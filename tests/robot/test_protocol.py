"""The line protocol parser and the line buffer."""

from __future__ import annotations

import unicodedata

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.robot.protocol import (
    Diagnostic,
    Done,
    FeedLine,
    LineBuffer,
    Malformed,
    Obstacle,
    Position,
    Ready,
    Sent,
    Text,
    command_bytes,
    log_line,
    parse_line,
    visible,
)

SIZE = (10, 5)


@pytest.mark.parametrize(
    ("line", "event"),
    [
        ("READY", Ready()),
        ("ready", Ready()),
        ("  Ready \t", Ready()),
        ("DONE", Done()),
        ("POS,3,4", Position((3, 4))),
        ("pos, 3 , 4 ", Position((3, 4))),
        (" POS,0,0\r", Position((0, 0))),
        ("OBS,9,4", Obstacle((9, 4))),
        ("obs,1,2", Obstacle((1, 2))),
        ("hello from the robot", Text()),
        ("", Text()),
        ("POSITION,3,4", Text()),
        ("READY steady", Text()),
        ("battery 7.2V", Text()),
    ],
)
def test_messages(line: str, event: object) -> None:
    assert parse_line(line, SIZE) == event


@pytest.mark.parametrize(
    "line",
    [
        "POS,3",
        "POS",
        "POS,",
        "POS,a,b",
        "POS,3,4,5",
        "POS,3.0,4",
        "POS,1_0,2",
        "POS,+1,2",
        "POS,٣,1",
        "POS,10,0",  # x == width
        "POS,0,5",  # y == height
        "POS,-1,0",
        "OBS,3",
        "OBS,x,1",
        "DONE,7",
        "READY,",
        "POS,3,\ufffd4",
    ],
)
def test_malformed(line: str) -> None:
    event = parse_line(line, SIZE)
    assert isinstance(event, Malformed)
    assert event.reason


@pytest.mark.parametrize("line", ["POSX,1,1", "READY!", "DONE.", "OBSTACLE AHEAD", "POSITION 3"])
def test_a_keyword_is_the_whole_first_field_so_longer_words_are_free_text(line: str) -> None:
    assert isinstance(parse_line(line, SIZE), Text)


def test_without_a_map_any_cell_is_accepted() -> None:
    assert parse_line("POS,100,200") == Position((100, 200))


def test_commands() -> None:
    assert command_bytes("pause") == b"PAUSE\n"
    assert command_bytes(" STOP ") == b"STOP\n"
    with pytest.raises(ValueError, match="unknown robot command"):
        command_bytes("JUMP")


def test_line_buffer_frames_lines_across_chunks() -> None:
    lines = LineBuffer()
    assert lines.feed(b"REA") == []
    assert lines.feed(b"DY\r\nPOS,1") == [("READY", False)]
    assert lines.pending == 5
    assert lines.feed(b",2\n\nDONE\n") == [("POS,1,2", False), ("", False), ("DONE", False)]
    assert lines.pending == 0


def test_line_buffer_replaces_bad_utf8_even_split_across_chunks() -> None:
    lines = LineBuffer()
    snowman = "☃".encode()
    assert lines.feed(snowman[:1]) == []
    assert lines.feed(snowman[1:] + b"\xff\n") == [("☃\ufffd", False)]


def test_line_buffer_cuts_long_lines_and_stays_bounded() -> None:
    lines = LineBuffer(max_bytes=8)
    out = []
    for _ in range(1000):
        out += lines.feed(b"x" * 100)
        assert lines.pending <= 8
    out += lines.feed(b"tail\nPOS,1,2\n")
    assert out == [("x" * 8, True), ("POS,1,2", False)]
    assert lines.cut_count == 1


def test_line_buffer_line_of_exactly_the_limit_is_not_cut() -> None:
    lines = LineBuffer(max_bytes=4)
    assert lines.feed(b"abcd") == []
    assert lines.feed(b"\nabcde\n") == [("abcd", False), ("abcd", True)]


# -- the chunking property ---------------------------------------------------------

_TOKENS = st.sampled_from(
    [
        *(b"READY", b"DONE", b"POS,", b"OBS,", b"pos", b",", b"3", b"12", b"-1", b" "),
        *(b"\r", b"\n", b"\r\n", b"\xff", "☃".encode(), b"\x00", b"x" * 20),
    ]
)
_STREAMS = st.lists(st.one_of(_TOKENS, st.binary(max_size=8)), max_size=60).map(b"".join)
LIMIT = 32


def _whole_lines(data: bytes) -> list[tuple[str, bool]]:
    """The reference framing: split the whole stream at once.

    A line is cut as soon as it overflows, so an unfinished last line that
    is already too long has been handed over (cut) too.
    """
    framed = []
    *whole, unfinished = data.split(b"\n")
    for raw in whole + ([unfinished] if len(unfinished) > LIMIT else []):
        cut = len(raw) > LIMIT
        text = raw[:LIMIT] if cut else raw
        framed.append((text.rstrip(b"\r").decode("utf-8", errors="replace"), cut))
    return framed


@given(_STREAMS, st.lists(st.integers(0, 10_000), max_size=30))
def test_any_chunking_gives_exactly_the_events_of_the_whole_lines(
    data: bytes, cuts: list[int]
) -> None:
    points = sorted({c % (len(data) + 1) for c in cuts})
    chunks = [data[a:b] for a, b in zip([0, *points], [*points, len(data)], strict=True)]
    lines = LineBuffer(max_bytes=LIMIT)
    framed = []
    for chunk in chunks:
        framed += lines.feed(chunk)
        assert lines.pending <= LIMIT
    expected = _whole_lines(data)
    assert framed == expected
    assert [parse_line(text, SIZE) for text, _ in framed] == [
        parse_line(text, SIZE) for text, _ in expected
    ]


# -- what reaches the terminal ---------------------------------------------------

#: What a terminal must never receive raw from the robot: control characters,
#: bidi and other format characters, line separators, lone surrogates.
UNSAFE = {"Cc", "Cf", "Zl", "Zp", "Cs"}


def _unsafe(text: str) -> list[str]:
    return [char for char in text if unicodedata.category(char) in UNSAFE]


@pytest.mark.parametrize(
    ("line", "shown"),
    [
        ("\x1b[31mred\x1b[0m", "\\x1b[31mred\\x1b[0m"),  # SGR colour
        ("\x1b]2;owned\x07", "\\x1b]2;owned\\x07"),  # OSC 2: the window title
        ("\x1b]52;c;aGk=\x1b\\", "\\x1b]52;c;aGk=\\x1b\\"),  # OSC 52: the clipboard
        ("\x9b31m", "\\x9b31m"),  # the 8-bit CSI
        ("abc\u202edef", "abc\\u202edef"),  # right-to-left override
        ("one\u2028two", "one\\u2028two"),
        ("nul\x00 del\x7f tab\t", "nul\\x00 del\\x7f tab\\x09"),
        ("POS,3,4 café ☃ \\ ok", "POS,3,4 café ☃ \\ ok"),  # text and backslashes stay
    ],
)
def test_control_characters_are_shown_as_escapes(line: str, shown: str) -> None:
    assert visible(line) == shown
    assert log_line(FeedLine(1.0, line, Text())).endswith(shown)


@given(st.binary(max_size=200), st.sampled_from([Text(), Sent(), Diagnostic(), Malformed("x")]))
def test_no_byte_from_the_robot_reaches_the_log_raw(data: bytes, event: object) -> None:
    framed = LineBuffer(max_bytes=LIMIT).feed(data + b"\n")
    for text, _cut in framed:
        shown = log_line(FeedLine(0.0, text, event))  # type: ignore[arg-type]
        assert not _unsafe(shown)


@given(st.text())
def test_no_character_of_any_text_reaches_the_log_raw(text: str) -> None:
    # Any str at all: a recording's JSON can hold lone surrogates and C1 codes.
    shown = log_line(FeedLine(0.0, text, parse_line(text, SIZE)))
    assert not _unsafe(shown)
    shown.encode("utf-8")  # printable on a UTF-8 terminal, surrogates and all
