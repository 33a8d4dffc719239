"""Where the planner's time goes on one benchmark map: phases and a cProfile listing.

The phases are timed in CPU time (``time.process_time``), which a shared,
busy machine disturbs less than wall-clock time: construction (C-cost
initialisation), the walk (the compiled move loop with its backtracking
searches), and building the :class:`~ccpp_tui.planner.Plan`.  Each phase is
the minimum over ``--runs`` runs.  Then one run under cProfile, sorted by
own time (the profiler slows the per-move Python loops most, so read its
listing for shares, not for speed; the compiled walk is one entry).  Usage::

    python benchmarks/profile_planner.py [MAP] [--runs 3] [--seed 2017] [--top 12]

MAP is a name from ``ccpp-tui bench`` (default ``sparse-1000x1000``) or a map file.
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import pstats
import sys
import time
from pathlib import Path

from ccpp_tui.bench.suite import DEFAULT_SEED, scaling_suite, standard_suite
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner.ccost import CCostPlanner


def find_map(name: str, seed: int) -> Grid:
    if Path(name).is_file():
        return load_map(name)
    for bench_map in standard_suite(seed) + scaling_suite(seed):
        if bench_map.name == name:
            return bench_map.grid
    sys.exit(f"profile_planner: no benchmark map or file called {name!r}")


def phases(grid: Grid) -> dict[str, float]:
    """CPU seconds of each phase of one planning run."""
    gc.collect()
    began = time.process_time()
    planner = CCostPlanner(grid)
    built = time.process_time()
    planner.run()  # the compiled walk with its searches, and the finished plan
    ran = time.process_time()
    planner.plan()  # the plan again, to tell its share
    planned = time.process_time()
    plan = planned - ran
    return {
        "init": built - began,
        "walk": ran - built - plan,
        "plan": plan,
        "total": ran - began,
        "moves": planner.steps,
        "searched": planner.searched,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("map", nargs="?", default="sparse-1000x1000")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED)
    parser.add_argument("--top", type=int, default=12)
    args = parser.parse_args()
    grid = find_map(args.map, args.seed)
    runs = [phases(grid) for _ in range(args.runs)]
    best = {key: min(run[key] for run in runs) for key in runs[0]}
    print(
        f"{args.map}: {grid.width}x{grid.height}, {best['moves']:,} moves, "
        f"{best['searched']:,} cells searched; CPU ms, best of {args.runs}:"
    )
    for key in ("init", "walk", "plan", "total"):
        print(f"  {key:7} {best[key] * 1000:9.1f}")
    print(f"  {best['total'] / best['moves'] * 1e6:.2f} µs per move")
    profile = cProfile.Profile()
    profile.runcall(lambda: CCostPlanner(grid).run())
    pstats.Stats(profile).sort_stats("tottime").print_stats(args.top)


if __name__ == "__main__":
    main()
