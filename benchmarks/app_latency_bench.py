"""Does the app answer a key at once while its slow actions run, on 1000x1000 and 4096x4096?

Runs the real app headless (120x40), on a sparse map of random rectangles
(``ccpp_tui.bench.suite.sparse_rectangles``, 5 % blocked), and for each slow action:

* ``end``: End in Plan mode (the planner runs to the last move, its trail follows it);
* ``t``: the next backtrack, far ahead (a far jump);
* ``export``: ctrl+e, the plan written as the robot's CSV;
* ``monitor``: F4 after an edit, when Monitor mode has to plan the map first;
* ``obs``: an ``OBS`` line in Monitor mode, which replans the rest of the run;

it starts the action and, while it runs, presses a key again and again (the
cursor keys; ``f`` in Monitor mode while it plans), measuring each press's
latency: from the key event to the first frame the app composes after the
key's effect (the cursor moved, the status line changed).  Target: median
<= 100 ms, p95 <= 250 ms.  The maximum shows single stalls; beside it, the
longest pass of the cyclic garbage collector while the action ran (it holds
the interpreter, whichever thread it runs on), and the seconds from the
action's start until it was done.

Then ``escape`` during End, ``--escapes`` times (Home, End, escape once the
planner is 20 % to 80 % of the way): from the key to the first frame that
shows "Stopped at move N", against the same target.  ``--escape-only``
measures only that.  Usage::

    python benchmarks/app_latency_bench.py [--sizes 1000 4096] [--seed 7] [--escapes 5]
"""

from __future__ import annotations

import argparse
import asyncio
import gc
import os
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from textual.pilot import Pilot
from textual.widgets import Input

from ccpp_tui.bench.suite import sparse_rectangles
from ccpp_tui.maps.document import MapDocument
from ccpp_tui.robot.protocol import FeedLine, parse_line
from ccpp_tui.ui.app import CcppApp, MapScreen
from ccpp_tui.ui.widgets.map_view import MapView

WINDOW = (120, 40)
#: the longest one key may wait before it counts as unanswered (seconds)
GIVE_UP = 30.0


class Frames:
    """Counts the frames the app composes (its display calls), with their times."""

    def __init__(self, app: CcppApp) -> None:
        self.last = 0.0
        original = app._display

        def display(screen, renderable):  # type: ignore[no-untyped-def]
            if renderable is not None:
                self.last = time.perf_counter()
            original(screen, renderable)

        app._display = display  # type: ignore[method-assign]


class CollectorPasses:
    """The durations of the cyclic garbage collector's passes (``gc.callbacks``)."""

    def __init__(self) -> None:
        self.seconds: list[float] = []
        self._began = 0.0
        gc.callbacks.append(self._timed)

    def _timed(self, phase: str, info: dict[str, int]) -> None:
        if phase == "start":
            self._began = time.perf_counter()
        else:
            self.seconds.append(time.perf_counter() - self._began)

    def longest_since(self, count: int) -> float:
        return max(self.seconds[count:], default=0.0)

    def close(self) -> None:
        gc.callbacks.remove(self._timed)


async def answered(frames: Frames, pressed: float, changed: Callable[[], bool]) -> float:
    """Seconds from ``pressed`` until a frame after the key's effect."""
    while time.perf_counter() - pressed < GIVE_UP:
        if changed() and frames.last > pressed:
            return frames.last - pressed
        await asyncio.sleep(0.001)
    return GIVE_UP


async def presses_while(
    pilot: Pilot,
    frames: Frames,
    running: Callable[[], bool],
    key: Callable[[int], tuple[str, Callable[[], bool]]],
) -> list[float]:
    """Press keys while ``running()``; each press's latency in seconds."""
    latencies: list[float] = []
    count = 0
    while running():
        name, changed = key(count)
        pressed = time.perf_counter()
        pilot.app.simulate_key(name)
        latencies.append(await answered(frames, pressed, changed))
        count += 1
        await asyncio.sleep(0.02)  # a fast typist: 50 keys a second at most
    return latencies


def cursor_key(view: MapView) -> Callable[[int], tuple[str, Callable[[], bool]]]:
    def key(count: int) -> tuple[str, Callable[[], bool]]:
        before = view.cursor
        return ("up" if count % 2 == 0 else "down"), lambda: view.cursor != before

    return key


def status_key(screen: MapScreen) -> Callable[[int], tuple[str, Callable[[], bool]]]:
    label = screen.status_bar.query_one("#status-message")

    def key(count: int) -> tuple[str, Callable[[], bool]]:
        before = str(label.render())
        return "f", lambda: str(label.render()) != before

    return key


async def settle(pilot: Pilot, screen: MapScreen) -> None:
    while screen.job is not None:
        await pilot.pause(0.05)
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()


async def escapes_during_end(
    pilot: Pilot, frames: Frames, screen: MapScreen, runs: int
) -> list[tuple[int, float]]:
    """Home, End, and escape part of the way, ``runs`` times: (the move it stopped at, seconds)."""
    session = screen.session
    assert session is not None
    label = screen.status_bar.query_one("#status-message")
    stops: list[tuple[int, float]] = []
    for run in range(runs):
        await pilot.press("home")
        await pilot.pause()
        screen.action_end()
        share = 0.2 + 0.6 * run / max(runs - 1, 1)
        while session.step < share * session.total and screen.job is not None:
            await asyncio.sleep(0.01)
        if screen.job is None:
            continue  # the jump was over before the share: nothing to stop
        pressed = time.perf_counter()
        pilot.app.simulate_key("escape")
        seconds = await answered(frames, pressed, lambda: "Stopped at" in str(label.render()))
        stops.append((session.step, seconds))
        await settle(pilot, screen)
    return stops


async def measure(
    size: int, seed: int, folder: Path, escapes: int, escape_only: bool
) -> tuple[dict[str, list[float]], dict[str, float], dict[str, float], list[tuple[int, float]]]:
    """Each action's key latencies, the longest collector pass and its seconds, the escapes."""
    grid = sparse_rectangles(size, size, 0.05, seed)
    app = CcppApp(MapDocument(grid, folder / "bench.txt"))
    screen = app.map_screen
    results: dict[str, list[float]] = {}
    passes = CollectorPasses()
    collector: dict[str, float] = {}
    took: dict[str, float] = {}
    async with app.run_test(size=WINDOW) as pilot:
        frames = Frames(app)
        began = time.perf_counter()
        await pilot.press("f3")
        await settle(pilot, screen)
        session = screen.session
        assert session is not None
        seconds = time.perf_counter() - began
        print(f"  {size}x{size}: planned {session.total:,} moves in {seconds:.0f} s")
        stops = await escapes_during_end(pilot, frames, screen, escapes)
        if escape_only:
            passes.close()
            return results, collector, took, stops
        screen.action_home()  # End from move 0, as without the escapes
        await pilot.pause()
        view = screen.view

        def job_running() -> bool:
            return screen.job is not None

        action_began = time.perf_counter()
        screen.action_end()
        count = len(passes.seconds)
        results["end"] = await presses_while(pilot, frames, job_running, cursor_key(view))
        took["end"] = time.perf_counter() - action_began
        collector["end"] = passes.longest_since(count)
        await settle(pilot, screen)

        screen.action_home()
        await pilot.pause()
        far = next((k for k in session.backtrack_starts if k > 2000), None)
        if far is not None:
            session.backtrack_starts = [far]  # so that t jumps this far from move 0
            action_began = time.perf_counter()
            screen.action_next_backtrack()
            count = len(passes.seconds)
            results["t"] = await presses_while(pilot, frames, job_running, cursor_key(view))
            took["t"] = time.perf_counter() - action_began
            collector["t"] = passes.longest_since(count)
            await settle(pilot, screen)

        await pilot.press("ctrl+e")
        await pilot.pause()
        app.screen.query_one("#path", Input).value = str(folder / "plan.csv")
        action_began = time.perf_counter()
        await pilot.press("enter")
        count = len(passes.seconds)
        results["export"] = await presses_while(pilot, frames, job_running, cursor_key(view))
        took["export"] = time.perf_counter() - action_began
        collector["export"] = passes.longest_since(count)
        await settle(pilot, screen)

        # An edit makes the plan stale: Monitor mode must plan the map again.
        await pilot.press("f2")
        view.cursor = (size - 1, size - 1)
        await pilot.press("space")
        action_began = time.perf_counter()
        await pilot.press("f4")
        count = len(passes.seconds)
        results["monitor"] = await presses_while(pilot, frames, job_running, status_key(screen))
        took["monitor"] = time.perf_counter() - action_began
        collector["monitor"] = passes.longest_since(count)
        await settle(pilot, screen)

        panel = screen.monitor_panel
        state = panel.state
        assert state is not None
        path = state.plan.path
        ahead = path[len(path) // 2]
        lines = ["READY", *(f"POS,{x},{y}" for x, y in path[:50]), f"OBS,{ahead[0]},{ahead[1]}"]
        feed = [
            FeedLine(i * 0.01, line, parse_line(line, grid.size)) for i, line in enumerate(lines)
        ]
        panel._deliver(feed)

        def replanning() -> bool:
            return panel.state is not None and not panel.state.replans

        action_began = time.perf_counter()
        count = len(passes.seconds)
        results["obs"] = await presses_while(pilot, frames, replanning, cursor_key(panel.view))
        took["obs"] = time.perf_counter() - action_began
        collector["obs"] = passes.longest_since(count)
    passes.close()
    return results, collector, took, stops


def percentile(values: list[float], fraction: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(fraction * len(ordered)))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 4096])
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--escapes", type=int, default=5, help="escapes during End, per map")
    parser.add_argument("--escape-only", action="store_true", help="measure only those")
    args = parser.parse_args()
    print(f"window {WINDOW[0]}x{WINDOW[1]}; key-press latency while each action runs")
    print("load average at the start: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    for size in args.sizes:
        with tempfile.TemporaryDirectory() as folder:
            results, collector, took, stops = asyncio.run(
                measure(size, args.seed, Path(folder), args.escapes, args.escape_only)
            )
        if stops:
            times = [seconds * 1000 for _, seconds in stops]
            moves = ", ".join(f"{step:,}" for step, _ in stops)
            verdict = "ok" if statistics.median(times) <= 100 and max(times) <= 250 else "SLOW"
            print(
                f"  {size}x{size}   escape: {len(stops)} stops during End, escape to 'Stopped'"
                f" median {statistics.median(times):6.1f} ms, max {max(times):7.1f} ms"
                f" (at moves {moves})  {verdict}"
            )
        for action, latencies in results.items():
            if not latencies:
                print(
                    f"  {size}x{size} {action:>8}: done before a key could be pressed,"
                    f" in {took[action]:.2f} s"
                )
                continue
            median = statistics.median(latencies) * 1000
            p95 = percentile(latencies, 0.95) * 1000
            verdict = "ok" if median <= 100 and p95 <= 250 else "SLOW"
            print(
                f"  {size}x{size} {action:>8}: {len(latencies):4} keys, median {median:6.1f} ms, "
                f"p95 {p95:6.1f} ms, max {max(latencies) * 1000:7.1f} ms, "
                f"longest gc pass {collector[action] * 1000:6.1f} ms, done in {took[action]:.1f} s"
                f"  {verdict}"
            )
    print("load average at the end: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))


if __name__ == "__main__":
    main()
