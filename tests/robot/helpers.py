"""Helpers for the robot-link tests: collect what a link delivers, wait for conditions."""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from ccpp_tui.grid import Grid
from ccpp_tui.planner import Plan
from ccpp_tui.robot.coverage import CoverageState
from ccpp_tui.robot.link import LinkState, LinkStatus, RobotLink
from ccpp_tui.robot.protocol import FeedLine
from ccpp_tui.robot.simulator import EOL, PtyPort
from ccpp_tui.robot.sources import SourceSpec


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

    def wait_for(self, condition: Callable[[], bool], timeout: float = 10.0) -> None:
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
