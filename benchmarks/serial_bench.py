"""How fast the robot link keeps up: POS floods through a real pseudo-terminal.

A writer thread plays the robot on the master side of a pty; the monitor's
:class:`~ccpp_tui.robot.link.RobotLink` reads the slave side (``/dev/pts/N``)
with pyserial, exactly as it reads a USB serial device, and every batch is
applied to a :class:`~ccpp_tui.robot.coverage.CoverageState`.  The plan is a
boustrophedon over a blank map with one cell per line, so every report is on
plan and the run ends with full coverage (which is checked).

Two runs:

1. **Flood**: 20,000 ``POS`` lines written as fast as the pty takes them.
   Reports lines a second processed (first line to last) and batches a
   second (the rate of UI updates; the link caps it at 30).
2. **Paced at 1,000 lines a second** (115200 baud of ``POS`` lines): the lag
   from the write of each batch's oldest line (the one that waited longest)
   to the consumer applying the batch, median, 95th percentile and maximum;
   the target is under 100 ms.

With ``--ui`` each run also goes through the app's Monitor panel in a
headless Textual app (the map view, the stats and the log included), and the
lag is measured when the panel has drawn the batch's cells.

Usage::

    python benchmarks/serial_bench.py [--lines 20000] [--rate 1000] [--seconds 5] [--ui]
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import threading
import time
from dataclasses import dataclass, field

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.robot.coverage import CoverageState
from ccpp_tui.robot.link import LinkState, LinkStatus, RobotLink
from ccpp_tui.robot.protocol import FeedLine
from ccpp_tui.robot.sim.follower import EOL, PtyPort
from ccpp_tui.robot.sources import SerialSpec


@dataclass
class Run:
    """What one run measured."""

    lines: int = 0
    batches: int = 0
    first: float | None = None
    last: float = 0.0
    lags: list[float] = field(default_factory=list)

    def report(self, title: str) -> None:
        seconds = self.last - (self.first or self.last)
        rate = self.lines / seconds if seconds else float("inf")
        print(f"{title}")
        print(f"  lines processed      {self.lines:,} in {seconds:.2f} s: {rate:,.0f} lines/s")
        batch_rate = self.batches / seconds if seconds else 0.0
        print(f"  updates (batches)    {self.batches:,}: {batch_rate:.1f} a second")
        if self.lags:
            lags = sorted(self.lags)
            p95 = (
                statistics.quantiles(lags, n=20, method="inclusive")[-1]
                if len(lags) > 1
                else lags[0]
            )
            print(
                f"  lag write->applied   median {statistics.median(lags) * 1000:.1f} ms, "
                f"p95 {p95 * 1000:.1f} ms, max {lags[-1] * 1000:.1f} ms"
            )


def blank_plan(lines: int) -> tuple[Grid, list[str]]:
    """A blank map whose plan has ``lines`` cells, and the POS lines of that plan."""
    width = 200
    grid = Grid.blank(width, max(1, -(-lines // width)))
    path = plan_coverage(grid, (0, 0)).path[:lines]
    return grid, [f"POS,{x},{y}" for x, y in path]


class Robot(threading.Thread):
    """Writes ``lines`` to the pty, at ``rate`` lines a second (0: flat out), noting when."""

    def __init__(self, port: PtyPort, lines: list[str], rate: float) -> None:
        super().__init__(daemon=True)
        self.port = port
        self.lines = lines
        self.rate = rate
        self.written_at: list[float] = [0.0] * len(lines)

    def run(self) -> None:
        self.port.wait_connected(10)
        lines = self.lines
        if self.rate <= 0:
            chunk = 64  # about the pty's 4 KB buffer per write
            for i in range(0, len(lines), chunk):
                part = lines[i : i + chunk]
                self.port.write(b"".join(line.encode() + EOL for line in part))
                now = time.monotonic()
                for j in range(i, i + len(part)):
                    self.written_at[j] = now
            return
        began = time.monotonic()
        for i, line in enumerate(lines):
            due = began + i / self.rate
            ahead = due - time.monotonic()
            if ahead > 0:
                time.sleep(ahead)
            self.written_at[i] = time.monotonic()
            self.port.write(line.encode() + EOL)


def run_headless(lines: list[str], grid: Grid, rate: float) -> Run:
    port = PtyPort()
    robot = Robot(port, lines, rate)
    state = CoverageState(grid, plan_coverage(grid, (0, 0)))
    result = Run()
    done = threading.Event()

    def on_lines(batch: list[FeedLine]) -> None:
        oldest = state.positions  # the batch's first line waited longest
        state.apply(batch)
        now = time.monotonic()
        result.first = result.first if result.first is not None else now
        result.last = now
        result.batches += 1
        result.lines = state.positions
        result.lags.append(now - robot.written_at[oldest])
        if state.positions >= len(lines):
            done.set()

    def on_status(status: LinkStatus) -> None:
        if status.state is LinkState.FAILED:
            print(status.message)
            done.set()

    link = RobotLink(SerialSpec(port.name), grid.size, on_lines, on_status)
    thread = link.start()
    robot.start()
    done.wait(120)
    link.stop()
    thread.join(2)
    port.close()
    if state.coverage < len(lines) / max(1, state.planned_count) - 1e-9:
        raise SystemExit(f"lost lines: {state.positions} of {len(lines)}")
    return result


def run_ui(lines: list[str], grid: Grid, rate: float) -> Run:
    """The same feed through the app's Monitor panel; lag is to the batch being drawn."""
    from textual import on
    from textual.app import App, ComposeResult

    from ccpp_tui.ui.messages import MonitorUpdated
    from ccpp_tui.ui.modes.monitor import MonitorPanel

    port = PtyPort()
    robot = Robot(port, lines, rate)
    plan = plan_coverage(grid, (0, 0))
    result = Run()
    seen = [0]

    class Bench(App[None]):
        def compose(self) -> ComposeResult:
            yield MonitorPanel(SerialSpec(port.name), grid=grid, plan=plan)

        @on(MonitorUpdated)
        def drawn(self, message: MonitorUpdated) -> None:
            state = message.panel.state
            now = time.monotonic()
            if state is None or state.positions == seen[0]:
                return
            result.first = result.first if result.first is not None else now
            result.last = now
            result.batches += 1
            result.lines = state.positions
            result.lags.append(now - robot.written_at[seen[0]])
            seen[0] = state.positions

    async def drive() -> None:
        app = Bench()
        async with app.run_test(size=(160, 50)) as pilot:
            panel = app.query_one(MonitorPanel)
            robot.start()
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline:
                await pilot.pause(0.05)
                if panel.state is not None and panel.state.positions >= len(lines):
                    break

    asyncio.run(drive())
    port.close()
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--lines", type=int, default=20_000, help="POS lines in the flood")
    parser.add_argument("--rate", type=float, default=1000.0, help="lines a second when paced")
    parser.add_argument("--seconds", type=float, default=5.0, help="length of the paced run")
    parser.add_argument("--ui", action="store_true", help="also run through the Monitor panel")
    args = parser.parse_args()

    grid, flood = blank_plan(args.lines)
    paced = flood[: int(args.rate * args.seconds)]
    run_headless(flood[:500], grid, 0)  # warm up imports, the planner and the pty
    run_headless(flood, grid, 0).report(f"flood: {len(flood):,} POS lines as fast as the pty takes")
    run_headless(paced, grid, args.rate).report(
        f"paced: {len(paced):,} POS lines at {args.rate:,.0f} a second"
    )
    if args.ui:
        run_ui(flood, grid, 0).report(f"flood through the Monitor panel: {len(flood):,} lines")
        run_ui(paced, grid, args.rate).report(
            f"paced through the Monitor panel: {len(paced):,} lines at {args.rate:,.0f}/s"
        )


if __name__ == "__main__":
    main()
