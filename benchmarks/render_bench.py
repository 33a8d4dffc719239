"""How fast the map view draws: full redraws of a big map, and planner stepping.

Two measurements, in a headless Textual app with a 200x60 map window:

1. **Full redraw** of the window onto the largest MovingAI map (ost000a,
   487x969): the time of the 60 ``render_line`` calls, at every zoom, with a
   cold strip cache (every row built) and a warm one (every row cached), at a
   different scroll position each time.  The target is under 20 ms.
2. **Stepping at 500 steps a second** on ``maps/table2-100x100.txt`` and on
   ost003d (194x194): per 60 Hz frame about 8 planner steps, each followed by
   ``follow_move`` (which refreshes only the rows it changed), then one screen
   update.  It reports the work per step and per frame, how many lines each
   frame redrew, and compares with a full redraw per frame.

Medians over many repetitions; the machine is shared, so read ratios rather
than absolute numbers.  Usage::

    python benchmarks/render_bench.py [--movingai DIR] [--redraws 200] [--seconds 2]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import random
import statistics
import sys
import time
from pathlib import Path

from textual.app import App, ComposeResult
from textual.geometry import Region

from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner.ccost import CCostPlanner
from ccpp_tui.ui.widgets.map_view import ZOOM_WIDTHS, MapView

REPO = Path(__file__).resolve().parent.parent
WINDOW = (200, 60)
STEPS_PER_SECOND = 500
FRAMES_PER_SECOND = 60


class TimedMapView(MapView):
    """The map view, counting the lines it draws and the time it takes."""

    def __init__(self, grid: Grid) -> None:
        super().__init__(grid)
        self.lines_drawn = 0
        self.draw_seconds = 0.0

    def render_line(self, y: int):  # type: ignore[no-untyped-def]
        began = time.perf_counter()
        strip = super().render_line(y)
        self.draw_seconds += time.perf_counter() - began
        self.lines_drawn += 1
        return strip


class BenchApp(App[None]):
    CSS = "TimedMapView { width: 1fr; height: 1fr; }"

    def __init__(self, grid: Grid) -> None:
        super().__init__()
        self.grid = grid

    def compose(self) -> ComposeResult:
        yield TimedMapView(self.grid)


def median_ms(samples: list[float]) -> str:
    return f"{statistics.median(samples) * 1000:7.2f} ms"


def p95_ms(samples: list[float]) -> str:
    return f"{statistics.quantiles(samples, n=20)[-1] * 1000:6.2f} ms"


def redraw_seconds(view: MapView) -> float:
    began = time.perf_counter()
    for y in range(view.size.height):
        view.render_line(y)
    return time.perf_counter() - began


async def bench_full_redraw(grid: Grid, redraws: int) -> None:
    print(f"\nFull redraw of a {WINDOW[0]}x{WINDOW[1]} window onto {grid.width}x{grid.height}")
    planner = CCostPlanner(grid)
    planner.run(max_moves=grid.free_count // 2)
    app = BenchApp(grid)
    async with app.run_test(size=WINDOW) as pilot:
        view = app.query_one(TimedMapView)
        await pilot.pause()
        assert tuple(view.size) == WINDOW, view.size
        rng = random.Random(1)
        for label, source in (("map only", None), ("planner half-way", planner)):
            view.show_planner(source)
            for zoom, width in enumerate(ZOOM_WIDTHS):
                view.zoom = zoom
                await pilot.pause()
                cold: list[float] = []
                warm: list[float] = []
                for _ in range(redraws):
                    x = rng.randrange(max(1, grid.width * width - WINDOW[0]))
                    y = rng.randrange(max(1, grid.height - WINDOW[1]))
                    view.scroll_to(x, y, animate=False, immediate=True)
                    view.notify_style_update()  # empties every cache of the view
                    cold.append(redraw_seconds(view))
                    warm.append(redraw_seconds(view))
                print(
                    f"  {label:17} zoom {zoom} ({width} char/cell): "
                    f"cold {median_ms(cold)} (p95 {p95_ms(cold)})  warm {median_ms(warm)}"
                    f"  (median of {redraws})"
                )
            # Textual's own render_lines on top (line cache, crop) for comparison.
            view.zoom = 0
            await pilot.pause()
            whole: list[float] = []
            for _ in range(max(10, redraws // 4)):
                view.notify_style_update()
                view._styles_cache.clear()
                began = time.perf_counter()
                view.render_lines(Region(0, 0, *WINDOW))
                whole.append(time.perf_counter() - began)
            print(f"  {label:17} zoom 0 via Widget.render_lines (cold): {median_ms(whole)}")


class SteppingApp(BenchApp):
    """Steps the planner at a fixed rate from a 60 Hz timer, as the app's Play does."""

    def __init__(self, grid: Grid, full_refresh: bool) -> None:
        super().__init__(grid)
        self.full_refresh = full_refresh
        self.planner = CCostPlanner(grid)
        self.steps = 0
        self.step_seconds = 0.0
        self.began = 0.0

    def on_mount(self) -> None:
        view = self.query_one(TimedMapView)
        view.show_planner(self.planner)
        view.zoom = 1
        self.began = time.perf_counter()
        self.timer = self.set_interval(1 / FRAMES_PER_SECOND, self.tick)

    def tick(self) -> None:
        view = self.query_one(TimedMapView)
        began = time.perf_counter()
        owed = int((began - self.began) * STEPS_PER_SECOND) - self.steps
        for _ in range(owed):
            move = self.planner.step()
            if move is None:
                self.planner.reset()
                view.sync_planner()
            else:
                view.follow_move(move)
            self.steps += 1
        # Follow the robot: this scrolls (a full redraw) only when the robot
        # leaves the window, and then centres it.
        view.scroll_to_cell(self.planner.position, jump=True)
        if self.full_refresh:
            view.refresh()
        self.step_seconds += time.perf_counter() - began


async def bench_stepping(grid: Grid, name: str, seconds: float) -> None:
    """Planner steps + follow_move at 500 steps/s for ``seconds``, with real screen updates."""
    print(f"\nStepping {name} ({grid.width}x{grid.height}) at {STEPS_PER_SECOND} steps/s")
    for full_refresh in (False, True):
        app = SteppingApp(grid, full_refresh)
        async with app.run_test(size=WINDOW) as pilot:
            await pilot.pause()
            view = app.query_one(TimedMapView)
            view.lines_drawn = 0
            view.draw_seconds = 0.0
            steps, step_seconds = app.steps, app.step_seconds
            wall, cpu = time.perf_counter(), time.process_time()
            await asyncio.sleep(seconds)
            wall = time.perf_counter() - wall
            cpu = time.process_time() - cpu
            app.timer.stop()
            steps = app.steps - steps
            step_seconds = app.step_seconds - step_seconds
            mode = "full refresh per frame" if full_refresh else "changed rows only"
            print(
                f"  {mode:22}: {steps / wall:5.0f} steps/s,"
                f" step+follow_move {step_seconds / steps * 1e6:5.1f} µs/step,"
                f" {view.lines_drawn / wall:6.0f} lines drawn/s"
                f" ({view.draw_seconds / wall * 100:4.1f}% of the time in render_line),"
                f" process CPU {cpu / wall * 100:3.0f}%"
            )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    default = os.environ.get("CCPP_MOVINGAI_DIR", str(REPO.parent / "shared/bench-maps/movingai"))
    parser.add_argument("--movingai", type=Path, default=Path(default), help="MovingAI maps")
    parser.add_argument("--redraws", type=int, default=200, help="redraws per measurement")
    parser.add_argument("--seconds", type=float, default=2.0, help="stepping time per map")
    args = parser.parse_args(argv)
    big = args.movingai / "ost000a.map"
    medium = args.movingai / "ost003d.map"
    if not big.is_file() or not medium.is_file():
        print(f"MovingAI maps not found in {args.movingai} (use --movingai DIR)", file=sys.stderr)
        return 2

    async def run() -> None:
        await bench_full_redraw(load_map(big), args.redraws)
        await bench_stepping(
            load_map(REPO / "maps/table2-100x100.txt"), "table2-100x100", args.seconds
        )
        await bench_stepping(load_map(medium), "ost003d", args.seconds)

    asyncio.run(run())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
