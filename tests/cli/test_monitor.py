"""The headless monitor against full disks, stuck outputs, hostile feeds and bad recording targets.

The memory tests run the monitor in a subprocess whose address space is
capped (``resource.setrlimit``), so a regression fails the test rather than
taking the machine's memory.
"""

from __future__ import annotations

import itertools
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from ccpp_tui.cli import main
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.robot.recording import iter_recording
from tests.helpers import MAPS_DIR, REPO

ROOM = MAPS_DIR / "room.txt"
#: the address space a monitor under test may have (it needs about 360 MB of it)
MEMORY_CAP = 1 << 30
#: the promise: the monitor's resident memory stays under this whatever the feed (the
#: compiled planners' runtime, numba with LLVM, is about 140 MB of it before any line)
PROMISED_RSS = 256 << 20


def monitor(
    *args: str,
    stdout: int,
    stderr: int,
    file_size: int | None = None,
    map_path: Path = ROOM,
) -> subprocess.Popen[bytes]:
    """``ccpp-tui monitor MAP ARGS --no-ui`` (room.txt by default) in a memory-capped subprocess.

    ``file_size`` caps the files it writes (RLIMIT_FSIZE, with SIGXFSZ
    ignored, so a write past it fails as on a full disk).  SIGINT is given
    its default action: the tests send it as ctrl+C, and a suite started in
    the background by a shell (``pytest &``, ``nohup``) would otherwise hand
    the monitor an ignored SIGINT, which Python then leaves ignored.
    """

    def limits() -> None:
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))
        if file_size is not None:
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
            resource.setrlimit(resource.RLIMIT_FSIZE, (file_size, file_size))

    return subprocess.Popen(
        [sys.executable, "-m", "ccpp_tui", "monitor", str(map_path), *args, "--no-ui"],
        stdout=stdout,
        stderr=stderr,
        preexec_fn=limits,
        cwd=REPO,
    )


def resident_peak(pid: int) -> int:
    """The process's peak resident memory so far, in bytes (0 once it is gone)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return 0
    for line in status.splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
    return 0


def finish(process: subprocess.Popen[bytes], timeout: float = 60) -> tuple[bytes, bytes]:
    """Its output once it exits; kills it (and fails) if it does not in time."""
    try:
        out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        process.communicate()
        pytest.fail(f"the monitor did not exit within {timeout} s")
    return out or b"", err or b""


def simulator_feed(*options: str) -> str:
    return f"{sys.executable} -m ccpp_tui simulate {ROOM} --stdout --rate 0 --boot 0 " + " ".join(
        options
    )


def write_recording(path: Path, lines: list[str]) -> None:
    path.write_text(
        '{"format": "ccpp-tui recording", "version": 1}\n'
        + "".join(json.dumps({"t": i * 0.001, "line": line}) + "\n" for i, line in enumerate(lines))
    )


# -- 5: bounded memory, counters that never stall ----------------------------------


def read_slowly(process: subprocess.Popen[bytes], chunk: int) -> threading.Thread:
    """A thread that reads the process's output ``chunk`` bytes every 10 ms."""
    assert process.stdout is not None
    stream = process.stdout

    def read() -> None:
        while stream.read1(chunk):
            time.sleep(0.01)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    return reader


def test_memory_stays_bounded_when_the_output_is_slower_than_the_feed() -> None:
    # The probe's case, `monitor MAP --exec "yes POS,1" --no-ui | slow-reader`: each
    # malformed line is printed, and the output takes 400 KB/s, a tenth of that.
    process = monitor("--exec", "yes POS,1", stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    reader = read_slowly(process, 4096)
    peak = 0
    until = time.monotonic() + 5.0
    while time.monotonic() < until and process.poll() is None:
        peak = max(peak, resident_peak(process.pid))
        time.sleep(0.05)
    assert process.poll() is None, "the monitor ended early"
    assert peak < PROMISED_RSS, f"peak resident memory {peak >> 20} MB"
    # Stopping works, though the link may be waiting to hand over a batch.
    os.kill(process.pid, signal.SIGINT)
    process.wait(timeout=60)
    reader.join(5)
    assert process.returncode == 130


def test_ctrl_c_on_a_slow_output_stops_without_printing_the_backlog() -> None:
    # 10 KB/s: the backlog of skipped-line reports (some 600 KB) took a minute
    # to print after ctrl+C; now the lines still waiting are dropped and counted.
    process = monitor("--exec", "yes POS,1", stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    reader = read_slowly(process, 100)
    time.sleep(3.0)  # let the backlog fill (the monitor runs on its own meanwhile)
    assert process.poll() is None, "the monitor ended early"
    os.kill(process.pid, signal.SIGINT)
    process.wait(timeout=30)
    reader.join(30)
    assert process.returncode == 130


def test_an_unread_output_neither_grows_memory_nor_stalls_the_counters(tmp_path: Path) -> None:
    fed = tmp_path / "fed"
    # A million malformed lines as fast as a pipe goes, then DONE; `touch` runs
    # only once the monitor has read (nearly) all of it.
    feed = f"yes POS,1 | head -n 1000000; echo DONE; touch {fed}"
    process = monitor(
        *("--exec", feed, "--until-done", "--json"),
        stdout=subprocess.PIPE,
        # --json sends the progress and malformed lines to stderr: nobody reads it yet.
        stderr=subprocess.PIPE,
    )
    peak = 0
    deadline = time.monotonic() + 120
    while not fed.exists() and process.poll() is None and time.monotonic() < deadline:
        peak = max(peak, resident_peak(process.pid))
        time.sleep(0.05)
    peak = max(peak, resident_peak(process.pid))
    assert fed.exists(), "the feed stalled while the output was not read"
    out, err = finish(process)
    assert process.returncode == 0, err[-2000:]
    summary = json.loads(out.splitlines()[-1])
    assert summary["lines"] == 1_000_001 and summary["malformed"] == 1_000_000
    assert summary["done"] is True
    assert peak < PROMISED_RSS, f"peak resident memory {peak >> 20} MB"
    assert b"lines not shown: the output is slower than the feed]" in err


def test_a_reader_that_goes_away_stops_the_monitor_quietly() -> None:
    # `monitor ... | head -3`: the pipe closes, and the monitor ends as a tool SIGPIPE stopped.
    process = monitor("--exec", "yes POS,1", stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert process.stdout is not None
    for _ in range(3):
        assert process.stdout.readline()
    process.stdout.close()
    try:
        _, err = process.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        process.kill()
        process.communicate()
        pytest.fail("the monitor went on after its reader went away")
    assert process.returncode == 141
    assert b"Traceback" not in err


# -- signals: SIGTERM and SIGHUP do what ctrl+C does ---------------------------------


def wait_until(condition: Callable[[], bool], what: str, timeout: float = 30) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.02)


def gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


@pytest.mark.parametrize(
    ("stop", "status"),
    [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)],
    ids=["INT", "TERM", "HUP"],
)
def test_a_stop_signal_ends_the_command_keeps_the_recording_and_prints_the_summary(
    tmp_path: Path, stop: signal.Signals, status: int
) -> None:
    child = tmp_path / "child.pid"
    recording = tmp_path / "run.jsonl"
    feed = f"echo $$ > {child}; while :; do echo POS,1,1; sleep 0.02; done"
    process = monitor(
        *("--exec", feed, "--record", str(recording), "--json"),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    partial = recording.with_name("run.jsonl.partial")
    wait_until(lambda: partial.exists() and partial.read_bytes().count(b"\n") > 3, "lines")
    pid = int(child.read_text())
    os.kill(process.pid, stop)
    out, err = finish(process)
    assert process.returncode == status, err[-2000:]
    assert b"Traceback" not in err
    assert gone(pid), "the --exec command was left running"
    assert recording.exists() and not partial.exists()
    records = list(iter_recording(recording))
    summary = json.loads(out.splitlines()[-1])
    assert summary["lines"] >= len(records) > 0
    assert b"reached" in err  # the last progress line


@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGHUP], ids=["TERM", "HUP"])
def test_a_stop_signal_before_any_line_leaves_no_partial_recording(
    tmp_path: Path, stop: signal.Signals
) -> None:
    child = tmp_path / "child.pid"
    recording = tmp_path / "run.jsonl"
    process = monitor(
        *("--exec", f"echo $$ > {child}; exec sleep 600", "--record", str(recording)),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    wait_until(lambda: child.exists() and child.read_text().strip() != "", "the command")
    wait_until(lambda: recording.with_name("run.jsonl.partial").exists(), "the recording")
    pid = int(child.read_text())
    os.kill(process.pid, stop)
    out, err = finish(process)
    assert process.returncode == 128 + stop, err[-2000:]
    assert gone(pid), "the --exec command was left running"
    assert list(tmp_path.iterdir()) == [child]
    assert b"reached 0/" in out


def test_a_second_monitor_recording_to_the_same_file_is_refused_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    recording = tmp_path / "run.jsonl"
    feed = "while :; do echo POS,1,1; sleep 0.02; done"
    first = monitor(
        *("--exec", feed, "--record", str(recording)),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    partial = recording.with_name("run.jsonl.partial")
    wait_until(lambda: partial.exists() and partial.read_bytes().count(b"\n") > 3, "lines")
    second = ["--exec", "echo POS,2,2", "--record", str(recording), "--no-ui"]
    status = main(["monitor", str(ROOM), *second])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and "being recorded by another run" in err, err
    os.kill(first.pid, signal.SIGINT)
    _, first_err = finish(first)
    assert first.returncode == 130, first_err[-2000:]
    assert b"recording not saved" not in first_err
    records = list(iter_recording(recording))
    assert records and {record.line for record in records} == {"POS,1,1"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.jsonl"]


# -- 2: a full disk stops the recording, not the run --------------------------------


def test_a_full_disk_stops_the_recording_not_the_run(tmp_path: Path) -> None:
    grid = load_map(ROOM)
    planned = len(plan_coverage(grid).path)
    record = tmp_path / "run.jsonl"
    process = monitor(
        *("--exec", simulator_feed(), "--record", str(record), "--until-done", "--json"),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        file_size=4096,  # room for the header and some records, not the run
    )
    out, err = finish(process)
    assert process.returncode == 0, err[-2000:]
    summary = json.loads(out.splitlines()[-1])
    assert summary["done"] is True and summary["positions"] == planned
    assert summary["coverage"] == 1.0
    said = [line for line in err.decode().splitlines() if line.startswith("ccpp-tui: ")]
    assert len(said) == 1, said
    assert f"recording to {record} stopped after" in said[0] and "file too large" in said[0]
    assert "the run goes on" in said[0]
    # What fitted is a whole recording, cut back to its last whole record.
    records = list(iter_recording(record))
    assert 0 < len(records) < summary["lines"]
    assert records[0].line == "READY"
    assert not record.with_name("run.jsonl.partial").exists()


# -- 4: recordings are read a line at a time ----------------------------------------


def test_a_replay_of_endless_or_huge_input_is_one_line(tmp_path: Path) -> None:
    huge = tmp_path / "huge.jsonl"
    with open(huge, "wb") as file:
        file.truncate(2 << 30)  # 2 GB of zeros, sparse: twice the memory cap
    for source, complaint in [
        ("/dev/zero", b"found a special file (not a regular file)"),
        (str(huge), b":1: found a line longer than"),
    ]:
        process = monitor("--replay", source, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        _, err = finish(process)
        assert process.returncode == 2, err[-2000:]
        assert err.count(b"\n") == 1 and complaint in err, err[-2000:]


def test_a_long_recording_replays_in_bounded_memory(tmp_path: Path) -> None:
    # 400,000 records: held as a list, some 130 MB; streamed, a few KB at a time.
    path = tmp_path / "long.jsonl"
    with open(path, "w") as file:
        file.write('{"format": "ccpp-tui recording", "version": 1}\n')
        file.writelines(itertools.repeat('{"t": 0.5, "line": "POS,1,1"}\n', 400_000))
        file.write('{"t": 1.0, "line": "DONE"}\n')
    process = monitor(
        *("--replay", str(path), "--replay-speed", "1000", "--until-done", "--json"),
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
    )
    peak = 0
    while process.poll() is None:
        peak = max(peak, resident_peak(process.pid))
        time.sleep(0.05)
    out, _ = finish(process)
    assert process.returncode == 0
    assert json.loads(out.splitlines()[-1])["lines"] == 400_001
    assert peak < PROMISED_RSS, f"peak resident memory {peak >> 20} MB"


#: A version-2 robot that, once placed, says OBS for COUNT cells of rows 100 on, in one burst.
OBSTACLE_BURST = """
import sys
from ccpp_tui.robot.checked import frame

def say(body):
    sys.stdout.write(frame(body) + "\\r\\n")
    sys.stdout.flush()

count, width = int(sys.argv[1]), int(sys.argv[2])
say("READY,0,2,256")
say("HERE,1,256")
hseq = sys.stdin.readline().split(",")[1]
say(f"ACK,2,{hseq},0,0,0")
sys.stdin.readline()
for i in range(count):
    say(f"OBS,{3 + i},0,{i % width},{100 + i // width}")
"""


def test_a_burst_of_obstacle_lines_costs_one_replan_in_bounded_memory(
    tmp_path: Path, movingai: Path
) -> None:
    # The probe's case: 3,000 checked OBS lines on a 256x256 map, which once replanned each
    # and held every plan (1.3 GB after a minute).  Only the cell the robot drives into can
    # be an obstacle, and the lines of a read cost one replan.
    robot = tmp_path / "burst.py"
    robot.write_text(OBSTACLE_BURST)
    process = monitor(
        *("--exec", f"{sys.executable} {robot} 3000 256", "--json"),
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        map_path=movingai / "Berlin_1_256.map",
    )
    peak = 0
    deadline = time.monotonic() + 60
    while process.poll() is None and time.monotonic() < deadline:
        peak = max(peak, resident_peak(process.pid))
        time.sleep(0.02)
    out, _ = finish(process)
    summary = json.loads(out.splitlines()[-1])
    assert summary["lines"] == 3003 and summary["malformed"] >= 2000
    assert summary["replans"] <= 1
    assert peak < PROMISED_RSS, f"peak resident memory {peak >> 20} MB"


# -- 7 and 9: what --record may replace --------------------------------------------


@pytest.fixture
def short_run(tmp_path: Path) -> Path:
    """A recording of a short run on room.txt, to replay."""
    path = tmp_path / "short.jsonl"
    write_recording(path, ["READY", "POS,1,1", "POS,1,2", "DONE"])
    return path


def record_run(replay: Path, target: Path | str, *options: str, map_path: Path = ROOM) -> int:
    replay_options = ["--replay", str(replay), "--replay-speed", "1000"]
    return main(
        ["monitor", str(map_path), "--no-ui", *replay_options, "--record", str(target), *options]
    )


def test_a_run_that_records_nothing_keeps_the_old_recording(
    tmp_path: Path, short_run: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    old = tmp_path / "good.jsonl"
    shutil.copy(short_run, old)
    before = old.read_bytes()
    missing = ["--port", str(tmp_path / "ttyNONE"), "--retry-for", "0.3"]
    status = main(["monitor", str(ROOM), "--no-ui", *missing, "--record", str(old)])
    assert status == 1
    assert old.read_bytes() == before
    assert f"nothing was recorded; {old} is left as it was" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.jsonl", "short.jsonl"]


def test_an_old_recording_is_replaced_by_a_new_one(tmp_path: Path, short_run: Path) -> None:
    old = tmp_path / "old.jsonl"
    write_recording(old, ["READY", "something else"])
    assert record_run(short_run, old) == 0
    assert [r.line for r in iter_recording(old)] == ["READY", "POS,1,1", "POS,1,2", "DONE"]


@pytest.mark.parametrize("kind", ["the map", "a link to the map", "notes"])
def test_the_map_or_a_file_that_is_not_a_recording_needs_force(
    tmp_path: Path, short_run: Path, capsys: pytest.CaptureFixture[str], kind: str
) -> None:
    room = tmp_path / "room.txt"
    shutil.copy(ROOM, room)
    target = room
    if kind == "a link to the map":
        target = tmp_path / "link.txt"
        target.symlink_to(room)
    elif kind == "notes":
        target = tmp_path / "notes.txt"
        target.write_text("my notes\n")
    before = target.read_bytes()
    assert record_run(short_run, target, map_path=room) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--force" in err
    assert ("found the map" if kind != "notes" else "found a file that is not a recording") in err
    assert target.read_bytes() == before
    # Asked for, it is done: through the link, the file it names is replaced.
    assert record_run(short_run, target, "--force", map_path=room) == 0
    assert [r.line for r in iter_recording(target)][:2] == ["READY", "POS,1,1"]
    if kind == "a link to the map":
        assert target.is_symlink() and room.read_bytes() == target.read_bytes()


@pytest.mark.parametrize("options", [[], ["--force"]])
def test_a_folder_or_a_special_file_is_refused_before_the_run(
    tmp_path: Path, short_run: Path, capsys: pytest.CaptureFixture[str], options: list[str]
) -> None:
    folder = tmp_path / "runs"
    folder.mkdir()
    for target, found in [(folder, "found a folder"), ("/dev/null", "found a special file")]:
        assert record_run(short_run, target, *options) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and found in err, err
    assert list(folder.iterdir()) == []
    assert not (tmp_path / "runs.partial").exists()


# -- 6 and 11: what a recording may hold --------------------------------------------


def test_escape_sequences_from_the_robot_never_reach_the_terminal(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    recording = tmp_path / "hostile.jsonl"
    write_recording(
        recording,
        ["READY", "\x1b]2;owned\x07", "\x1b]52;c;aGk=\x07", "POS,\x1b[2J1,1", "\x9b31mred", "DONE"],
    )
    args = ["monitor", str(ROOM), "--no-ui", "--replay", str(recording), "--replay-speed", "1000"]
    for echo in ([], ["--echo"]):
        assert main([*args, *echo]) == 0
        captured = capsys.readouterr()
        shown = captured.out + captured.err
        assert "\x1b" not in shown and "\x9b" not in shown and "\x07" not in shown
        assert "\\x1b" in shown
    assert "\\x1b]2;owned\\x07" in shown and "\\x9b31mred" in shown


@pytest.mark.parametrize("t", ["NaN", "Infinity", "-Infinity", "1e999", "1e10", "-1"])
def test_a_time_that_is_not_a_finite_number_of_seconds_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], t: str
) -> None:
    recording = tmp_path / "bad.jsonl"
    recording.write_text(f'{{"t": 0, "line": "READY"}}\n{{"t": {t}, "line": "DONE"}}\n')
    assert main(["monitor", str(ROOM), "--no-ui", "--replay", str(recording)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and ":2: found time" in err


RECORDING = "a recording made with --record"
HEADER = '{"format": "ccpp-tui recording", "version": 1, "started": 0, "source": "x"}\n'


@pytest.mark.parametrize(
    ("data", "where", "found", "expected"),
    [
        (b"\xff\xfe random", ":1", "bytes that are not UTF-8 text", RECORDING),
        (b"[1, 2]\n", ":1", "a line that is not a JSON object", RECORDING),
        (
            b'{"format": "ccpp-tui recording", "version": 99}\n',
            ":1",
            "recording version 99",
            "version 1, a recording made with --record",
        ),
        (
            HEADER.encode() + b'{"t": "a", "line": 3}\n',
            ":2",
            '{"t": "a", "line": 3}',
            '{"t": seconds, "line": text}, a record of a recording made with --record',
        ),
        (None, "", "a directory", RECORDING),
    ],
    ids=["bytes", "json-list", "version", "record", "folder"],
)
def test_a_bad_recording_is_one_line_naming_the_file_the_line_and_what_was_expected(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    data: bytes | None,
    where: str,
    found: str,
    expected: str,
) -> None:
    recording = tmp_path / "bad.jsonl"
    if data is None:
        recording.mkdir()
    else:
        recording.write_bytes(data)
    assert main(["monitor", str(ROOM), "--no-ui", "--replay", str(recording)]) == 2
    assert capsys.readouterr().err == (
        f"ccpp-tui: {recording}{where}: found {found}, expected {expected}\n"
    )


def test_a_recording_error_shows_what_it_quotes_safely(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    recording = tmp_path / "bad.jsonl"
    recording.write_text('{"t": "\u009b2J\u202e", "line": "x"}\n')
    assert main(["monitor", str(ROOM), "--no-ui", "--replay", str(recording)]) == 2
    err = capsys.readouterr().err
    assert "\u009b" not in err and "\u202e" not in err and "\\x9b2J\\u202e" in err
