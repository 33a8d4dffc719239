"""Protocol version 2 end to end: ``simulate --stream`` on a pty, fed by the headless monitor."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from ccpp_tui.cli import main
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.robot.checked import unframe
from ccpp_tui.robot.feeder import WINDOW_MOVES, StreamFeeder
from ccpp_tui.robot.link import LinkState
from ccpp_tui.robot.protocol import Corrupt, Position
from ccpp_tui.robot.recording import iter_recording
from ccpp_tui.robot.sources import SerialSpec
from tests.helpers import MAPS_DIR, REPO
from tests.robot.helpers import Simulator, Watcher, monitor_json, reachable

ROOM = MAPS_DIR / "room.txt"
HIDDEN = [(5, 3), (10, 6)]


@pytest.fixture
def simulator() -> Iterator[list[Simulator]]:
    started: list[Simulator] = []
    yield started
    for sim in started:
        sim.kill()


def simulator_counts(stderr: str) -> dict[str, int]:
    """What ``simulate --stream`` says it did to the lines on their way."""
    found = re.search(
        r"sent (\d+) lines \((\d+) dropped, (\d+) corrupted\); heard (\d+) "
        r"\((\d+) dropped, (\d+) corrupted\)",
        stderr,
    )
    assert found, stderr
    names = ("sent", "dropped", "corrupted", "heard", "heard_dropped", "heard_corrupted")
    return dict(zip(names, map(int, found.groups()), strict=True))


def test_a_noisy_link_completes_with_exact_coverage_and_counts_every_corrupt_line(
    simulator: list[Simulator], capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    obstacles = [arg for cell in HIDDEN for arg in ("--obstacle", f"{cell[0]},{cell[1]}")]
    sim = Simulator(
        *("--stream", "--rate", "0", "--corrupt", "0.05", "--drop", "0.05", "--seed", "5"),
        *obstacles,
    )
    simulator.append(sim)
    recording = tmp_path / "run.jsonl"
    status, summary = monitor_json(
        capsys, str(ROOM), "--port", sim.port, "--record", str(recording)
    )
    counts = simulator_counts(sim.finish())
    assert status == 0 and summary["done"] is True
    grid = load_map(ROOM)
    plan = plan_coverage(grid)
    expected = reachable(grid, plan.start, HIDDEN)
    assert summary["protocol"] == 2
    assert summary["coverage"] == 1.0 and summary["covered"] == len(expected)
    assert summary["obstacles"] == [list(cell) for cell in HIDDEN]
    # Every corrupted line was caught and counted, and every dropped one counted as lost.
    assert counts["corrupted"] > 0 and counts["dropped"] > 0
    assert summary["corrupt"] == counts["corrupted"]
    assert summary["lost"] == counts["dropped"]
    assert summary["resent"] > 0

    # The recording holds the lines as they arrived, corrupt ones too; read again, the cells
    # covered are exactly the reachable ones, and none comes from a line that failed its check.
    records = iter_recording(recording)
    feeder = StreamFeeder(grid, plan, plan.order)
    corrupt = 0
    for record in records:
        for _text, event in feeder.receive(record.line, record.t):
            if isinstance(event, Corrupt):
                corrupt += 1
                assert unframe(record.line) is None
            if isinstance(event, Position):
                assert unframe(record.line) is not None
    assert corrupt == counts["corrupted"]


def test_replaying_a_streamed_run_gives_the_same_summary(
    simulator: list[Simulator], capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    sim = Simulator("--stream", "--rate", "0", "--obstacle", "20,10", "--reset-at", "200")
    simulator.append(sim)
    recording = tmp_path / "run.jsonl"
    room = str(ROOM)
    status, live = monitor_json(capsys, room, "--port", sim.port, "--record", str(recording))
    assert status == 0 and live["done"] is True
    assert "reset 1 time" in sim.finish()
    status, replayed = monitor_json(
        capsys, room, "--replay", str(recording), "--replay-speed", "1000"
    )
    assert status == 0
    keep = ("covered", "coverage", "obstacles", "done", "step", "replans", "corrupt", "lost")
    assert {key: replayed[key] for key in keep} == {key: live[key] for key in keep}


def test_stream_options_are_checked(capsys: pytest.CaptureFixture[str]) -> None:
    from ccpp_tui.cli import main

    room = str(ROOM)
    assert main(["simulate", room, "--corrupt", "0.1"]) == 2  # a version-2 option alone
    assert main(["simulate", room, "--stream", "--garble", "0.1"]) == 2
    assert main(["simulate", room, "--stream", "--drop", "0.6", "--corrupt", "0.6"]) == 2
    assert main(["simulate", room, "--stream", "--obstacle", "1,2"]) == 2  # the start
    assert main(["simulate", room, "--moved-at", "5:3,3"]) == 2  # without --stream
    assert main(["simulate", room, "--stream", "--moved-at", "5:0,0"]) == 2  # a wall
    errors = capsys.readouterr().err
    assert "--stream" in errors and "--corrupt" in errors


def test_the_recorded_emulated_run_in_the_docs_replays_to_done(
    capsys: pytest.CaptureFixture[str],
) -> None:
    recording = REPO / "docs" / "recordings" / "room-emulated-obstacles.jsonl"
    status, summary = monitor_json(
        capsys, str(ROOM), "--replay", str(recording), "--replay-speed", "1000"
    )
    grid = load_map(ROOM)
    assert status == 0
    assert summary["done"] is True and summary["protocol"] == 2
    assert summary["obstacles"] == [list(cell) for cell in HIDDEN]
    assert summary["covered"] == len(reachable(grid, plan_coverage(grid).start, HIDDEN))
    assert summary["replans"] == 2


def test_with_the_host_away_the_robot_drives_what_it_holds_then_waits_and_goes_on(
    simulator: list[Simulator],
) -> None:
    # The link closes the pty (the host is gone) and opens it again two seconds later.
    sim = Simulator("--stream", "--rate", "400")
    simulator.append(sim)
    grid = load_map(ROOM)
    plan = plan_coverage(grid)
    watcher = Watcher(grid, plan)
    feeder = StreamFeeder(grid, plan, plan.order)
    with watcher.running(SerialSpec(sim.port), session=feeder) as link:
        watcher.wait_for(lambda: feeder.status.robot_step >= 100)
        link.disconnect()
        watcher.wait_for(lambda: link.state is LinkState.DISCONNECTED)
        # What the robot held when the host went: what it acknowledged, and perhaps the
        # window on its way, which it may have taken with its acknowledgement lost.
        status = feeder.status
        in_flight = any(line.startswith("MOVES") for line in status.in_flight)
        helds = {status.acked_end, status.acked_end + (WINDOW_MOVES if in_flight else 0)}
        time.sleep(4.0)  # long enough to drive all of it, even on a busy machine
        seen = len(watcher.lines)
        link.reconnect()
        watcher.wait_for(lambda: watcher.state.done, timeout=30)
    # The step is the third field of POS,seq,step,x,y and the fourth of WAIT,seq,route,step.
    fields = [
        body.split(",") for body in map(unframe, (i.line for i in watcher.lines[seen:])) if body
    ]
    reports = [
        (f[0], int(f[2] if f[0] == "POS" else f[3])) for f in fields if f[0] in ("WAIT", "POS")
    ]
    # While the host was away it drove what it held and no further, and stood there: the first
    # it says on the host's return is that it waits there, or the step after it, driven on.
    assert any(reports[0] in (("WAIT", held), ("POS", held + 1)) for held in helds), (
        reports[0],
        helds,
    )
    assert watcher.state.coverage == 1.0
    assert watcher.state.covered == len(reachable(grid, plan.start, []))


def test_obstacles_that_cut_cells_off_are_counted_in_the_summary_and_said_at_done(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    # Two rooms and a door; the door is shut.  The run ends done, every cell it could still
    # reach covered, and it says how many it could not.
    two_rooms = tmp_path / "two-rooms.txt"
    two_rooms.write_text(
        "############\n#.....#....#\n#.....#....#\n#.....#....#\n#S.........#\n############\n"
    )
    simulate = f"{sys.executable} -m ccpp_tui simulate {two_rooms} --stream --stdout --rate 0"
    feed = f"{simulate} --boot 0 --obstacle 6,1"
    status = main(["monitor", str(two_rooms), "--exec", feed, "--no-ui", "--until-done", "--json"])
    out, err = capsys.readouterr()
    summary = json.loads(out.splitlines()[-1])
    assert status == 0 and summary["done"] is True and summary["coverage"] == 1.0
    assert summary["obstacles"] == [[6, 1]]
    assert summary["cut_off"] == 16 and summary["covered"] == 20
    assert "DONE: 16 planned cells cut off by the obstacles found" in err
    assert "(cut off 16)" in err


def test_a_bumper_stuck_closed_is_said_as_a_sensor_fault_and_the_robot_waits_paused() -> None:
    simulate = f"{sys.executable} -m ccpp_tui simulate {ROOM} --stream --stdout --rate 0 --boot 0"
    feed = ["--exec", f"{simulate} --stuck-at 30"]
    monitor = subprocess.Popen(
        [sys.executable, "-m", "ccpp_tui", "monitor", str(ROOM), "--no-ui", "--json", *feed],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=REPO,
    )
    assert monitor.stderr is not None
    said = b""
    deadline = time.monotonic() + 60
    while b"sensor fault" not in said and time.monotonic() < deadline:
        said += monitor.stderr.readline()
    monitor.send_signal(signal.SIGTERM)  # paused, the robot waits for ever: stop the run
    out, err = monitor.communicate(timeout=30)
    fault = next(line for line in said.decode().splitlines() if "sensor fault" in line)
    assert fault.startswith("ccpp-tui: sensor fault: obstacles reported on every side of")
    assert fault.endswith("kept free: check the bumper, then resume")
    assert monitor.returncode == 143, err[-2000:]
    summary = json.loads(out.splitlines()[-1])
    assert summary["sensor_faults"] == 1 and summary["step"] == 30 and summary["done"] is False
    assert summary["cut_off"] == 0
