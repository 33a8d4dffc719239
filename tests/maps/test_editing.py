"""The edit model: shapes rasterised by cell centres, strokes, undo and redo, resize, save."""

from __future__ import annotations

import itertools
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.maps.document import (
    CellsEdit,
    ChangedOnDisk,
    EditRefused,
    GridEdit,
    MapDocument,
)
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.maps.shapes import (
    Tool,
    ellipse_cells,
    line_cells,
    rectangle_cells,
    shape_cells,
    square_corner,
)


def cells(xs: np.ndarray, ys: np.ndarray) -> set[tuple[int, int]]:
    return set(zip(xs.tolist(), ys.tolist(), strict=True))


def test_rectangle_fills_its_box_whichever_corner_comes_first() -> None:
    box = {(x, y) for x in range(2, 6) for y in range(1, 4)}
    assert cells(*rectangle_cells((2, 1), (5, 3))) == box
    assert cells(*rectangle_cells((5, 3), (2, 1))) == box
    assert cells(*rectangle_cells((5, 1), (2, 3))) == box


def test_ellipse_blocks_exactly_the_cells_whose_centre_it_covers() -> None:
    a, b = (1, 2), (9, 6)  # box from x = 0.5 to 9.5, y = 1.5 to 6.5
    cx, cy, rx, ry = 5.0, 4.0, 4.5, 2.5
    expected = {
        (x, y)
        for x in range(-2, 14)
        for y in range(-2, 10)
        if ((x - cx) / rx) ** 2 + ((y - cy) / ry) ** 2 <= 1
    }
    assert cells(*ellipse_cells(a, b)) == expected
    # The ends of the axes are in, the box's corners are out.
    assert {(1, 4), (9, 4), (5, 2), (5, 6)} <= expected
    assert not {(1, 2), (9, 2), (1, 6), (9, 6)} & expected


def test_small_ellipses_are_never_empty() -> None:
    assert cells(*ellipse_cells((3, 3), (3, 3))) == {(3, 3)}
    assert cells(*ellipse_cells((3, 3), (4, 3))) == {(3, 3), (4, 3)}


def test_circle_is_square_and_symmetric() -> None:
    assert square_corner((2, 2), (5, 9)) == (9, 9)
    assert square_corner((8, 8), (7, 1)) == (1, 1)
    got = cells(*shape_cells(Tool.CIRCLE, (0, 0), (6, 2)))
    assert got == cells(*ellipse_cells((0, 0), (6, 6)))
    assert got == {(y, x) for x, y in got} == {(6 - x, y) for x, y in got}
    assert (3, 3) in got and (0, 3) in got and (0, 0) not in got


@given(
    st.tuples(st.integers(-20, 20), st.integers(-20, 20)),
    st.tuples(st.integers(-20, 20), st.integers(-20, 20)),
)
def test_line_is_4_connected_from_end_to_end(a: tuple[int, int], b: tuple[int, int]) -> None:
    line = list(line_cells(a, b))
    assert line[0] == a and line[-1] == b
    assert len(line) == abs(b[0] - a[0]) + abs(b[1] - a[1]) + 1
    for (x0, y0), (x1, y1) in itertools.pairwise(line):
        assert abs(x1 - x0) + abs(y1 - y0) == 1


def test_toggle_undo_redo() -> None:
    doc = MapDocument.blank(5, 4)
    assert not doc.dirty and not doc.can_undo
    doc.toggle((1, 2))
    assert doc.grid.blocked[2, 1] and doc.dirty and doc.undo_label == "toggle cell"
    doc.toggle((1, 2))
    assert not doc.grid.blocked[2, 1]
    doc.undo()
    assert doc.grid.blocked[2, 1]
    doc.undo()
    assert not doc.grid.blocked.any() and not doc.dirty
    assert doc.undo() is None
    doc.redo()
    assert doc.grid.blocked[2, 1] and doc.dirty
    doc.toggle((0, 0))
    assert not doc.can_redo  # a new edit forgets the undone ones


def test_shape_is_one_undo_step_and_clipped_to_the_map() -> None:
    doc = MapDocument.blank(10, 10)
    edit = doc.fill_shape(Tool.ELLIPSE, (-3, -3), (4, 4))
    assert isinstance(edit, CellsEdit) and edit.label == "draw ellipse"
    inside = cells(*ellipse_cells((-3, -3), (4, 4)))
    assert {(x, y) for x, y in inside if x >= 0 and y >= 0} == cells(
        *np.nonzero(doc.grid.blocked)[::-1]
    )
    doc.undo()
    assert not doc.grid.blocked.any()


def test_drawing_what_is_already_there_records_nothing() -> None:
    doc = MapDocument(Grid.from_rows(["##", ".."]))
    assert doc.fill_shape(Tool.RECTANGLE, (0, 1), (1, 1)) is None
    assert not doc.can_undo and not doc.dirty


def test_brush_drag_is_one_step_and_paints_the_line_between_samples() -> None:
    doc = MapDocument.blank(12, 6)
    doc.begin_stroke((1, 1))
    doc.stroke_to((6, 1))  # a jump: the cells between are painted too
    doc.stroke_to((6, 4))
    doc.stroke_to((6, 1))  # over itself: no change
    edit = doc.end_stroke()
    assert isinstance(edit, CellsEdit) and edit.label == "paint"
    painted = {(x, 1) for x in range(1, 7)} | {(6, y) for y in range(1, 5)}
    assert cells(*np.nonzero(doc.grid.blocked)[::-1]) == painted
    assert edit.rows(doc.grid.width) == {1, 2, 3, 4}
    doc.undo()
    assert not doc.grid.blocked.any()
    doc.redo()
    assert cells(*np.nonzero(doc.grid.blocked)[::-1]) == painted


def test_stroke_starting_on_an_obstacle_erases() -> None:
    doc = MapDocument(Grid.from_rows(["###", "###"]))
    doc.begin_stroke((0, 0))
    doc.stroke_to((2, 0))
    assert doc.end_stroke().label == "erase"
    assert doc.grid.blocked.tolist() == [[False] * 3, [True] * 3]


def test_start_is_refused_on_an_obstacle_and_undoable() -> None:
    doc = MapDocument(Grid.from_rows(["S.#", "..."]))
    with pytest.raises(EditRefused, match=r"\(2, 1\) is an obstacle"):
        doc.set_start((2, 1))
    with pytest.raises(EditRefused, match="outside"):
        doc.set_start((3, 0))
    assert not doc.can_undo
    doc.set_start((1, 0))
    assert doc.grid.start == (1, 0)
    assert doc.set_start((1, 0)) is None
    doc.undo()
    assert doc.grid.start == (0, 1)


def test_an_obstacle_over_the_start_removes_it_in_the_same_step() -> None:
    doc = MapDocument(Grid.from_rows(["...", ".S."]))
    doc.fill_shape(Tool.RECTANGLE, (0, 0), (2, 0))
    assert doc.grid.start is None
    doc.undo()
    assert doc.grid.start == (1, 0)
    doc.begin_stroke((1, 0), True)
    doc.end_stroke()
    assert doc.grid.start is None
    doc.undo()
    assert doc.grid.start == (1, 0)


def test_resize_keeps_cells_by_coordinates_and_undoes() -> None:
    doc = MapDocument(Grid.from_rows(["#...", "..S.", "#..#"]))
    original = doc.grid.copy()
    edit = doc.resize(6, 2)
    assert isinstance(edit, GridEdit)
    assert doc.grid.size == (6, 2)
    assert doc.grid.blocked.tolist() == [
        [True, False, False, True, False, False],
        [False, False, False, False, False, False],
    ]
    assert doc.grid.start == (2, 1)
    doc.resize(2, 2)
    assert doc.grid.start is None  # (2, 1) no longer fits
    doc.toggle((1, 1))
    doc.undo()
    doc.undo()
    doc.undo()
    assert doc.grid == original
    doc.redo()
    assert doc.grid.size == (6, 2) and doc.grid.start == (2, 1)
    with pytest.raises(EditRefused, match="width must be from 1"):
        doc.resize(0, 5)


def test_clear_frees_everything_keeps_the_start() -> None:
    doc = MapDocument(Grid.from_rows(["#S#", "###"]))
    doc.clear()
    assert not doc.grid.blocked.any() and doc.grid.start == (1, 1)
    doc.undo()
    assert doc.grid.blocked.sum() == 5


def test_at_least_200_undo_levels_and_revision_tracks_content() -> None:
    doc = MapDocument.blank(30, 30)
    revisions = [doc.revision]
    for i in range(250):
        doc.toggle((i % 30, i // 30))
        revisions.append(doc.revision)
    assert len(set(revisions)) == 251
    for expected in reversed(revisions[-201:-1]):
        doc.undo()
        assert doc.revision == expected
    assert doc.grid.blocked.sum() == 50


def test_dropped_undo_steps_still_count_as_unsaved() -> None:
    doc = MapDocument(Grid.blank(4, 4), undo_levels=3)
    for x in range(4):
        doc.toggle((x, 0))
    while doc.undo():
        pass
    assert doc.grid.blocked[0, 0] and doc.dirty  # the first toggle can no longer be undone


def test_save_and_reload_round_trip_marks_saved(tmp_path: Path) -> None:
    target = tmp_path / "room.txt"
    doc = MapDocument(Grid.from_rows([".#.", "S.."]), target)
    doc.grid.comments.append(" kept")
    doc.toggle((2, 0))
    assert doc.dirty
    doc.save()
    assert not doc.dirty
    loaded = load_map(target)
    assert loaded == doc.grid and loaded.comments == [" kept"]
    doc.undo()
    assert doc.dirty  # back to content that is not on disk
    doc.redo()
    assert not doc.dirty


def test_failed_save_leaves_the_old_file_and_the_dirty_mark(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "map.txt"
    target.write_text("...\n.S.\n")
    doc = MapDocument(load_map(target), target)
    doc.toggle((0, 0))

    def disk_full(src: str, dst: str) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", disk_full)
    with pytest.raises(OSError, match="No space"):
        doc.save()
    assert target.read_text() == "...\n.S.\n"
    assert doc.dirty
    assert [p.name for p in tmp_path.iterdir()] == ["map.txt"]  # no temporary left behind


def test_save_needs_a_path_for_an_untitled_map(tmp_path: Path) -> None:
    doc = MapDocument.blank(3, 3)
    with pytest.raises(ValueError, match="no file"):
        doc.save()
    doc.save(tmp_path / "new.map")
    assert doc.name == "new.map" and load_map(tmp_path / "new.map").size == (3, 3)


edits = st.lists(
    st.one_of(
        st.tuples(st.just("toggle"), st.integers(0, 7), st.integers(0, 5)),
        st.tuples(
            st.sampled_from(["rectangle", "ellipse", "circle"]),
            st.tuples(st.integers(-2, 9), st.integers(-2, 7)),
            st.tuples(st.integers(-2, 9), st.integers(-2, 7)),
        ),
        st.tuples(st.just("start"), st.integers(0, 7), st.integers(0, 5)),
        st.tuples(st.just("resize"), st.integers(1, 10), st.integers(1, 8)),
        st.tuples(st.just("clear"), st.none(), st.none()),
    ),
    max_size=25,
)


@given(edits)
def test_undo_all_then_redo_all_replays_every_state(script: list[tuple]) -> None:
    doc = MapDocument(Grid.from_rows(["..#.....", "........", ".S..##..", "........"]))
    states = [doc.grid.copy()]
    for op, p, q in script:
        try:
            if op == "toggle":
                edit = doc.toggle((p, q))
            elif op == "start":
                edit = doc.set_start((p, q))
            elif op == "resize":
                edit = doc.resize(p, q)
            elif op == "clear":
                edit = doc.clear()
            else:
                edit = doc.fill_shape(Tool(op), p, q)
        except EditRefused:
            continue
        if edit is not None:
            states.append(doc.grid.copy())
    for state in reversed(states[:-1]):
        doc.undo()
        assert doc.grid == state
    assert not doc.dirty
    for state in states[1:]:
        doc.redo()
        assert doc.grid == state


def test_a_map_without_a_free_cell_is_not_saved(tmp_path: Path) -> None:
    target = tmp_path / "full.txt"
    doc = MapDocument.blank(2, 2, target)
    doc.fill_shape(Tool.RECTANGLE, (0, 0), (1, 1))
    with pytest.raises(EditRefused, match="no free cell"):
        doc.save()
    assert not target.exists() and doc.dirty


def test_a_save_refuses_to_replace_what_another_program_wrote_unless_told(
    tmp_path: Path,
) -> None:
    target = tmp_path / "m.txt"
    target.write_text("....\n.S..\n")
    document = MapDocument.open(target)
    document.toggle((0, 0))
    assert not document.changed_on_disk()
    target.write_text("....\n..S.\n")  # the same size: the modification time tells
    assert document.changed_on_disk() and document.changed_on_disk(tmp_path / "." / "m.txt")
    assert not document.changed_on_disk(tmp_path / "other.txt")
    with pytest.raises(ChangedOnDisk):
        document.save()
    assert target.read_text() == "....\n..S.\n" and document.dirty
    document.save(replace_changed=True)
    assert load_map(target).blocked[0, 0] and not document.changed_on_disk()
    target.unlink()  # removed: nothing a save would lose
    assert not document.changed_on_disk()
