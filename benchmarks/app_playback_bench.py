"""Does the whole app keep up when Plan mode plays at 500 steps a second?

Runs the real app headless in a 200x60 terminal, enters Plan mode on a map,
sets the speed, presses space, lets it play for a few seconds of wall-clock
time, and reports:

* the steps made per second of play (the target is the speed itself);
* the playback tick's own time (planner steps + the view's row refreshes),
  median and 95th percentile, and the steps per tick;
* how often the side panel recomputed the plan's metrics (``planner.stats()``),
  which the app caps at about ten times a second.

Maps: ``maps/table2-100x100.txt`` and MovingAI ost003d (194x194) when the
shared maps are present.  Usage::

    python benchmarks/app_playback_bench.py [--movingai DIR] [--seconds 3] [--speed 500]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import statistics
import time
from pathlib import Path

from ccpp_tui.maps.document import MapDocument
from ccpp_tui.ui.app import CcppApp, MapScreen
from ccpp_tui.ui.planning import PlanSession

REPO = Path(__file__).resolve().parent.parent
WINDOW = (200, 60)


def percentile(values: list[float], fraction: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(fraction * len(ordered)))]


async def play(path: Path, seconds: float, speed: int) -> dict[str, float]:
    app = CcppApp(MapDocument.open(path))
    screen: MapScreen = app.map_screen
    ticks: list[float] = []
    steps_per_tick: list[int] = []
    stats_calls = 0
    original_tick = MapScreen._play_tick
    original_stats = PlanSession.stats

    def timed_tick(self: MapScreen) -> None:
        session = self.session
        before = session.step if session else 0
        began = time.perf_counter()
        original_tick(self)
        ticks.append(time.perf_counter() - began)
        steps_per_tick.append((session.step if session else 0) - before)

    def counted_stats(self: PlanSession):  # type: ignore[no-untyped-def]
        nonlocal stats_calls
        stats_calls += 1
        return original_stats(self)

    # Patched on the classes before the app mounts: the timer binds the method then.
    PlanSession.stats = counted_stats  # type: ignore[method-assign]
    MapScreen._play_tick = timed_tick  # type: ignore[method-assign]
    try:
        async with app.run_test(size=WINDOW) as pilot:
            await pilot.press("f3")
            await pilot.app.workers.wait_for_complete()
            await pilot.pause()
            session = screen.session
            assert session is not None
            screen.playback.speed = speed
            stats_before = stats_calls
            await pilot.press("space")
            began, first = time.perf_counter(), session.step
            await asyncio.sleep(seconds)
            elapsed, played = time.perf_counter() - began, session.step - first
            await pilot.press("space")
    finally:
        PlanSession.stats = original_stats  # type: ignore[method-assign]
        MapScreen._play_tick = original_tick  # type: ignore[method-assign]
    busy = [t for t, n in zip(ticks, steps_per_tick, strict=True) if n]
    return {
        "steps_per_second": played / elapsed,
        "total": session.total,
        "tick_median_ms": statistics.median(busy) * 1000 if busy else 0.0,
        "tick_p95_ms": percentile(busy, 0.95) * 1000 if busy else 0.0,
        "steps_per_tick": statistics.median([n for n in steps_per_tick if n] or [0]),
        "stats_per_second": (stats_calls - stats_before) / elapsed,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    default_movingai = REPO.parent / "shared" / "bench-maps" / "movingai"
    parser.add_argument(
        "--movingai", type=Path, default=Path(os.environ.get("CCPP_MOVINGAI_DIR", default_movingai))
    )
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--speed", type=int, default=500)
    args = parser.parse_args()
    maps = [REPO / "maps" / "table2-100x100.txt"]
    ost003d = args.movingai / "ost003d.map"
    if ost003d.exists():
        maps.append(ost003d)
    else:
        print(f"(skipping ost003d: not found in {args.movingai})")
    print(f"window {WINDOW[0]}x{WINDOW[1]}, speed {args.speed} steps/s, {args.seconds} s of play")
    for path in maps:
        result = asyncio.run(play(path, args.seconds, args.speed))
        print(
            f"{path.name:>22}: {result['steps_per_second']:6.0f} steps/s "
            f"({result['steps_per_second'] / args.speed:.0%} of the speed; "
            f"plan {result['total']:,.0f} moves), "
            f"tick median {result['tick_median_ms']:.2f} ms, p95 {result['tick_p95_ms']:.2f} ms, "
            f"{result['steps_per_tick']:.0f} steps/tick, "
            f"stats() {result['stats_per_second']:.1f}/s"
        )


if __name__ == "__main__":
    main()
