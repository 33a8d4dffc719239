"""Map files built to break the reader: endless, huge, odd line ends, odd digits, odd text."""

from __future__ import annotations

from pathlib import Path

import pytest

from ccpp_tui.cli import main
from ccpp_tui.errors import MapError
from ccpp_tui.maps.load import MAX_MAP_BYTES, load_map, save_map
from ccpp_tui.maps.text import parse_map
from tests.helpers import run_capped


def error_of(text: str) -> MapError:
    with pytest.raises(MapError) as caught:
        parse_map(text, "m.txt")
    return caught.value


# -- a non-ASCII comment (issue 14, defect 1) ------------------------------------


def test_save_keeps_a_non_ascii_comment_as_utf8(tmp_path: Path) -> None:
    target = tmp_path / "k.txt"
    target.write_bytes("; café ☕ 地図\n....\n.S..\n".encode())
    save_map(load_map(target), target)
    assert target.read_bytes() == "; café ☕ 地図\n....\n.S..\n".encode()
    assert load_map(target).comments == [" café ☕ 地図"]


# -- endless and huge files (defect 4): one line, exit 2, within a memory cap ------


@pytest.mark.parametrize(
    "argv",
    [["plan", "/dev/zero"], ["plan", "/dev/urandom", "--json"], ["/dev/urandom"], ["/dev/zero"]],
    ids=["plan-zero", "plan-urandom", "app-urandom", "app-zero"],
)
def test_an_endless_map_file_is_one_line_and_exit_2(argv: list[str]) -> None:
    # The app entry (no command) reads the map before Textual starts, so it ends here too.
    result = run_capped(argv)
    assert result.returncode == 2, result.stderr[-2000:]
    assert result.stderr.count("\n") == 1
    assert f"found more than {MAX_MAP_BYTES:,} bytes" in result.stderr
    assert "Traceback" not in result.stderr


def test_a_file_one_byte_over_the_limit_is_refused_and_one_at_it_is_read(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    big = tmp_path / "big.txt"
    row = b"." * 4096 + b"\r\n"
    rows = row * 4096
    big.write_bytes(b";" + b" " * (MAX_MAP_BYTES - len(rows) - 2) + b"\n" + rows)
    assert big.stat().st_size == MAX_MAP_BYTES
    assert load_map(big).size == (4096, 4096)
    with big.open("ab") as handle:
        handle.write(b"\n")
    assert main(["plan", str(big)]) == 2
    assert capsys.readouterr().err == (
        f"ccpp-tui: {big}: found more than {MAX_MAP_BYTES:,} bytes, "
        "expected a map file of at most 4096x4096 cells (the size limit)\n"
    )


# -- line ends (defect 14) -------------------------------------------------------


def test_a_form_feed_in_a_comment_does_not_shift_later_line_numbers() -> None:
    error = error_of("; page\f\n....\n....\n.x..\n")
    assert (error.line, error.column, error.found) == (4, 2, "'x'")


@pytest.mark.parametrize(
    ("char", "name"),
    [
        ("\f", "a form feed (U+000C)"),
        ("\v", "a vertical tab (U+000B)"),
        ("\x85", "a next-line character (NEL) (U+0085)"),
        ("\u2028", "a line separator (U+2028)"),
        ("\u2029", "a paragraph separator (U+2029)"),
        ("\r", "a carriage return (U+000D)"),
        ("\x1c", "character U+001C"),
    ],
)
def test_a_line_breaking_character_inside_a_row_is_named_where_it_is(char: str, name: str) -> None:
    error = error_of(f"; {char} in a comment is fine\n....\n..{char}.\n....\n")
    assert (error.line, error.column, error.found) == (3, 3, name)
    movingai = error_of(f"type octile\nheight 2\nwidth 3\nmap\n...\n.{char}.\n")
    assert (movingai.line, movingai.column, movingai.found) == (6, 2, name)


def test_crlf_line_ends_are_line_ends_in_both_formats() -> None:
    assert parse_map("; c\r\n.S.\r\n#..\r\n").size == (3, 2)
    grid = parse_map("type octile\r\nheight 2\r\nwidth 3\r\nmap\r\n...\r\n@..\r\n")
    assert grid.size == (3, 2) and grid.blocked[0, 0]


# -- MovingAI header numbers (defects 8 and 15) -----------------------------------


@pytest.mark.parametrize("number", ["³", "²", "٣", "３", "1²", "+3", "-3", "3.0", "0x10"])
def test_a_header_number_is_ascii_digits_only(number: str) -> None:
    error = error_of(f"type octile\nheight {number}\nwidth 3\nmap\n...\n")
    assert (error.line, error.column) == (2, 1)
    assert error.expected == "'height N' with N a whole number in ASCII digits"


def test_five_thousand_digits_are_an_error_not_a_python_limit() -> None:
    error = error_of(f"type octile\nheight {'9' * 5000}\nwidth 3\nmap\n...\n")
    assert error.line == 2
    assert len(str(error)) < 200


def test_a_ten_megabyte_header_line_is_quoted_short(tmp_path: Path) -> None:
    error = error_of("type octile\n" + "x" * 10_000_000 + "\nmap\n")
    assert error.line == 2 and len(str(error)) < 200
    assert error.found == f"{'x' * 60!r}... (10,000,000 characters)"


def test_a_large_header_number_is_still_named_with_its_limit() -> None:
    error = error_of("type octile\nheight 123456789\nwidth 3\nmap\n")
    assert error.found == "height 123456789"
    assert error.expected == "a height from 1 to 4096 (the size limit)"


def test_an_empty_map_name_is_said_to_be_empty_not_a_directory(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(MapError) as caught:
        load_map("")
    assert str(caught.value) == "MAP: found an empty file name, expected a map file"
    for command in (["plan", ""], ["compare", ""], [""]):  # the app entry too
        assert main(command) == 2
        assert capsys.readouterr().err == (
            "ccpp-tui: MAP: found an empty file name, expected a map file\n"
        )
