"""Each compiled planner against its pure-Python predecessor, in one process, runs interleaved.

The predecessors are the tests' oracles (``tests/planner/oracles``): the
planners as they were before their loops were compiled.  On random maps with
10% obstacles (``ccpp_tui.bench.random_obstacles``, start (0, 0)), for each
planner and size: the median wall time of the Python planner and of the
compiled one, their ratio, the compiled time per free cell over the compiled
``ccost`` one, and whether both planned the same path.  The runs alternate
(Python, compiled, Python, ...), so load on a shared machine falls on both
alike; the load average is printed at the start and the end.  Run from a
source checkout::

    python benchmarks/compiled_bench.py [--sizes 1000 2000] [--runs 3] [--planners ccost]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from ccpp_tui.bench.suite import random_obstacles
from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner.kernels import compile_all
from ccpp_tui.planner.registry import create
from tests.planner.oracles import python_planner


def planned(make: Callable[[str, Grid], Any], name: str, grid: Grid) -> tuple[float, np.ndarray]:
    """Seconds to build and run a planner, and its path."""
    began = time.perf_counter()
    plan = make(name, grid).run()
    return time.perf_counter() - began, plan.xy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 2000])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--planners", nargs="+", default=["ccost"])
    args = parser.parse_args()
    began = time.perf_counter()
    compiled = compile_all()
    print(f"kernels {'compiled' if compiled else 'loaded'} in {time.perf_counter() - began:.1f} s")
    print(f"load average at the start: {os.getloadavg()[0]:.2f}")
    print("| planner | size | Python s | compiled s | faster | compiled µs/cell | same path |")
    print("| --- | --- | ---: | ---: | ---: | ---: | --- |")
    for side in args.sizes:
        grid: Grid = random_obstacles(side, side, 0.1, seed=args.seed)
        for name in args.planners:
            python_runs, compiled_runs = [], []
            same = True
            for _ in range(args.runs):
                seconds, old = planned(python_planner, name, grid)
                python_runs.append(seconds)
                seconds, new = planned(create, name, grid)
                compiled_runs.append(seconds)
                same &= bool(np.array_equal(old, new))
                del old, new
            slow, fast = statistics.median(python_runs), statistics.median(compiled_runs)
            print(
                f"| {name} | {side}x{side} | {slow:.2f} | {fast:.3f} | {slow / fast:.1f}x "
                f"| {fast / grid.free_count * 1e6:.3f} | {'yes' if same else 'NO'} |",
                flush=True,
            )
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
