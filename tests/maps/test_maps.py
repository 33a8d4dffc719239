"""Map files: both formats, every error with its place, round trips, fuzzing."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.errors import MapError
from ccpp_tui.maps.grid import MAX_SIDE, Grid
from ccpp_tui.maps.load import load_map, save_map
from ccpp_tui.maps.text import format_movingai, format_text, parse_map, parse_map_bytes
from tests.strategies import grids


def error_of(text: str | bytes) -> MapError:
    with pytest.raises(MapError) as caught:
        if isinstance(text, bytes):
            parse_map_bytes(text, "m.txt")
        else:
            parse_map(text, "m.txt")
    return caught.value


def test_text_format_y_is_up_and_start_is_read() -> None:
    grid = parse_map("; a comment\n\n#..\n.S.\n", "m.txt")
    assert grid.size == (3, 2)
    assert grid.blocked[1, 0] and not grid.blocked[0, 0]  # the first line is the top, y = 1
    assert grid.start == (1, 0)
    assert grid.comments == [" a comment"]


def test_default_start_is_lowest_then_leftmost_free_cell() -> None:
    grid = parse_map("...\n#.#\n", "m.txt")
    assert grid.start is None
    assert grid.effective_start == (1, 0)


@given(grid=grids(max_side=12), fill=st.booleans())
def test_the_default_start_is_the_first_free_cell(grid: Grid, fill: bool) -> None:
    if fill:  # no free cell at all
        grid = Grid(np.ones_like(grid.blocked))
    assert grid.default_start() == next(grid.free_cells(), None)


@pytest.mark.parametrize(
    ("text", "line", "column", "found", "expected"),
    [
        ("...\n..\n", 2, 3, "a row of 2 cells", "3 cells, as on line 1"),
        ("...\n.x.\n", 2, 2, "'x'", "'.', '#' or 'S'"),
        ("S..\n..S\n", 2, 3, "a second 'S'", "one start at most (first: line 1, column 1)"),
        ("", 1, 1, "no grid rows", "at least one row"),
        ("; only a comment\n\n", 1, 1, "no grid rows", "at least one row"),
        ("###\n###\n", 1, 1, "no free cell", "at least one '.' or 'S'"),
        ("..\t.\n", 1, 3, "a tab (U+0009)", "'.', '#' or 'S'"),
    ],
)
def test_text_errors_name_line_column_found_expected(
    text: str, line: int, column: int, found: str, expected: str
) -> None:
    error = error_of(text)
    assert (error.line, error.column) == (line, column)
    assert error.found == found
    assert expected in error.expected
    assert str(error).startswith(f"m.txt:{line}:{column}: found {found}, expected ")


def test_binary_junk_is_a_map_error() -> None:
    assert error_of(b"..\n.\x00.\n").found == "binary data (a NUL byte)"
    error = error_of(b"...\n\xff\xfe.\n")
    assert (error.line, error.column) == (2, 1)
    assert "binary data" in error.found


def test_size_limit() -> None:
    wide = "." * (MAX_SIDE + 1) + "\n"
    error = error_of(wide)
    assert (error.line, error.column) == (1, MAX_SIDE + 1)
    assert "size limit" in error.expected
    tall = ".\n" * (MAX_SIDE + 1)
    assert error_of(tall).line == MAX_SIDE + 1
    header = f"type octile\nheight {MAX_SIDE + 1}\nwidth 4\nmap\n"
    error = error_of(header)
    assert error.line == 2 and "size limit" in error.expected


def test_missing_file_and_directory(tmp_path: Path) -> None:
    with pytest.raises(MapError, match="no such file"):
        load_map(tmp_path / "nope.txt")
    with pytest.raises(MapError, match="a directory"):
        load_map(tmp_path)


def test_movingai_is_detected_by_header_not_name(tmp_path: Path) -> None:
    path = tmp_path / "room.txt"
    path.write_text("type octile\nheight 2\nwidth 3\nmap\n.@G\nTSW\n")
    grid = load_map(path)
    assert grid.size == (3, 2)
    assert grid.blocked.tolist() == [[True, False, True], [False, True, False]]
    assert grid.start is None


@pytest.mark.parametrize(
    ("text", "line", "found"),
    [
        ("type octile\nheight 3\nwidth 3\nmap\n...\n...\n", 7, "2 map rows"),
        ("type octile\nheight 1\nwidth 3\nmap\n...\n...\n", 6, "2 map rows"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n", 6, "1 map row"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n....\n", 6, "a row of 4 cells"),
        ("type octile\nheight 1\nwidth 3\nmap\n.x.\n", 5, "'x'"),
        ("type octile\nheight two\nwidth 3\nmap\n...\n", 2, "'height two'"),
        ("type octile\nwidth 3\nmap\n...\n", 3, "no 'height' line"),
        ("type octile\nheight 1\nwidth 3\n", 4, "the end of the header"),
        ("type octile\nheight 1\nwidth 2\nmap\n@@\n", 5, "no passable cell"),
    ],
)
def test_movingai_header_disagreeing_with_rows(text: str, line: int, found: str) -> None:
    error = error_of(text)
    assert error.line == line
    assert error.found == found


def test_text_round_trip_keeps_start_and_comments(tmp_path: Path) -> None:
    grid = Grid.from_rows(["#..", ".S#"])
    grid.comments = [" kept"]
    path = tmp_path / "m.txt"
    save_map(grid, path)
    again = load_map(path)
    assert again == grid
    assert again.comments == [" kept"]


def test_save_is_atomic(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "m.txt"
    path.write_text("...\n")
    original = path.read_bytes()

    def fail(*_args: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError, match="No space"):
        save_map(Grid.blank(5, 5), path)
    assert path.read_bytes() == original
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.txt"]  # no temp file left


@given(grids(max_side=12), st.booleans())
def test_round_trip_both_formats(grid: Grid, with_start: bool) -> None:
    if with_start:
        grid.start = next(grid.free_cells())
    assert parse_map(format_text(grid)) == grid
    again = parse_map(format_movingai(grid))
    assert np.array_equal(again.blocked, grid.blocked)


@given(st.binary(max_size=200))
def test_arbitrary_bytes_give_a_map_or_a_map_error(data: bytes) -> None:
    try:
        grid = parse_map_bytes(data, "fuzz")
    except MapError as error:
        assert str(error).startswith("fuzz")
    else:
        assert grid.free_count > 0


@given(st.text(alphabet=".#S;@GTOW \n\r\tx", max_size=120) | st.text(max_size=80))
def test_arbitrary_text_gives_a_map_or_a_map_error(text: str) -> None:
    try:
        grid = parse_map(text, "fuzz")
    except MapError:
        pass
    else:
        assert grid.free_count > 0
        assert grid.start is None or grid.is_free(*grid.start)


def test_real_movingai_maps_load(movingai: Path) -> None:
    for path in sorted(movingai.glob("*.map")):
        grid = load_map(path)
        header = path.read_text().splitlines()[1:3]
        assert header == [f"height {grid.height}", f"width {grid.width}"]
