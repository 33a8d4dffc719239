"""``monitor --port P1 --port P2 ...``: a fleet of ``simulate --stream`` robots, a pty each.

The monitor and every simulator are processes of their own, as on the docs'
one-line recipe; a simulator killed with SIGKILL is a robot gone for good,
and one started again behind the same port name is a robot that reconnects.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from ccpp_tui.cli import main
from ccpp_tui.maps.load import load_map
from tests.helpers import MAPS_DIR
from tests.robot.helpers import Simulator, monitor_json, reachable

ROOM = MAPS_DIR / "room.txt"
HIDDEN = [(5, 3), (10, 6)]
HIDDEN_OPTIONS = [arg for cell in HIDDEN for arg in ("--obstacle", f"{cell[0]},{cell[1]}")]
#: moves a second each simulated robot drives: a run of the room takes some 6 s
RATE = "40"
COVERED = re.compile(r"fleet: covered (\d+)/(\d+)")


class Monitor:
    """``ccpp-tui monitor --no-ui --until-done --json`` in a subprocess, its progress read live."""

    def __init__(self, *args: str) -> None:
        command = [sys.executable, "-m", "ccpp_tui", "monitor", str(ROOM), "--no-ui"]
        self.process = subprocess.Popen(
            [*command, "--until-done", "--json", *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        self.lines: list[str] = []
        self._changed = threading.Condition()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.process.stderr is not None
        for line in self.process.stderr:
            with self._changed:
                self.lines.append(line.rstrip("\n"))
                self._changed.notify_all()

    def wait_for(self, seen: Callable[[str], bool], timeout: float = 60.0) -> str:
        """The first progress line for which ``seen`` is true, waiting for it."""
        deadline = time.monotonic() + timeout
        with self._changed:
            looked = 0
            while True:
                for line in self.lines[looked:]:
                    if seen(line):
                        return line
                looked = len(self.lines)
                left = deadline - time.monotonic()
                assert left > 0 and self.process.poll() is None, "\n".join(self.lines[-20:])
                self._changed.wait(min(left, 0.5))

    def covered_at_least(self, cells: int) -> Callable[[str], bool]:
        def seen(line: str) -> bool:
            found = COVERED.search(line)
            return found is not None and int(found.group(1)) >= cells

        return seen

    def finish(self) -> tuple[int, dict[str, object]]:
        # Standard error is the reader thread's alone: communicate() would take lines of it.
        assert self.process.stdout is not None
        out = self.process.stdout.read()
        status = self.process.wait(timeout=120)
        self._reader.join(10)
        return status, json.loads(out.strip().splitlines()[-1])

    def kill(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.communicate()


@pytest.fixture
def started() -> Iterator[list[Simulator | Monitor]]:
    processes: list[Simulator | Monitor] = []
    yield processes
    for process in processes:
        process.kill()


def simulators(count: int, started: list[Simulator | Monitor]) -> list[Simulator]:
    sims = [Simulator("--stream", "--rate", RATE, *HIDDEN_OPTIONS) for _ in range(count)]
    started.extend(sims)
    return sims


def room_reach() -> int:
    grid = load_map(ROOM)
    assert grid.effective_start is not None
    return len(reachable(grid, grid.effective_start, HIDDEN))


def test_a_robot_killed_a_third_of_the_way_leaves_no_cell_uncovered(
    started: list[Simulator | Monitor], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    sims = simulators(3, started)
    recording = tmp_path / "fleet.jsonl"
    ports = [arg for sim in sims for arg in ("--port", sim.port)]
    monitor = Monitor(*ports, "--record", str(recording))
    started.append(monitor)
    reach = room_reach()
    monitor.wait_for(monitor.covered_at_least(reach // 3))
    sims[1].process.kill()  # SIGKILL: the robot is gone, mid-route
    status, summary = monitor.finish()
    robots = summary["robots"]
    assert isinstance(robots, list)
    assert status == 0, monitor.lines[-20:]
    assert summary["done"] is True
    assert summary["covered"] == summary["reachable"] == reach
    assert summary["cut_off"] == 0 and summary["hand_overs"] == 1
    assert [robot["state"] for robot in robots] == ["done", "handed over", "done"]
    # Who covered what: the cells robot 2 had covered before it went, and the others the rest.
    assert sum(robot["covered"] for robot in robots) == reach
    assert 0 < robots[1]["covered"] < reach // 3
    assert sorted(tuple(found["cell"]) for found in summary["obstacles"]) == HIDDEN
    assert any(
        line.startswith("robot 2 failed (disconnected") and "among robots 1, 3" in line
        for line in monitor.lines
    ), monitor.lines[-30:]
    # The two others finished the run: their simulators heard DONE answered.
    for sim in (sims[0], sims[2]):
        assert re.search(r"simulate: done at step \d+", sim.finish())
    # The recording replays as the same run: every hold, hand-over and route again.
    replayed = monitor_json(capsys, str(ROOM), "--replay", str(recording), "--replay-speed", "1e4")
    assert replayed == (0, summary)


def test_a_robot_that_reconnects_is_given_cells_again(
    started: list[Simulator | Monitor], tmp_path: Path
) -> None:
    sims = simulators(2, started)
    # Robot 2's port is a fixed name (as a udev rule gives one) that a new simulator takes over.
    second = tmp_path / "ttyROBOT2"
    os.symlink(sims[1].port, second)
    monitor = Monitor(*("--port", sims[0].port, "--port", str(second), "--robot-timeout", "3"))
    started.append(monitor)
    reach = room_reach()
    monitor.wait_for(monitor.covered_at_least(reach // 4))
    sims[1].process.kill()
    gone = monitor.wait_for(lambda line: line.lstrip().startswith("robot 2 handed over"))
    before = int(re.search(r"covered\s+(\d+)", gone).group(1))  # type: ignore[union-attr]
    # The robot is back: rebooted (it knows no cell), behind the same port name.
    again = Simulator("--stream", "--rate", RATE, *HIDDEN_OPTIONS)
    started.append(again)
    second.unlink()
    os.symlink(again.port, second)
    monitor.wait_for(lambda line: "robot 2: [connected]" in line)
    status, summary = monitor.finish()
    robots = summary["robots"]
    assert isinstance(robots, list)
    assert status == 0, monitor.lines[-20:]
    assert summary["done"] is True and summary["covered"] == reach
    assert robots[1]["state"] == "done"
    assert robots[1]["covered"] > before, monitor.lines[-30:]
    assert sum(robot["covered"] for robot in robots) == reach
    assert any("robot 2 is back" in line for line in monitor.lines)


@pytest.mark.parametrize(
    ("options", "said"),
    [
        (["--no-ui", "--robots", "3", "--port", "loop://"], "--robots: found 3 robots with 1 link"),
        (["--no-ui", "--start", "1,2", "--start", "3,4"], "--start: found 2 robots with 0 link"),
        (
            ["--no-ui", "--robots", "2", *("--port", "loop://") * 3],
            "--robots: found 2 with 3 links",
        ),
        (["--port", "loop://", "--exec", "true", "--robots", "3"], "--robots: found 3 with 2"),
        (["--no-ui", "--port", "loop://", "--exec", " "], "--exec: found an empty command"),
        (["--no-ui", *("--port", "loop://") * 2, *("--start", "1,2") * 2], "for robots 1 and 2"),
    ],
)
def test_a_fleet_that_cannot_be_is_a_one_line_error(
    options: list[str], said: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["monitor", str(ROOM), *options]) == 2
    err = capsys.readouterr().err
    assert said in err and len(err.strip().splitlines()) == 1, err


RECORDED = Path(__file__).parents[2] / "docs" / "recordings" / "fleet-room.jsonl"


def test_the_docs_recorded_fleet_run_replays_to_its_summary(
    capsys: pytest.CaptureFixture[str],
) -> None:
    expected = json.loads(RECORDED.with_suffix(".json").read_text(encoding="utf-8"))
    status, summary = monitor_json(
        capsys, str(ROOM), "--replay", str(RECORDED), "--replay-speed", "1e4"
    )
    assert (status, summary) == (0, expected)
    robots = summary["robots"]
    assert isinstance(robots, list)
    assert [robot["state"] for robot in robots] == ["done", "handed over", "done"]
    assert summary["covered"] == summary["reachable"] == room_reach()


def test_a_fleet_replay_on_another_map_is_a_one_line_error(
    capsys: pytest.CaptureFixture[str],
) -> None:
    other = str(MAPS_DIR / "rectangle.txt")
    assert main(["monitor", other, "--no-ui", "--replay", str(RECORDED)]) == 2
    err = capsys.readouterr().err
    assert (
        f"{RECORDED}:1: found a run on another map, expected a fleet recording of this map" in err
    )
    assert len(err.strip().splitlines()) == 1, err


def test_a_fleet_replay_is_not_recorded_again(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    again = str(tmp_path / "again.jsonl")
    assert (
        main(["monitor", str(ROOM), "--no-ui", "--replay", str(RECORDED), "--record", again]) == 2
    )
    err = capsys.readouterr().err
    assert "--record: found a fleet's replay, expected a live fleet to record" in err, err
