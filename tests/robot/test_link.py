"""The robot link through real byte sources: loop://, socket://, a command, a replay."""

from __future__ import annotations

import errno
import json
import os
import socket
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import serial

from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner import Plan
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.robot.feeder import StreamFeeder
from ccpp_tui.robot.link import LinkState
from ccpp_tui.robot.protocol import Diagnostic, Malformed, Position, Text
from ccpp_tui.robot.recording import Recorder
from ccpp_tui.robot.sources import (
    READ_TIMEOUT,
    ExecSpec,
    LinkError,
    ReplaySpec,
    SerialSource,
    SerialSpec,
    open_error_message,
)
from tests.helpers import MAPS_DIR, REPO
from tests.robot.helpers import Watcher, plan_lines


class LoopSpec:
    """A pyserial ``loop://`` port that the test writes the robot's side into."""

    description = "loop://"
    reconnects = False

    def __init__(self) -> None:
        self.port = serial.serial_for_url("loop://", timeout=0.1)

    def open(self) -> SerialSource:
        return SerialSource(self.port, resets_on_open=False)


def test_loop_port_run_covers_the_plan(room: tuple[Grid, Plan]) -> None:
    grid, plan = room
    watcher = Watcher(grid, plan)
    spec = LoopSpec()
    with watcher.running(spec) as link:
        watcher.wait_for(lambda: link.state is LinkState.CONNECTED)
        data = "".join(line + "\r\n" for line in plan_lines(plan)).encode()
        for i in range(0, len(data), 37):  # odd chunks, so lines straddle reads
            spec.port.write(data[i : i + 37])
        watcher.wait_for(lambda: watcher.state.done)
    assert watcher.state.coverage == 1.0
    assert watcher.state.lines == len(plan.path) + 2
    assert watcher.batches <= watcher.state.lines


def test_loop_port_counts_garbage_and_echoes_commands(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    watcher = Watcher(grid, plan)
    spec = LoopSpec()
    with watcher.running(spec) as link:
        watcher.wait_for(lambda: link.state is LinkState.CONNECTED)
        spec.port.write(b"READY\nPOS,3\nPOS,a,b\n\xff\xfe\nPOS,9,9\nx" + b"y" * 10_000 + b"\n")
        assert link.send("pause")
        watcher.wait_for(
            lambda: any(item.line == "PAUSE" and item.from_robot for item in watcher.lines)
        )
    events = [item.event for item in watcher.lines if item.from_robot]
    assert sum(isinstance(e, Malformed) for e in events) == 4  # 3 bad messages + the long line
    assert watcher.state.malformed == 4
    assert isinstance(events[3], Text)  # undecodable bytes are text, shown with U+FFFD
    assert [item.line for item in watcher.lines if not item.from_robot] == ["PAUSE"]
    assert link.cut == 1


def test_socket_url(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    server = socket.create_server(("127.0.0.1", 0))
    address = server.getsockname()

    connected = threading.Event()

    def robot() -> None:
        connection, _ = server.accept()
        # pyserial's socket:// empties its input once connected: send after that.
        connected.wait(5)
        with connection:
            connection.sendall("".join(f"{line}\n" for line in plan_lines(plan)).encode())
            connection.recv(100)  # until the monitor hangs up

    threading.Thread(target=robot, daemon=True).start()
    watcher = Watcher(grid, plan)
    with watcher.running(SerialSpec(f"socket://{address[0]}:{address[1]}")) as link:
        watcher.wait_for(lambda: link.state is LinkState.CONNECTED)
        connected.set()
        watcher.wait_for(lambda: watcher.state.done)
    server.close()
    assert watcher.state.coverage == 1.0


def test_a_socket_port_reads_what_is_waiting_in_one_call() -> None:
    # pyserial's socket:// says at most one byte is waiting, which once made every read one byte.
    server = socket.create_server(("127.0.0.1", 0))
    host, port = server.getsockname()[:2]
    source = SerialSpec(f"socket://{host}:{port}").open()
    connection, _ = server.accept()
    try:
        lines = b"".join(b"$POS,%d,1,1,1*00\r\n" % seq for seq in range(200))
        connection.sendall(lines)  # on loopback, in the reader's buffer once this returns
        assert source.read(READ_TIMEOUT) == lines
        assert source.read(0.0) == b""
        connection.sendall(b"DONE\n")
        assert source.read(READ_TIMEOUT) == b"DONE\n"
        connection.close()
        with pytest.raises(LinkError):
            source.read(READ_TIMEOUT)
    finally:
        source.close()
        connection.close()
        server.close()


def test_exec_reads_a_command_and_its_stderr(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    watcher = Watcher(grid, plan)
    command = (
        f"echo booting >&2; {sys.executable} -m ccpp_tui simulate {MAPS_DIR / 'paper-fig11.txt'}"
        " --stdout --rate 0 --boot 0"
    )
    link = watcher.link(ExecSpec(command))
    final = link.run()
    assert final.state is LinkState.ENDED
    assert "exited with status 0" in final.message
    assert watcher.state.done and watcher.state.coverage == 1.0
    notes = [item.line for item in watcher.lines if isinstance(item.event, Diagnostic)]
    assert notes[0] == "booting"
    assert notes[-1].startswith("simulate: done: sent 25 lines")


def test_exec_decoder_hook_unwraps_each_line(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    watcher = Watcher(grid, plan)

    def unwrap(line: str) -> list[str]:
        # A stand-in log format: "uart: A|B" carries two lines; others carry none.
        return line.removeprefix("uart: ").split("|") if line.startswith("uart: ") else []

    link = watcher.link(
        ExecSpec("printf 'sim v1\\nuart: READY|POS,0,0\\nuart: POS,0,1\\nuart: DONE'"),
        decoder=unwrap,
    )
    link.run()
    assert [item.line for item in watcher.lines] == ["READY", "POS,0,0", "POS,0,1", "DONE"]
    assert watcher.state.done and watcher.state.covered == 2


def test_exec_that_cannot_start_ends_the_link(fig11: tuple[Grid, Plan]) -> None:
    watcher = Watcher(*fig11)
    final = watcher.link(ExecSpec("exit 3")).run()
    assert final.state is LinkState.ENDED and "status 3" in final.message


def test_record_then_replay_gives_identical_coverage(
    tmp_path: Path, room: tuple[Grid, Plan]
) -> None:
    grid, plan = room
    path = tmp_path / "run.jsonl"
    command = (
        f"{sys.executable} -m ccpp_tui simulate {MAPS_DIR / 'room.txt'} --stdout --rate 0 --boot 0"
        " --drop 0.1 --garble 0.1 --seed 7 --obstacle 20,10"
    )
    live = Watcher(grid, plan)
    recorder = Recorder(path, "test")
    live.link(ExecSpec(command), recorder=recorder).run()
    assert path.with_name("run.jsonl.partial").exists() and not path.exists()
    recorder.close()
    assert path.exists() and not path.with_name("run.jsonl.partial").exists()
    records = path.read_text().splitlines()
    assert json.loads(records[0])["format"] == "ccpp-tui recording"
    assert len(records) == live.state.lines + 1

    replayed = Watcher(grid, plan)
    final = replayed.link(ReplaySpec(str(path), speed=1000)).run()
    assert final.state is LinkState.ENDED
    for name in ("reported", "off_plan", "planned", "discovered"):
        assert np.array_equal(getattr(live.state, name), getattr(replayed.state, name)), name
    assert replayed.state.summary() == live.state.summary()
    assert live.state.obstacles == [(20, 10)]


def test_replay_honours_pause_resume_and_stop(tmp_path: Path, fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    path = tmp_path / "slow.jsonl"
    path.write_text(
        "".join(
            json.dumps({"t": i * 0.05, "line": line}) + "\n"
            for i, line in enumerate(plan_lines(plan))
        )
    )
    watcher = Watcher(grid, plan)
    with watcher.running(ReplaySpec(str(path))) as link:
        watcher.wait_for(lambda: watcher.state.positions >= 2)
        link.send("PAUSE")
        watcher.wait_for(lambda: any(not item.from_robot for item in watcher.lines))
        held = watcher.state.positions
        time.sleep(0.3)
        assert watcher.state.positions <= held + 1  # at most one in flight when it paused
        link.send("STOP")
        watcher.wait_for(lambda: link.state is LinkState.ENDED)
    assert not watcher.state.done
    assert link.state is LinkState.ENDED


@pytest.mark.parametrize(
    ("text", "complaint"),
    [
        ('{"t": 0, "line": "READY"}\nnot json\n', ":2: found a line that is not a JSON object"),
        ('{"t": 1, "line": "A"}\n{"t": 0.5, "line": "B"}\n', ":2: found time 0.5 going back"),
        ('{"t": "soon", "line": "A"}\n', ', expected {"t": seconds, "line": text}'),
        ('{"format": "ccpp-tui recording", "version": 9}\n', "version 9"),
    ],
)
def test_bad_recordings_are_refused_with_the_line(
    tmp_path: Path, fig11: tuple[Grid, Plan], text: str, complaint: str
) -> None:
    path = tmp_path / "bad.jsonl"
    path.write_text(text)
    final = Watcher(*fig11).link(ReplaySpec(str(path))).run()
    assert final.state is LinkState.FAILED
    assert complaint in final.message


def test_a_missing_device_is_retried_then_given_up(fig11: tuple[Grid, Plan]) -> None:
    watcher = Watcher(*fig11)
    final = watcher.link(SerialSpec("/dev/ttyNOPE9"), retry_for=0.5).run()
    assert final.state is LinkState.FAILED
    assert "no device at /dev/ttyNOPE9" in final.message
    assert "is the robot plugged in?" in final.message
    assert LinkState.RETRYING in watcher.states()


def test_a_busy_port_says_so(fig11: tuple[Grid, Plan]) -> None:
    master, slave = os.openpty()
    name = os.ttyname(slave)
    holder = serial.serial_for_url(name, exclusive=True)
    try:
        final = Watcher(*fig11).link(SerialSpec(name), retry_for=0.2).run()
    finally:
        holder.close()
        os.close(master)
        os.close(slave)
    assert final.state is LinkState.FAILED
    assert "is busy: another program has it open" in final.message


@pytest.mark.parametrize("url", ["loop://?bad=1", "loop://?logging=loud"])
def test_a_bad_url_fails_at_once(fig11: tuple[Grid, Plan], url: str) -> None:
    final = Watcher(*fig11).link(SerialSpec(url)).run()
    assert final.state is LinkState.FAILED and url in final.message


@pytest.mark.parametrize(
    "url", ["spy://loop://?file=/tmp/x", "alt://loop://", "SPY://loop://", "cp2110://0:0", "://"]
)
def test_only_the_documented_url_kinds_are_taken(url: str) -> None:
    # spy:// writes a log file its URL names: a --port must never write files.
    with pytest.raises(ValueError, match="expected a device path, loop://"):
        SerialSpec(url)


@pytest.mark.parametrize(
    "url",
    [
        "socket://nohost",  # pyserial: "'<=' not supported between 'int' and 'NoneType'"
        "socket://:4000",
        "socket://[::1",
        "socket://h:99999",
        "rfc2217://h",
        "rfc2217://h:port",
    ],
)
def test_a_socket_or_rfc2217_url_needs_host_and_port(url: str) -> None:
    with pytest.raises(ValueError, match="without HOST:PORT; expected a device path, loop://"):
        SerialSpec(url)


def test_a_folder_or_a_regular_file_is_not_a_port(tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("not a device\n")
    with pytest.raises(ValueError, match=r"^a directory, not a serial device; expected a device"):
        SerialSpec(str(tmp_path))
    with pytest.raises(ValueError, match=r"^a regular file, not a serial device; expected"):
        SerialSpec(str(tmp_path / "notes.txt"))


@pytest.mark.parametrize(
    "url",
    [
        "/dev/ttyACM0",
        "COM3",
        "loop://",
        "LOOP://",
        "socket://h:1",
        "rfc2217://h:2",
        "socket://[::1]:4000",
        "rfc2217://h:2?ign_set_control",
    ],
)
def test_device_paths_and_the_documented_urls_are_taken(url: str) -> None:
    assert SerialSpec(url).url == url


def test_permission_denied_tells_how_to_fix_it() -> None:
    error = serial.SerialException(errno.EACCES, "could not open port /dev/ttyACM0: denied")
    problem = open_error_message("/dev/ttyACM0", error)
    assert problem.permanent
    assert "dialout" in problem.message and "sudo usermod -aG dialout $USER" in problem.message


def test_position_events_carry_the_cell(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    watcher = Watcher(grid, plan)
    watcher.link(ExecSpec("printf 'POS,1,2\\nPOS,7,7\\n'")).run()
    assert [item.event for item in watcher.lines][:1] == [Position((1, 2))]
    assert isinstance(watcher.lines[1].event, Malformed)


def test_exec_with_stderr_as_feed_interleaves_whole_lines(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    watcher = Watcher(grid, plan)
    command = "printf 'REA' >&2; sleep 0.05; printf 'POS,0,0\\n'; printf 'DY\\nDONE' >&2"
    final = watcher.link(ExecSpec(command, stderr_is_feed=True)).run()
    assert final.state is LinkState.ENDED
    assert sorted(item.line for item in watcher.lines) == ["DONE", "POS,0,0", "READY"]
    assert watcher.state.done and watcher.state.readies == 1


def test_decoders_are_made_fresh_per_feed_and_picked_for_simavr() -> None:
    from ccpp_tui.cli import build_command_parser
    from ccpp_tui.commands.link_options import decoder_name, link_spec_from
    from ccpp_tui.robot.link import load_decoder
    from ccpp_tui.robot.simavr import SimavrDecoder

    first, second = load_decoder("simavr"), load_decoder("simavr")
    assert isinstance(first, SimavrDecoder) and first is not second
    assert load_decoder("plain") is None
    with pytest.raises(ValueError, match="unknown decoder"):
        load_decoder("morse")
    parser, _ = build_command_parser("monitor")
    args = parser.parse_args(["m.txt", "--exec", "/usr/bin/simavr -m atmega2560 f.elf"])
    assert decoder_name(args) == "simavr"
    spec = link_spec_from(args)
    assert isinstance(spec, ExecSpec) and spec.stderr_is_feed
    args = parser.parse_args(["m.txt", "--exec", "ssh robot cat /dev/ttyUSB0"])
    assert decoder_name(args) == "plain"
    assert not link_spec_from(args).stderr_is_feed  # type: ignore[union-attr]


#: a version-2 run of the streaming sketch on maps/room.txt, two obstacles on the way
OBSTACLE_RUN = REPO / "docs" / "recordings" / "room-emulated-obstacles.jsonl"


def streamed_room(feeder: type[StreamFeeder] = StreamFeeder) -> tuple[Watcher, StreamFeeder]:
    """A watcher on maps/room.txt and a feeder of the paper's plan, for OBSTACLE_RUN."""
    grid = load_map(MAPS_DIR / "room.txt")
    plan = plan_coverage(grid)
    return Watcher(grid, plan), feeder(grid, plan, plan.order)


def test_a_streamed_replay_pauses_and_stops_on_checked_commands(tmp_path: Path) -> None:
    # A version-2 recording is replayed through the feeder, which sends PAUSE and STOP checked.
    watcher, feeder = streamed_room()
    with watcher.running(ReplaySpec(str(OBSTACLE_RUN), 0.5), session=feeder) as link:
        watcher.wait_for(lambda: watcher.state.positions >= 2)
        link.send("PAUSE")
        watcher.wait_for(lambda: any(item.line.startswith("$PAUSE,") for item in watcher.lines))
        held = watcher.state.positions
        time.sleep(0.3)
        assert watcher.state.positions <= held + 2  # a line or two in flight when it paused
        link.send("STOP")
        watcher.wait_for(lambda: link.state is LinkState.ENDED)
    assert not watcher.state.done


class _FeederThatCannotReplan(StreamFeeder):
    """A feeder with a defect in its replanning, to see what the link does with one."""

    def _replan(self, *args: object) -> object:
        raise RuntimeError("no route")


def test_a_defect_below_the_link_ends_it_as_failed_with_the_error_named() -> None:
    """The recorded run meets an obstacle, and the replan raises: the link must end,
    FAILED and saying what went wrong, rather than leave its watcher waiting."""
    watcher, feeder = streamed_room(_FeederThatCannotReplan)
    with watcher.running(ReplaySpec(str(OBSTACLE_RUN), 50), session=feeder) as link:
        watcher.wait_for(lambda: link.state.final)
    assert link.state is LinkState.FAILED
    message = watcher.statuses[-1].message
    assert "internal error" in message and "RuntimeError: no route" in message
