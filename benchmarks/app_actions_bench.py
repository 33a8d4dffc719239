"""How long the app's slow actions take on a large map: F3's plan, End, and F4 after an edit.

The real app runs headless (120x40) on a sparse map (``sparse_rectangles``,
5% obstacles, seed 7), in a fresh process per run: F3 plans the map and opens
Plan mode at move 0, End jumps to the last move, then an edit (one obstacle
in the far corner) makes the plan stale, and F4 plans it again for Monitor
mode and prepares the run.  Each time is from the key to the end of its
background job.  With ``--code DIR`` (repeatable) each run of this checkout
is followed by one of each other checkout (its ``ccpp_tui`` first on
``PYTHONPATH``), so that all see the same load; the table gives medians and
how many times sooner this checkout is.

Usage::

    python benchmarks/app_actions_bench.py [--size 4096] [--runs 3] [--code DIR ...]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ACTIONS = ("F3", "End", "F4")


async def _settle(pilot: Any, screen: Any) -> None:
    while screen.job is not None:
        await pilot.pause(0.05)
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()


async def _time_actions(size: int) -> dict[str, float]:
    """The three actions' seconds, in this process, from whichever ``ccpp_tui`` it imports."""
    try:
        from ccpp_tui.bench.suite import sparse_rectangles
        from ccpp_tui.maps.document import MapDocument
    except ImportError:  # a checkout from before the package had a folder per concern
        from ccpp_tui.editing import MapDocument  # type: ignore[no-redef]

        from ccpp_tui.bench import sparse_rectangles  # type: ignore[no-redef]
    from ccpp_tui.ui.app import CcppApp

    took: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as folder:
        app = CcppApp(MapDocument(sparse_rectangles(size, size, 0.05, 7), Path(folder) / "m.txt"))
        screen = app.map_screen
        async with app.run_test(size=(120, 40)) as pilot:
            began = time.perf_counter()
            await pilot.press("f3")
            await _settle(pilot, screen)
            took["F3"] = time.perf_counter() - began
            screen.action_home()
            await pilot.pause()
            began = time.perf_counter()
            screen.action_end()
            await pilot.pause()
            await _settle(pilot, screen)
            took["End"] = time.perf_counter() - began
            await pilot.press("f2")
            screen.view.cursor = (size - 1, size - 1)
            await pilot.press("space")
            began = time.perf_counter()
            await pilot.press("f4")
            await _settle(pilot, screen)
            took["F4"] = time.perf_counter() - began
    return took


def run_once(size: int, code: Path | None) -> dict[str, float]:
    """One fresh process's times, from ``code`` (None: this checkout)."""
    env = dict(os.environ)
    if code is not None:
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(code), env.get("PYTHONPATH")]))
    done = subprocess.run(
        [sys.executable, __file__, "--child", str(size)],
        env=env,
        cwd=code,
        capture_output=True,
        text=True,
        check=True,
    )
    times: dict[str, float] = json.loads(done.stdout.strip().splitlines()[-1])
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=4096)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--code", type=Path, action="append", default=[])
    parser.add_argument("--child", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(asyncio.run(_time_actions(args.child))))
        return
    codes: list[Path | None] = [None, *(code.resolve() for code in args.code)]
    runs: dict[Path | None, list[dict[str, float]]] = {code: [] for code in codes}
    print("load average at the start: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    for _ in range(args.runs):
        for code in codes:
            runs[code].append(run_once(args.size, code))
    print("load average at the end:   {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    medians = {
        code: {action: statistics.median(run[action] for run in runs[code]) for action in ACTIONS}
        for code in codes
    }
    print(f"{args.size}x{args.size}, medians of {args.runs} (seconds from the key to the end)")
    print(f"| code | {' | '.join(ACTIONS)} |")
    print(f"| --- |{' ---: |' * len(ACTIONS)}")
    for code in codes:
        name = "this checkout" if code is None else str(code)
        cells = []
        for action in ACTIONS:
            seconds = medians[code][action]
            sooner = "" if code is None else f" ({seconds / medians[None][action]:.1f}x)"
            cells.append(f"{seconds:.1f}{sooner}")
        print(f"| {name} | {' | '.join(cells)} |")


if __name__ == "__main__":
    main()
