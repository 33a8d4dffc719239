"""End to end through real pseudo-terminals: the simulator, the headless monitor, a fake Arduino."""

from __future__ import annotations

import json
import re
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from ccpp_tui.cli import main
from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import Plan
from ccpp_tui.robot.link import LinkState
from ccpp_tui.robot.sources import SerialSpec
from tests.helpers import MAPS_DIR
from tests.robot.helpers import FakeArduino, Simulator, Watcher, monitor_json, plan_lines


@pytest.fixture
def simulator() -> Iterator[list[Simulator]]:
    started: list[Simulator] = []
    yield started
    for sim in started:
        sim.kill()


def test_simulated_run_over_a_pty_covers_the_plan(
    simulator: list[Simulator], capsys: pytest.CaptureFixture[str], room: tuple[Grid, Plan]
) -> None:
    _, plan = room
    sim = Simulator("--rate", "0", "--boot", "0")
    simulator.append(sim)
    status, summary = monitor_json(capsys, str(MAPS_DIR / "room.txt"), "--port", sim.port)
    assert status == 0
    planned = len(set(plan.path))
    assert summary == {
        "lines": len(plan.path) + 2,
        "malformed": 0,
        "positions": len(plan.path),
        "covered": planned,
        "planned": planned,
        "coverage": 1.0,
        "off_plan": 0,
        "obstacles": [],
        "cut_off": 0,
        "done": True,
    }
    assert "done: sent" in sim.finish()  # it leaves once the monitor closed the port


def test_garbled_and_dropped_lines_are_counted(
    simulator: list[Simulator], capsys: pytest.CaptureFixture[str]
) -> None:
    sim = Simulator(
        "--rate", "0", "--boot", "0", "--garble", "0.1", "--drop", "0.05", "--seed", "3"
    )
    simulator.append(sim)
    status, summary = monitor_json(capsys, str(MAPS_DIR / "room.txt"), "--port", sim.port)
    report = sim.finish()
    counts = re.search(r"sent (\d+) lines \((\d+) dropped, (\d+) garbled", report)
    assert counts is not None, report
    sent, dropped, garbled = map(int, counts.groups())
    assert status == 0
    assert garbled > 10 and dropped > 5
    assert summary["malformed"] == garbled
    assert summary["lines"] == sent
    assert summary["off_plan"] == 0
    assert 0.8 < summary["coverage"] < 1.0  # type: ignore[operator]


def test_hidden_obstacle_is_reported_and_the_replan_finishes_coverage(
    simulator: list[Simulator], capsys: pytest.CaptureFixture[str]
) -> None:
    sim = Simulator("--rate", "0", "--boot", "0", "--obstacle", "20,10", "--obstacle", "5,2")
    simulator.append(sim)
    status, summary = monitor_json(capsys, str(MAPS_DIR / "room.txt"), "--port", sim.port)
    assert status == 0
    assert sorted(map(tuple, summary["obstacles"])) == [(5, 2), (20, 10)]  # type: ignore[arg-type]
    assert summary["coverage"] == 1.0 and summary["off_plan"] == 0
    assert summary["covered"] == summary["planned"] == 608 - 2


def test_pause_and_stop_reach_the_simulator(
    simulator: list[Simulator], room: tuple[Grid, Plan]
) -> None:
    sim = Simulator("--rate", "200", "--boot", "0")
    simulator.append(sim)
    watcher = Watcher(*room)
    with watcher.running(SerialSpec(sim.port)) as link:
        watcher.wait_for(lambda: watcher.state.positions >= 5)
        assert link.send("PAUSE")  # sent once READY came
        watcher.wait_for(lambda: any(item.line == "PAUSE" for item in watcher.lines))
        held = watcher.state.positions
        time.sleep(0.3)
        assert watcher.state.positions <= held + 2
        link.send("STOP")
        watcher.wait_for(lambda: any(item.line == "STOPPED" for item in watcher.lines))
    assert not watcher.state.done
    assert "stopped: sent" in sim.finish()


def test_unplugging_keeps_state_and_a_reconnect_continues(
    arduino: FakeArduino, room: tuple[Grid, Plan]
) -> None:
    grid, plan = room
    lines = plan_lines(plan)
    half = len(lines) // 2
    watcher = Watcher(grid, plan)
    with watcher.running(SerialSpec(str(arduino.path))) as link:
        arduino.send(lines[:half])
        watcher.wait_for(lambda: watcher.state.lines == half)
        before = watcher.state.reported.copy()
        arduino.unplug()
        watcher.wait_for(lambda: link.state is LinkState.RETRYING)
        lost = next(s for s in watcher.statuses if s.state is LinkState.RETRYING)
        assert lost.message.startswith("disconnected, retrying: the device went away")
        assert np.array_equal(watcher.state.reported, before)  # nothing lost
        arduino.plug()
        arduino.send(lines[half:])
        watcher.wait_for(lambda: watcher.state.done)
    assert watcher.state.coverage == 1.0
    assert watcher.state.off_plan_count == 0
    assert watcher.states().count(LinkState.CONNECTED) == 2


def test_manual_disconnect_and_reconnect(arduino: FakeArduino, fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    watcher = Watcher(grid, plan)
    with watcher.running(SerialSpec(str(arduino.path))) as link:
        arduino.send(["READY", "POS,0,0"])
        watcher.wait_for(lambda: watcher.state.positions == 1)
        link.disconnect()
        watcher.wait_for(lambda: link.state is LinkState.DISCONNECTED)
        assert arduino.port is not None and arduino.port.wait_closed(5)
        link.reconnect()
        arduino.send(["POS,0,1"])
        watcher.wait_for(lambda: watcher.state.positions == 2)
    assert watcher.state.covered == 2


def test_stop_is_prompt_on_a_silent_port(arduino: FakeArduino, fig11: tuple[Grid, Plan]) -> None:
    watcher = Watcher(*fig11)
    link = watcher.link(SerialSpec(str(arduino.path)))
    thread = link.start()
    watcher.wait_for(lambda: link.state is LinkState.CONNECTED)
    link.stop()
    thread.join(1.0)
    assert not thread.is_alive()
    assert watcher.states()[-1] is LinkState.STOPPED


def test_headless_monitor_exits_1_when_the_link_is_lost_for_good(
    arduino: FakeArduino, capsys: pytest.CaptureFixture[str]
) -> None:
    args = [
        "monitor",
        str(MAPS_DIR / "paper-fig11.txt"),
        "--port",
        str(arduino.path),
        "--no-ui",
        "--until-done",
        "--json",
        "--retry-for",
        "0.5",
    ]
    runner = threading.Thread(target=lambda: results.append(main(args)))
    results: list[int] = []
    runner.start()
    arduino.send(["READY", "POS,0,0", "POS,0,1"])
    assert arduino.port is not None
    time.sleep(0.3)
    arduino.unplug()
    runner.join(10)
    assert results == [1]
    captured = capsys.readouterr()
    summary = json.loads(captured.out.strip().splitlines()[-1])
    assert summary["positions"] == 2 and summary["done"] is False
    assert "gave up after 0.5 s" in captured.err


def test_record_over_a_pty_then_replay_gives_the_same_summary(
    simulator: list[Simulator], capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    sim = Simulator(
        *("--rate", "0", "--garble", "0.05", "--drop", "0.05", "--seed", "9"),
        *("--obstacle", "20,10"),
    )
    simulator.append(sim)
    recording = tmp_path / "run.jsonl"
    room = str(MAPS_DIR / "room.txt")
    status, live = monitor_json(capsys, room, "--port", sim.port, "--record", str(recording))
    assert status == 0 and recording.exists()
    status, replayed = monitor_json(
        capsys, room, "--replay", str(recording), "--replay-speed", "1000"
    )
    assert status == 0
    assert replayed == live
    # --speed is the replay speed's old name on monitor: it still works, with a warning.
    status, old_name = monitor_json(capsys, room, "--replay", str(recording), "--speed", "1000")
    assert status == 0 and old_name == live
    assert live["obstacles"] == [[20, 10]] and live["malformed"] > 0


def test_ports_lists_devices(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["ports", "--json"]) == 0
    ports = json.loads(capsys.readouterr().out)
    assert all(set(port) == {"device", "description", "hwid"} for port in ports)
    assert main(["ports"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("no serial ports found") or all(p["device"] in out for p in ports)


def test_bad_options_are_one_line_errors(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    room = str(MAPS_DIR / "room.txt")
    assert main(["monitor", room, "--no-ui"]) == 2
    assert "--port URL, --exec COMMAND or --replay FILE" in capsys.readouterr().err
    assert main(["monitor", room, "--no-ui", "--replay", ""]) == 2  # not ".", a folder
    assert capsys.readouterr().err == (
        "ccpp-tui: --replay: found an empty file name, expected a recording made with --record\n"
    )
    assert main(["monitor", room, "--no-ui", "--exec", "true", "--record", ""]) == 2
    assert capsys.readouterr().err == (
        "ccpp-tui: --record: found an empty file name, expected a file to record to\n"
    )
    for empty in ("", "  "):
        assert main(["monitor", room, "--no-ui", "--exec", empty]) == 2
        assert capsys.readouterr().err == (
            "ccpp-tui: --exec: found an empty command, expected a shell command that runs"
            " the robot\n"
        )
    assert main(["simulate", room, "--obstacle", "0,0"]) == 2  # a wall
    assert capsys.readouterr().err == (
        "ccpp-tui: --obstacle: found 0,0, expected a free cell of the 40x20 map other than"
        " the start 1,2\n"
    )
    for cell in ("999,1", "1,2"):  # outside the map; the start
        assert main(["simulate", room, "--obstacle", cell]) == 2
        assert f"ccpp-tui: --obstacle: found {cell}, expected a free" in capsys.readouterr().err
    folder = tmp_path / "missing" / "run.jsonl"
    assert main(["monitor", room, "--no-ui", "--port", "loop://", "--record", str(folder)]) == 2
    assert capsys.readouterr().err == (
        f"ccpp-tui: {folder}: found no such folder, expected a file that can be written\n"
    )
    assert main(["monitor", room, "--no-ui", "--replay", str(tmp_path / "none.jsonl")]) == 2
    assert capsys.readouterr().err == (
        f"ccpp-tui: {tmp_path / 'none.jsonl'}: found no such file,"
        " expected a recording made with --record\n"
    )
    assert main([room, "--record", str(tmp_path / "r.jsonl")]) == 2
    assert "--record: found no robot link" in capsys.readouterr().err
    # A URL of a kind the docs do not list is refused before anything starts.
    for port in ("warp://x", "spy://loop://?file=" + str(tmp_path / "spied")):
        assert main(["monitor", room, "--no-ui", "--port", port]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and f"--port: found {port!r} (a " in err
        assert "URL), expected a device path" in err
    assert not (tmp_path / "spied").exists()
    # A folder never becomes a port: refused at once (exit 2), not retried until --retry-for.
    assert main(["monitor", room, "--no-ui", "--port", str(tmp_path)]) == 2
    assert capsys.readouterr().err == (
        f"ccpp-tui: --port: found {str(tmp_path)!r} (a directory, not a serial device),"
        " expected a device path, loop://, socket://HOST:PORT, rfc2217://HOST:PORT or"
        " hwgrep://PATTERN\n"
    )
    # The app's --port takes the same.
    assert main([room, "--port", "spy://loop://"]) == 2
    assert "expected a device path, loop://" in capsys.readouterr().err
