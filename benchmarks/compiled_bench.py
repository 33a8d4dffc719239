"""Each compiled planner against its pure-Python predecessor, in one process, runs interleaved.

The predecessors are the tests' oracles (``tests/planner/oracles``): the
planners as they were before their loops were compiled.  On random maps with
10% obstacles (``ccpp_tui.bench.random_obstacles``, start (0, 0)), for each
planner and size: the median wall time of the Python planner and of the
compiled one, their ratio, the compiled time over the compiled ``ccost``'s
on the same map, by the wall clock and in CPU time (the targets of issue
"Planning at compiled speed": ``drive`` within 3x), its time per free cell,
and whether both planned the same path.
The runs alternate (each planner in Python, then compiled, then the next
planner, round after round), so load on a shared machine falls on all alike;
the load average is printed at the start and the end.

``--compiled-only`` skips the Python planners (``drive``'s takes minutes at
2000x2000); ``--memory`` adds each compiled planner's peak memory, in bytes
per cell of the map, each in a process of its own (the peak resident set
size while it plans, the interpreter and the compiled kernels included).
Run from a source checkout::

    python benchmarks/compiled_bench.py [--sizes 1000 2000] [--runs 3] [--planners ccost drive]
        [--compiled-only] [--memory]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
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

#: the source checkout, where a --memory process imports the planners from
ROOT = Path(__file__).resolve().parent.parent

#: what a --memory process runs: one plan, and its peak memory in bytes
PEAK_MEMORY = """
import sys
from ccpp_tui.bench.measure import peak_memory_bytes, reset_peak_memory
from ccpp_tui.bench.suite import random_obstacles
from ccpp_tui.planner.registry import create
side, seed, name = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
grid = random_obstacles(side, side, 0.1, seed=seed)
create(name, random_obstacles(20, 20, 0.1, seed=seed)).run()  # its kernels loaded
reset_peak_memory()
create(name, grid).run()
print(peak_memory_bytes())
"""


def planned(
    make: Callable[[str, Grid], Any], name: str, grid: Grid
) -> tuple[float, float, np.ndarray]:
    """Seconds to build and run a planner, by the wall clock and in CPU time, and its path."""
    began, cpu = time.perf_counter(), time.process_time()
    plan = make(name, grid).run()
    return time.perf_counter() - began, time.process_time() - cpu, plan.xy


def peak_bytes(side: int, seed: int, name: str) -> int:
    """Peak memory of one compiled plan of ``name`` on the random map, in a new process."""
    done = subprocess.run(
        [sys.executable, "-c", PEAK_MEMORY, str(side), str(seed), name],
        capture_output=True, text=True, check=True, cwd=ROOT,
    )  # fmt: skip
    return int(done.stdout.split()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 2000])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--planners", nargs="+", default=["ccost"])
    parser.add_argument("--compiled-only", action="store_true")
    parser.add_argument("--memory", action="store_true")
    args = parser.parse_args()
    began = time.perf_counter()
    compiled = compile_all()
    print(f"kernels {'compiled' if compiled else 'loaded'} in {time.perf_counter() - began:.1f} s")
    for name in args.planners:
        # A kernel loads from the cache on its first call: not in the first run's time.
        create(name, random_obstacles(20, 20, 0.1, seed=args.seed)).run()
    print(f"load average at the start: {os.getloadavg()[0]:.2f}")
    print(
        "| planner | size | Python s | compiled s | faster | compiled s / `ccost`'s "
        "| CPU s / `ccost`'s | compiled µs/cell | peak B/cell | same path |"
    )
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
    for side in args.sizes:
        grid: Grid = random_obstacles(side, side, 0.1, seed=args.seed)
        python_runs: dict[str, list[float]] = {name: [] for name in args.planners}
        compiled_runs: dict[str, list[float]] = {name: [] for name in args.planners}
        cpu_runs: dict[str, list[float]] = {name: [] for name in args.planners}
        same = dict.fromkeys(args.planners, True)
        for _ in range(args.runs):
            for name in args.planners:
                seconds, cpu, new = planned(create, name, grid)
                compiled_runs[name].append(seconds)
                cpu_runs[name].append(cpu)
                if not args.compiled_only:
                    seconds, _, old = planned(python_planner, name, grid)
                    python_runs[name].append(seconds)
                    same[name] &= bool(np.array_equal(old, new))
                    del old
                del new
        paper = statistics.median(compiled_runs["ccost"]) if "ccost" in compiled_runs else None
        # CPU time: steadier than the wall clock's on a busy machine.
        paper_cpu = statistics.median(cpu_runs["ccost"]) if "ccost" in cpu_runs else None
        for name in args.planners:
            fast = statistics.median(compiled_runs[name])
            cpu_share = statistics.median(cpu_runs[name]) / paper_cpu if paper_cpu else None
            slow = statistics.median(python_runs[name]) if python_runs[name] else None
            peak = peak_bytes(side, args.seed, name) / side**2 if args.memory else None
            print(
                f"| {name} | {side}x{side} | {'-' if slow is None else f'{slow:.2f}'} "
                f"| {fast:.3f} | {'-' if slow is None else f'{slow / fast:.1f}x'} "
                f"| {'-' if paper is None else f'{fast / paper:.2f}'} "
                f"| {'-' if cpu_share is None else f'{cpu_share:.2f}'} "
                f"| {fast / grid.free_count * 1e6:.3f} "
                f"| {'-' if peak is None else f'{peak:.0f}'} "
                f"| {'-' if slow is None else 'yes' if same[name] else 'NO'} |",
                flush=True,
            )
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
