"""Helpers for the robot-link tests: collect what a link delivers, wait for conditions."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from ccpp_tui.cli import main
from ccpp_tui.fleet import FleetPlan
from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import Plan
from ccpp_tui.robot.coverage import CoverageState
from ccpp_tui.robot.feeder import StreamFeeder
from ccpp_tui.robot.fleet_recording import FleetHeader, FleetJournal, JournaledSession, map_digest
from ccpp_tui.robot.fleet_run import ROBOT_TIMEOUT, FleetRun
from ccpp_tui.robot.link import LinkSession, LinkState, LinkStatus, RobotLink
from ccpp_tui.robot.protocol import Event, FeedLine
from ccpp_tui.robot.recording import Recorder
from ccpp_tui.robot.sim.follower import EOL, PtyPort
from ccpp_tui.robot.sim.streaming import BitNoise, StreamRobot
from ccpp_tui.robot.sources import SourceSpec
from tests.helpers import MAPS_DIR


class Watcher:
    """A link's consumer, as the headless monitor is: applies batches to a CoverageState."""

    def __init__(self, grid: Grid, plan: Plan) -> None:
        self.state = CoverageState(grid, plan)
        self.lines: list[FeedLine] = []
        self.statuses: list[LinkStatus] = []
        self.batches = 0
        self._lock = threading.Lock()

    def on_lines(self, batch: list[FeedLine]) -> None:
        with self._lock:
            self.lines += batch
            self.batches += 1
            self.state.apply(batch)

    def on_status(self, status: LinkStatus) -> None:
        with self._lock:
            self.statuses.append(status)

    def link(self, spec: SourceSpec, **options: object) -> RobotLink:
        return RobotLink(
            spec,
            self.state.grid.size,
            self.on_lines,
            self.on_status,
            **options,  # type: ignore[arg-type]
        )

    def states(self) -> list[LinkState]:
        with self._lock:
            return [s.state for s in self.statuses]

    @contextmanager
    def running(self, spec: SourceSpec, **options: object) -> Iterator[RobotLink]:
        """A link for ``spec`` reading on its own thread, stopped (promptly) at the end."""
        link = self.link(spec, **options)
        thread = link.start()
        try:
            yield link
        finally:
            link.stop()
            thread.join(2)
        assert not thread.is_alive(), "the link did not stop within 2 s"

    def wait_for(self, condition: Callable[[], bool], timeout: float = 60.0) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self._lock:
                if condition():
                    return
            time.sleep(0.01)
        raise AssertionError(f"timed out; statuses {self.statuses[-3:]}")


def plan_lines(plan: Plan) -> list[str]:
    """What a perfect robot sends for ``plan``."""
    return ["READY", *(f"POS,{x},{y}" for x, y in plan.path), "DONE"]


class FakeArduino:
    """A pty behind a fixed path (a udev-style symlink), which can be unplugged and replugged."""

    def __init__(self, folder: Path) -> None:
        self.path = folder / "ttyROBOT"
        self.port: PtyPort | None = None

    def plug(self) -> None:
        self.port = PtyPort()
        os.symlink(self.port.name, self.path)

    def unplug(self) -> None:
        assert self.port is not None
        self.path.unlink()
        self.port.close()
        self.port = None

    def send(self, lines: list[str]) -> None:
        assert self.port is not None and self.port.wait_connected(10)
        assert self.port.write(b"".join(line.encode() + EOL for line in lines))


class ClosedLoop:
    """A version-2 host (feeder and coverage state) and a simulated robot, wired in process.

    ``step(dt)`` advances a virtual clock: the robot drives one move, the lines it
    sends cross ``out_noise`` to the feeder, and the feeder's cross ``in_noise``
    back, so a run is deterministic for given noise seeds.  ``host_away`` cuts
    both directions, as an unplugged cable would.
    """

    def __init__(
        self,
        grid: Grid,
        plan: Plan,
        robot: StreamRobot,
        out_noise: BitNoise | None = None,
        in_noise: BitNoise | None = None,
    ) -> None:
        self.feeder = StreamFeeder(grid, plan, plan.order)
        self.state = CoverageState(grid, plan, plan.order)
        self.robot = robot
        self.out_noise = out_noise or BitNoise()
        self.in_noise = in_noise or BitNoise()
        self.t = 0.0
        self.host_away = False
        self.log: list[FeedLine] = []
        self.sent: list[str] = []

    def step(self, dt: float = 0.01) -> None:
        self.t += dt
        self.robot.tick(self.t)
        for line in self.robot.outgoing():
            arrived = None if self.host_away else self.out_noise.carry(line)
            if arrived is not None:
                self.hear(arrived)
        self.poll()
        for line in self.feeder.outgoing():
            if self.host_away:
                continue
            self.sent.append(line)
            arrived = self.in_noise.carry(line)
            if arrived is not None:
                self.robot.receive(arrived)

    def hear(self, line: str) -> list[FeedLine]:
        """The host takes one robot line, as the link would: the log lines it made of it."""
        return self._logged(self.feeder.receive(line, self.t))

    def poll(self) -> list[FeedLine]:
        """The host's turn between reads, as the link's: what it found (a replan)."""
        return self._logged(self.feeder.poll(self.t))

    def _logged(self, found: list[tuple[str, Event]]) -> list[FeedLine]:
        items = [FeedLine(self.t, text, event) for text, event in found]
        self.log += items
        self.state.apply(items)
        return items

    def say(self, kind: str, *fields: object) -> list[FeedLine]:
        """The robot says a checked line of its own making, numbered as its next line."""
        return self.hear(self.robot._line(kind, *fields))

    def run(self, until: Callable[[], bool] | None = None, limit: float = 600.0) -> None:
        """Step until ``until()`` (default: the robot has finished), at most ``limit`` seconds."""
        done = until or (lambda: self.robot.finished)
        while not done():
            assert self.t < limit, f"no end after {limit} s: {self.feeder.status}"
            self.step()

    def covered(self) -> set[tuple[int, int]]:
        ys, xs = np.nonzero(self.state.reported)
        return {(int(x), int(y)) for x, y in zip(xs, ys, strict=True)}


def reachable(
    grid: Grid, start: tuple[int, int], obstacles: Iterable[tuple[int, int]]
) -> set[tuple[int, int]]:
    """The cells reachable from ``start`` by 4-neighbour moves, on ``grid`` plus ``obstacles``."""
    blocked = grid.blocked.copy()
    for x, y in obstacles:
        blocked[y, x] = True
    seen = {start}
    frontier = [start]
    while frontier:
        x, y = frontier.pop()
        for nx, ny in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            inside = 0 <= nx < grid.width and 0 <= ny < grid.height
            if inside and not blocked[ny, nx] and (nx, ny) not in seen:
                seen.add((nx, ny))
                frontier.append((nx, ny))
    return seen


def fill_the_disk_under(recorder: Recorder) -> None:
    """Make every later write of ``recorder`` fail with ENOSPC, as on a full disk.

    Its file descriptor is pointed at ``/dev/full``, which refuses every write
    with ENOSPC: the kernel's own full-disk error, on this one file only.
    """
    full = os.open("/dev/full", os.O_WRONLY)
    try:
        os.dup2(full, recorder._fd)  # type: ignore[arg-type]
    finally:
        os.close(full)


class Simulator:
    """``ccpp-tui simulate`` in a subprocess, with its port."""

    def __init__(self, *options: str, map_name: str = "room.txt") -> None:
        self.process = subprocess.Popen(
            [sys.executable, "-m", "ccpp_tui", "simulate", str(MAPS_DIR / map_name), *options],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        assert self.process.stdout is not None
        first = self.process.stdout.readline()
        assert first.startswith("port: /dev/"), first
        self.port = first.split(": ", 1)[1].strip()

    def finish(self) -> str:
        """Wait for the simulator to exit; its stderr."""
        # A bound for a hung simulator only: a loaded machine can be slow to let it end.
        _, err = self.process.communicate(timeout=120)
        return err

    def kill(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.communicate()


def monitor_json(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, dict[str, object]]:
    status = main(["monitor", *args, "--no-ui", "--until-done", "--json"])
    out = capsys.readouterr().out.strip().splitlines()
    return status, json.loads(out[-1])


class FleetLoop:
    """A fleet's host (:class:`FleetRun`) and K simulated robots, wired in process.

    ``step(dt)`` advances a virtual clock: every robot still there drives one
    move, its lines go to its feeder and the feeder's back, as
    :class:`ClosedLoop` does for one robot.  After each step it records where
    every robot stands, so a test can check that no two ever shared a cell
    or swapped cells.  ``cut(n)`` takes robot ``n`` away (its lines no
    longer arrive, nor the host's), as a killed simulator would be.

    ``record``: every call into the fleet goes through a fleet recording's
    journal there, as a recorded monitor's do; :meth:`close` finishes it.
    """

    def __init__(
        self,
        grid: Grid,
        plan: FleetPlan,
        hidden: Iterable[tuple[int, int]] = (),
        record: Path | None = None,
    ) -> None:
        self.t = 0.0
        self.journal: FleetJournal | None = None
        clock: Callable[[], float] = lambda: self.t  # noqa: E731
        links: tuple[str, ...] = ()
        if record is not None:
            starts = tuple(robot.start for robot in plan.robots)
            links = tuple(f"simulated robot {robot.number}" for robot in plan.robots)
            header = FleetHeader(
                starts, links, plan.planner, plan.order, ROBOT_TIMEOUT, map_digest(grid)
            )
            recorder = Recorder(record, "fleet", header=header.json())
            self.journal = FleetJournal(recorder, now=lambda: self.t)
            clock = self.journal.clock
        self.fleet = fleet = FleetRun(grid, plan, plan.order, plan.planner, links, clock=clock)
        self.sessions: list[LinkSession] = [
            robot.feeder
            if self.journal is None
            else JournaledSession(robot.feeder, self.journal, robot.number)
            for robot in fleet.robots
        ]
        self.robots = [StreamRobot(grid, frozenset(hidden)) for _ in plan.robots]
        self.cut_off: set[int] = set()
        #: every robot's cell after each step (``None`` before it is placed)
        self.cells: list[tuple[tuple[int, int] | None, ...]] = []
        for robot in fleet.robots:
            self._status(robot.number, LinkStatus(LinkState.CONNECTED, "connected"))

    def _status(self, number: int, status: LinkStatus) -> None:
        if self.journal is None:
            self.fleet.link_status(number, status)
            return
        record = {"r": number, "status": status.state.value, "message": status.message}
        self.journal.event(record, lambda: self.fleet.link_status(number, status))

    def close(self) -> None:
        """The run ends: a recording is finished."""
        if self.journal is not None:
            self.journal.event({"stop": True}, self.fleet.stop)
            assert self.journal.recorder.close() is None

    def step(self, dt: float = 0.02) -> None:
        self.t += dt
        for robot, feeder, sim in zip(self.fleet.robots, self.sessions, self.robots, strict=True):
            if robot.number in self.cut_off:
                continue
            sim.tick(self.t)
            for line in sim.outgoing():
                found = feeder.receive(line, self.t)
                items = [FeedLine(self.t, text, event) for text, event in found]
                robot.run.apply(items)
            feeder.poll(self.t)
            for line in feeder.outgoing():
                sim.receive(line)
        if self.journal is None:
            self.fleet.check()
        else:
            self.journal.event({"check": True}, self.fleet.check, keep=bool)
        self.cells.append(tuple(sim.cell for sim in self.robots))

    def cut(self, number: int) -> None:
        self.cut_off.add(number)
        self._status(number, LinkStatus(LinkState.RETRYING, "disconnected, retrying: gone", 0.25))

    def run(self, until: Callable[[], bool], limit: float = 600.0) -> None:
        while not until():
            assert self.t < limit, f"no end after {limit} s: {self.fleet.summary()}"
            self.step()

    def clashes(self) -> list[str]:
        """Every step at which two robots stood on one cell, or swapped cells."""
        found = []
        for index, now in enumerate(self.cells):
            placed = [cell for cell in now if cell is not None]
            if len(set(placed)) < len(placed):
                found.append(f"step {index}: two robots on one cell {now}")
            if index:
                before = self.cells[index - 1]
                for a in range(len(now)):
                    for b in range(a + 1, len(now)):
                        if before[a] is not None and before[a] == now[b] and before[b] == now[a]:
                            found.append(f"step {index}: robots {a + 1} and {b + 1} swapped")
        return found

    def restore(self, number: int) -> None:
        """Bring robot ``number`` back: its link is up again and it drives on."""
        self.cut_off.discard(number)
        self._status(number, LinkStatus(LinkState.CONNECTED, "connected"))
