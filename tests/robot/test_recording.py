"""Recordings: what a full disk does to one, what replaces what, replays that match the live run."""

from __future__ import annotations

import json
import shlex
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import Plan
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.robot.link import LinkState
from ccpp_tui.robot.protocol import MAX_LINE_BYTES, Diagnostic
from ccpp_tui.robot.recording import Record, Recorder, RecordingError, iter_recording
from ccpp_tui.robot.sources import ExecSpec, ReplaySpec
from tests.robot.helpers import Watcher, fill_the_disk_under, plan_lines


def robot_sending(folder: Path, data: bytes) -> ExecSpec:
    """A robot that sends ``data`` and is gone: ``cat`` of a file holding it."""
    sent = folder / "sent.bin"
    sent.write_bytes(data)
    return ExecSpec(f"cat {shlex.quote(str(sent))}")


def live_then_replayed(
    folder: Path, grid: Grid, plan: Plan, data: bytes
) -> tuple[Watcher, Watcher, Path]:
    """A live run of a robot sending ``data``, recorded, and the replay of that recording."""
    recording = folder / "run.jsonl"
    recorder = Recorder(recording, "test")
    live = Watcher(grid, plan)
    assert live.link(robot_sending(folder, data), recorder=recorder).run().state is LinkState.ENDED
    assert recorder.close() is None
    replayed = Watcher(grid, plan)
    final = replayed.link(ReplaySpec(str(recording), speed=1000)).run()
    assert final.state is LinkState.ENDED
    return live, replayed, recording


def robot_lines(watcher: Watcher) -> list[tuple[str, object]]:
    return [(item.line, item.event) for item in watcher.lines if item.from_robot]


# -- 13: a replay is the live run, cut lines included ----------------------------------


def test_a_line_cut_for_length_replays_cut(tmp_path: Path, fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    # Cut at 4096 bytes, its head is a good POS: live, it is malformed, so must the replay be.
    long_pos = b"POS,0,0" + b" " * (2 * MAX_LINE_BYTES) + b"junk"
    data = b"READY\n" + long_pos + b"\nPOS,0,1\n" + b"x" * (3 * MAX_LINE_BYTES) + b"\nDONE\n"
    live, replayed, recording = live_then_replayed(tmp_path, grid, plan, data)
    assert live.state.malformed == 2 and live.state.positions == 1
    assert robot_lines(replayed) == robot_lines(live)
    assert replayed.state.summary() == live.state.summary()
    assert np.array_equal(replayed.state.reported, live.state.reported)
    cut = [record for record in iter_recording(recording) if record.cut]
    assert [len(record.line) for record in cut] == [MAX_LINE_BYTES, MAX_LINE_BYTES]


# Each example runs a command and a replay: fewer than the profile's usual count.
@settings(max_examples=25)
@given(st.lists(st.binary(max_size=40), max_size=12), st.binary(max_size=3))
def test_any_feed_replays_as_it_was_seen_live(pieces: list[bytes], tail: bytes) -> None:
    grid = Grid.from_rows(["....", "....", "...."])
    plan = plan_coverage(grid)
    data = b"\n".join([b"READY", *pieces, b"POS,1,1" + tail, b"DONE"]) + b"\n"
    with tempfile.TemporaryDirectory() as folder:
        live, replayed, _ = live_then_replayed(Path(folder), grid, plan, data)
    assert robot_lines(replayed) == robot_lines(live)
    assert replayed.state.summary() == live.state.summary()


# -- 2: a full disk stops the recording, not the run -----------------------------------


def test_a_full_disk_stops_the_recording_says_so_once_and_every_line_arrives(
    tmp_path: Path, room: tuple[Grid, Plan]
) -> None:
    grid, plan = room
    lines = plan_lines(plan)
    recorder = Recorder(tmp_path / "run.jsonl", "test")
    assert recorder.write([Record(0.0, "READY")]) is None
    fill_the_disk_under(recorder)
    data = "".join(line + "\n" for line in lines[1:]).encode()
    watcher = Watcher(grid, plan)
    final = watcher.link(robot_sending(tmp_path, data), recorder=recorder).run()
    assert final.state is LinkState.ENDED
    warnings = [
        item.line
        for item in watcher.lines
        if isinstance(item.event, Diagnostic) and item.event.warning
    ]
    assert len(warnings) == 1, warnings
    assert "stopped after 1 lines: no space left on device; the run goes on" in warnings[0]
    assert watcher.state.lines == len(lines) - 1 and watcher.state.done
    assert watcher.state.coverage == 1.0
    # Nothing more is written, nor said, by a recorder that has stopped.
    assert recorder.write([Record(9.0, "POS,1,1")]) is None and recorder.count == 1


def test_a_recorder_whose_header_cannot_be_written_is_an_error(tmp_path: Path) -> None:
    target = tmp_path / "run.jsonl"
    partial = tmp_path / "run.jsonl.partial"
    partial.symlink_to("/dev/full")  # never written through: O_NOFOLLOW
    with pytest.raises(RecordingError, match="cannot write recording"):
        Recorder(target, "test")
    assert not target.exists()


# -- 7: a recording replaces a file only when it holds something -----------------------


def test_a_recording_of_nothing_leaves_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "run.jsonl"
    target.write_text('{"t": 0, "line": "READY"}\n')
    recorder = Recorder(target, "test")
    assert recorder.write([]) is None
    assert recorder.close() == f"nothing was recorded; {target} is left as it was"
    assert target.read_text() == '{"t": 0, "line": "READY"}\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.jsonl"]


def test_a_recording_with_lines_replaces_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "run.jsonl"
    target.write_text('{"t": 0, "line": "OLD"}\n')
    recorder = Recorder(target, "test")
    recorder.write([Record(0.5, "NEW"), Record(0.75, "x" * 10, cut=True)])
    assert recorder.close() is None
    assert list(iter_recording(target)) == [Record(0.5, "NEW"), Record(0.75, "x" * 10, True)]


# -- one recording, one run -------------------------------------------------------------


def test_a_second_recorder_of_the_same_file_is_refused_and_the_first_stays_whole(
    tmp_path: Path,
) -> None:
    target = tmp_path / "run.jsonl"
    first = Recorder(target, "first")
    first.write([Record(0.5, "READY")])
    with pytest.raises(RecordingError, match="recorded by another run") as refused:
        Recorder(tmp_path / "." / "run.jsonl", "second")
    assert "\n" not in str(refused.value)
    first.write([Record(0.75, "DONE")])
    assert first.close() is None
    assert list(iter_recording(target)) == [Record(0.5, "READY"), Record(0.75, "DONE")]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.jsonl"]
    # Once the first is done, the file may be recorded again.
    again = Recorder(target, "again")
    again.write([Record(0.1, "POS,1,1")])
    assert again.close() is None
    assert list(iter_recording(target)) == [Record(0.1, "POS,1,1")]


def test_a_recorder_that_records_nothing_leaves_the_file_to_the_next(tmp_path: Path) -> None:
    target = tmp_path / "run.jsonl"
    first = Recorder(target, "first")
    assert first.close() == f"nothing was recorded; {target} is left as it was"
    second = Recorder(target, "second")
    second.write([Record(0.5, "READY")])
    assert second.close() is None
    assert list(iter_recording(target)) == [Record(0.5, "READY")]


# -- 4 and 11: reading ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "complaint"),
    [
        ('{"t": NaN, "line": "A"}\n', ":1: found time NaN, expected a number of seconds"),
        (
            '{"t": 0, "line": "A"}\n{"t": Infinity, "line": "B"}\n',
            ":2: found time Infinity, expected",
        ),
        ('{"t": 1e999, "line": "A"}\n', ":1: found time Infinity, expected"),
        ('{"t": 0, "line": "A", "cut": "yes"}\n', ', expected {"t": seconds, "line": text}'),
        ('{"t": ' + "9" * 5000 + ', "line": "A"}\n', ":1: found a line that is not a JSON object"),
        ("[" * 20_000 + "\n", ":1: found a line that is not a JSON object"),
        ('{"t": 0, "line": "' + "x" * 100_000 + '"}\n', ":1: found a line longer than"),
    ],
    ids=["nan", "infinity", "overflow", "cut", "digits", "nesting", "long"],
)
def test_bad_records_are_refused_with_the_line(tmp_path: Path, text: str, complaint: str) -> None:
    path = tmp_path / "bad.jsonl"
    path.write_text(text)
    with pytest.raises(RecordingError, match="^" + str(path)) as raised:
        list(iter_recording(path))
    assert complaint in str(raised.value)


def test_not_utf8_is_refused_with_the_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.jsonl"
    path.write_bytes(b'{"t": 0, "line": "A"}\n{"t": 1, "line": "\xff"}\n')
    with pytest.raises(RecordingError, match=":2: found bytes that are not UTF-8 text"):
        list(iter_recording(path))


def test_a_recording_streams_a_record_at_a_time(tmp_path: Path) -> None:
    path = tmp_path / "run.jsonl"
    path.write_text('{"t": 0, "line": "A"}\n{"t": 1, "line": "B"}\nnot json\n')
    records = iter_recording(path)
    assert next(records) == Record(0.0, "A")  # read before the bad line is reached
    assert next(records) == Record(1.0, "B")
    with pytest.raises(RecordingError, match=":3: found a line that is not a JSON object"):
        next(records)


def test_lone_surrogates_survive_a_recording(tmp_path: Path) -> None:
    # JSON may hold them (a hand-made recording); a re-recording keeps them.
    target = tmp_path / "run.jsonl"
    recorder = Recorder(target, "test")
    recorder.write([Record(0.0, "a\ud800b")])
    recorder.close()
    assert list(iter_recording(target)) == [Record(0.0, "a\ud800b")]
    json.loads(target.read_text().splitlines()[1])
