"""What one ``step()`` and one ``step_back()`` cost, as the app calls them, per planner.

On a random map with 10% obstacles (``ccpp_tui.bench.random_obstacles``,
start (0, 0)) each planner steps from move 0 to the end, then steps back to
move 0; the figures are microseconds per move, the median of ``--runs``
runs, next to ``run()``'s per move.  Each run is a fresh process; with
``--code DIR`` (which may be repeated) the runs alternate between this
checkout and the one in DIR (its ``ccpp_tui`` first on ``PYTHONPATH``), so
load on a shared machine falls on all alike.  The load average is printed at the start and the end.
Usage::

    python benchmarks/stepping_bench.py [--side 300] [--runs 5] [--planners ccost] [--code DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent

# One run in a fresh process: prints {"step": µs, "back": µs, "run": µs, "moves": n}.
ONE_RUN = """
import json, sys, time
from ccpp_tui.bench.suite import random_obstacles
from ccpp_tui.planner.registry import create
try:
    from ccpp_tui.planner.kernels import compile_all
except ImportError:  # code from before the kernels
    pass
else:
    compile_all()
name, side, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
grid = random_obstacles(side, side, 0.1, seed=seed)
create(name, grid).run()  # every kernel loaded before the timing
planner = create(name, grid)
step, step_back = planner.step, planner.step_back
began = time.perf_counter()
while step() is not None:
    pass
stepped = time.perf_counter() - began
moves = planner.steps
began = time.perf_counter()
while step_back() is not None:
    pass
back = time.perf_counter() - began
planner = create(name, grid)
began = time.perf_counter()
planner.run()
ran = time.perf_counter() - began
us = 1e6 / moves
print(json.dumps({"step": stepped * us, "back": back * us, "run": ran * us, "moves": moves}))
"""


def one_run(code: Path, name: str, side: int, seed: int) -> dict[str, float]:
    env = dict(
        os.environ,
        PYTHONPATH=os.pathsep.join(filter(None, [str(code), os.environ.get("PYTHONPATH")])),
    )
    done = subprocess.run(
        [sys.executable, "-c", ONE_RUN, name, str(side), str(seed)],
        env=env,
        cwd=code,
        capture_output=True,
        text=True,
        check=True,
    )
    figures: dict[str, float] = json.loads(done.stdout.splitlines()[-1])
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--side", type=int, default=300)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--planners", nargs="+", default=["ccost"])
    parser.add_argument(
        "--code", type=Path, action="append", default=[], help="a source checkout to compare with"
    )
    args = parser.parse_args()
    codes = {"this checkout": HERE} | {str(code): code.resolve() for code in args.code}
    print(f"load average at the start: {os.getloadavg()[0]:.2f}")
    print("| planner | code | moves | step() µs | step_back() µs | run() µs a move |")
    print("| --- | --- | ---: | ---: | ---: | ---: |")
    for name in args.planners:
        runs: dict[str, list[dict[str, float]]] = {label: [] for label in codes}
        for _ in range(args.runs):
            for label, code in codes.items():
                runs[label].append(one_run(code, name, args.side, args.seed))
        for label, figures in runs.items():
            median = {key: statistics.median(run[key] for run in figures) for key in figures[0]}
            print(
                f"| {name} | {label} | {median['moves']:,.0f} | {median['step']:.2f} "
                f"| {median['back']:.2f} | {median['run']:.3f} |",
                flush=True,
            )
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    began = time.perf_counter()
    main()
    print(f"{time.perf_counter() - began:.0f} s in all")
