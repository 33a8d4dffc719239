"""DARP's makespan against ours, with DARP given every cell, measured with DARP's own code.

DARP (Kapoutsis, Chatzichristofis and Kosmatopoulos, "DARP: Divide Areas
Algorithm for Optimal Multi-Robot Coverage Path Planning", J. Intelligent &
Robotic Systems 86, 2017) divides a grid of cells among K robots, then drives
a spanning-tree coverage tour (STC) around each territory on the grid of
half-cells.  Here DARP runs on the map's own cells (each a DARP cell: its
tour covers every one, where DARP's native 2x2 blocks would leave the cells
of partly blocked blocks), from the same starts as ``plan --robots K``
(robot 1 on the map's start, the rest by farthest-point sampling); the cells
outside the starts' component are obstacles to it, as DARP refuses a map of
several components.  Its best tour a robot (of its four spanning-tree
modes, as its ``MultiRobotPathPlanner`` picks them) is timed under our robot
model: a move of half a cell takes ``cell_size / 2 / speed``, each quarter
turn ``turn_seconds``, and the tour stops on its last new half-cell (no
drive back to the start).  Ours is ``plan_fleet`` with the ``drive`` planner.

Printed per map and K: the reachable cells, whether DARP converged (within
``--max-iter`` iterations of its loop and ``--timeout`` seconds), its
iterations and seconds, its makespan and ours, each over the lower bound
(``ceil((reachable - K) / K)`` moves, no turn), and ours in seconds.  The
load average is printed at the start and the end.  DARP needs opencv
(``pip install opencv-python-headless``); its drawing (pygame) is never
imported.  Run from a source checkout, with a checkout of alice-st/DARP::

    python benchmarks/darp_compare.py ~/src/DARP [--robots 2 3 4 8] [--timeout 120]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import multiprocessing
import os
import sys
import time
import types
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from ccpp_tui.bench.suite import BUNDLED_MAPS, random_obstacles
from ccpp_tui.fleet import choose_starts, plan_fleet, reachable
from ccpp_tui.fleet.schedule import quarter_turns
from ccpp_tui.maps import load_map
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import RobotModel

MOVINGAI = Path(__file__).resolve().parents[2] / "shared" / "bench-maps" / "movingai"


def import_darp(checkout: Path) -> Any:
    """DARP's ``MultiRobotPathPlanner`` from its checkout, without its drawing.

    Two shims, neither touching DARP's algorithm: its visualisation module
    (pygame, scikit-learn) is replaced by an empty one, as the planner only
    draws when asked to, and ``numpy.float_`` (gone in NumPy 2, named in one
    of its type hints) is put back as ``float64``.
    """
    drawing = types.ModuleType("Visualization")
    drawing.darp_area_visualization = None  # type: ignore[attr-defined]
    drawing.visualize_paths = None  # type: ignore[attr-defined]
    sys.modules["Visualization"] = drawing
    if not hasattr(np, "float_"):
        np.float_ = np.float64  # type: ignore[attr-defined]
    sys.path.insert(0, str(checkout))
    from multiRobotPathPlanner import MultiRobotPathPlanner  # type: ignore[import-not-found]

    return MultiRobotPathPlanner


def tour_seconds(connections: list[tuple[int, int, int, int]], robot: RobotModel) -> float:
    """A DARP tour's drive time: half-cell moves and quarter turns, up to its last new half-cell."""
    cells = [(connections[0][0], connections[0][1])] + [(c[2], c[3]) for c in connections]
    seen: set[tuple[int, int]] = set()
    last_new = 0
    for index, cell in enumerate(cells):
        if cell not in seen:
            seen.add(cell)
            last_new = index
    xy = np.array([[col, row] for row, col in cells[: last_new + 1]], dtype=np.int64)
    moves = len(xy) - 1
    turns = int(quarter_turns(xy).sum())
    return moves * robot.cell_size / 2 / robot.speed + turns * robot.turn_seconds


def run_darp(
    checkout: str, grid: Grid, starts: list[Cell], max_iter: int, robot: RobotModel
) -> dict[str, Any]:
    """DARP on every reachable cell of ``grid`` from ``starts`` (in a child process)."""
    planner_class = import_darp(Path(checkout))
    component = reachable(grid, starts[0])
    rows, cols = grid.height, grid.width
    obstacles = np.flatnonzero(~component.ravel()).tolist()
    positions = [y * cols + x for x, y in starts]
    began = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        darp = planner_class(rows, cols, False, positions, [], obstacles, False, MaxIter=max_iter)
    seconds = time.perf_counter() - began
    result: dict[str, Any] = {
        "converged": bool(darp.DARP_success),
        "iterations": int(darp.iterations),
        "seconds": seconds,
    }
    if darp.DARP_success:
        tours = darp.best_case.paths
        covered = np.zeros((rows, cols), dtype=bool)
        for tour in tours:
            for r1, c1, r2, c2 in tour:
                covered[r1 // 2, c1 // 2] = covered[r2 // 2, c2 // 2] = True
        result["coverage"] = float(np.count_nonzero(covered & component)) / int(component.sum())
        result["makespan"] = max(tour_seconds(tour, robot) for tour in tours)
    return result


def _child(queue: Any, *args: Any) -> None:
    try:
        queue.put(run_darp(*args))
    except BaseException as error:  # DARP calls sys.exit on inputs it refuses
        queue.put({"converged": False, "error": f"{type(error).__name__}: {error}"})


def darp_with_timeout(
    checkout: str, grid: Grid, starts: list[Cell], max_iter: int, robot: RobotModel, timeout: float
) -> dict[str, Any]:
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=_child, args=(queue, checkout, grid, starts, max_iter, robot))
    began = time.perf_counter()
    child.start()
    child.join(timeout)
    if child.is_alive():
        child.terminate()
        child.join()
        return {"converged": False, "seconds": time.perf_counter() - began, "error": "timeout"}
    result: dict[str, Any] = queue.get() if not queue.empty() else {"converged": False}
    return result


def bench_maps(args: argparse.Namespace) -> list[tuple[str, Grid]]:
    maps = [(path.name, load_map(path)) for path in sorted(BUNDLED_MAPS.glob("*.txt"))]
    for path in sorted(Path(args.movingai).glob("*.map")):
        grid = load_map(path)
        if max(grid.width, grid.height) <= args.max_side:
            maps.append((path.name, grid))
    for seed in range(args.random):
        grid = random_obstacles(60, 40, 0.1, seed)
        maps.append((f"random-60x40-10%-{seed}", grid))
    return maps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("darp", help="a checkout of alice-st/DARP")
    parser.add_argument("--robots", type=int, nargs="+", default=[2, 3, 4, 8])
    parser.add_argument("--movingai", default=str(MOVINGAI))
    parser.add_argument("--max-side", type=int, default=256)
    parser.add_argument("--random", type=int, default=3, help="random 60x40 maps (10%% obstacles)")
    parser.add_argument("--max-iter", type=int, default=80_000, help="DARP's MaxIter")
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds a DARP run")
    parser.add_argument("--only", nargs="*", help="only the maps with these names")
    args = parser.parse_args()
    if not (Path(args.darp) / "darp.py").is_file():
        sys.exit(f"darp_compare: no darp.py in {args.darp}: give a checkout of alice-st/DARP")
    robot = RobotModel()
    # DARP's kernels are compiled (numba, uncached) here once: the runs' processes,
    # forked from this one, start with them compiled, so its times are its work's.
    run_darp(args.darp, Grid(np.zeros((4, 4), dtype=bool)), [(0, 0), (3, 3)], 100, robot)
    print(f"load average at the start: {os.getloadavg()}")
    header = (
        f"{'map':<24} {'K':>2} {'cells':>6}  {'DARP':>9} {'iter':>6} {'DARP s':>7}"
        f" {'cover':>6} {'DARP mk':>8} {'÷bound':>6}  {'ours mk':>8} {'÷bound':>6} {'ours s':>6}"
        f" {'DARP/ours':>9}"
    )
    print(header)
    for name, grid in bench_maps(args):
        if args.only and name not in args.only:
            continue
        first = grid.effective_start
        assert first is not None
        cells = int(reachable(grid, first).sum())
        for count in args.robots:
            if count > cells:
                continue
            starts = choose_starts(grid, first, count)
            began = time.perf_counter()
            ours = plan_fleet(grid, starts, "drive", robot=robot)
            ours_seconds = time.perf_counter() - began
            bound = ours.lower_bound_seconds
            darp = darp_with_timeout(args.darp, grid, starts, args.max_iter, robot, args.timeout)
            said = "yes" if darp["converged"] else darp.get("error", "no")[:9]
            line = (
                f"{name[:24]:<24} {count:>2} {cells:>6}  {said:>9} {darp.get('iterations', 0):>6}"
                f" {darp.get('seconds', math.nan):>7.1f}"
            )
            if darp["converged"]:
                makespan = darp["makespan"]
                line += f" {darp['coverage']:>6.1%} {makespan:>8.1f} {makespan / bound:>6.2f}"
            else:
                line += f" {'-':>6} {'-':>8} {'-':>6}"
            line += (
                f"  {ours.makespan_seconds:>8.1f} {ours.makespan_seconds / bound:>6.2f}"
                f" {ours_seconds:>6.2f}"
            )
            if darp["converged"]:
                line += f" {darp['makespan'] / ours.makespan_seconds:>9.2f}"
            print(line, flush=True)
    print(f"load average at the end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
