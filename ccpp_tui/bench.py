"""Benchmark maps and measurements behind ``ccpp-tui bench``.

The paper (Gajjar et al. 2017, Table II) times its MATLAB planner on an Intel
i5-5200 at four sizes: 5x5 with 1 obstacle cell, 10x10 with 2, 50x50 with 10
and 100x100 with 20.  Those rows use the bundled ``maps/table2-*.txt`` files
(single random obstacle cells, seed 2017, start (0, 0)).  The rows beyond the
paper are generated here, reproducibly from a seed:

* ``scattered-300x300``: single obstacle cells at Table II's density (0.2%);
* ``sparse-1000x1000``: rectangles with sides of 1 to 8 cells covering about
  0.2% of the map;
* ``small-obstacles-1000x1000``: 1x1 to 2x2 blocks on about 5% of the map,
  which trap the greedy walk again and again and so force many backtracks;
* ``cluttered-100x100`` to ``cluttered-2000x2000``: each cell an obstacle
  with probability 10%, where the walk backtracks every 25 cells or so, some
  of the way across covered ground, so the searches weigh most.

Timings are medians of repeated end-to-end runs (C-cost initialisation, the
walk, and the finished :class:`~ccpp_tui.planner.Plan` with its metrics;
the plan's ``path`` and ``kinds`` lists are built when first read, which is
timed apart as ``path_lists_seconds``).
Peak memory is the process's peak resident set size over a map's runs:
Linux's ``VmHWM``, reset before each map through ``/proc/self/clear_refs``,
so each row has its own peak at no cost to the timings (tracemalloc slowed
planning thirty-fold, since it traces every int the walk allocates).  It
includes the interpreter, numpy and Rich, about 43 MB; elsewhere it falls
back to ``ru_maxrss``, the peak since the process started.
"""

from __future__ import annotations

import contextlib
import gc
import os
import platform
import resource
import statistics
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ccpp_tui.grid import Grid
from ccpp_tui.maps import MapError, load_map
from ccpp_tui.planner.reference import reference_plan
from ccpp_tui.planner.registry import DEFAULT_PLANNER, Planner, create

if TYPE_CHECKING:
    from ccpp_tui.occupancy import ImportSettings

#: The paper's Table II: (side, obstacle cells, MATLAB seconds on an i5-5200).
TABLE_II = ((5, 1, 0.009), (10, 2, 0.155), (50, 10, 0.191), (100, 20, 0.732))

#: Seed of the bundled Table II maps, and the default for generated maps.
DEFAULT_SEED = 2017

#: Where the bundled maps are in a source checkout.
BUNDLED_MAPS = Path(__file__).resolve().parent.parent / "maps"

#: The map file suffixes ``--maps DIR`` picks up.
MAP_SUFFIXES = (".txt", ".map", ".yaml", ".yml", ".png", ".pgm", ".bmp")


@dataclass(frozen=True)
class BenchMap:
    """A map to benchmark and where it came from."""

    name: str
    grid: Grid
    source: str
    paper_seconds: float | None = None


# -- generated maps --------------------------------------------------------


def scattered_cells(width: int, height: int, count: int, seed: int) -> Grid:
    """``count`` single obstacle cells at distinct random places, never the start (0, 0)."""
    rng = np.random.default_rng(seed)
    blocked = np.zeros(width * height, dtype=bool)
    blocked[1 + rng.choice(width * height - 1, size=count, replace=False)] = True
    return Grid(blocked.reshape(height, width), start=(0, 0))


def sparse_rectangles(
    width: int, height: int, fraction: float, seed: int, max_side: int = 8
) -> Grid:
    """Random rectangles (sides 1 to ``max_side``) until ``fraction`` of the cells are blocked.

    Rectangles that would cover the start (0, 0) are skipped.
    """
    rng = np.random.default_rng(seed)
    blocked = np.zeros((height, width), dtype=bool)
    wanted = round(fraction * width * height)
    count = 0
    while count < wanted:
        w, h = rng.integers(1, max_side + 1, size=2).tolist()
        x = int(rng.integers(0, max(1, width - w + 1)))
        y = int(rng.integers(0, max(1, height - h + 1)))
        if x == 0 and y == 0:
            continue
        block = blocked[y : y + h, x : x + w]
        count += block.size - int(np.count_nonzero(block))
        block[...] = True
    return Grid(blocked, start=(0, 0))


def small_obstacles(width: int, height: int, fraction: float, seed: int) -> Grid:
    """Many 1x1, 1x2, 2x1 and 2x2 blocks, about ``fraction`` of the cells in all.

    The 2x2 corner at the start (0, 0) is kept free.  Blocks may touch and
    wall in a few cells, which the planner reports as unreachable.
    """
    rng = np.random.default_rng(seed)
    blocks = round(fraction * width * height / 2.25)  # a block is 2.25 cells on average
    xs = rng.integers(0, max(1, width - 1), size=blocks)
    ys = rng.integers(0, max(1, height - 1), size=blocks)
    ws = rng.integers(1, 3, size=blocks)
    hs = rng.integers(1, 3, size=blocks)
    blocked = np.zeros((height, width), dtype=bool)
    for dx in (0, 1):
        for dy in (0, 1):
            pick = (dx < ws) & (dy < hs)
            blocked[np.minimum(ys[pick] + dy, height - 1), np.minimum(xs[pick] + dx, width - 1)] = (
                True
            )
    blocked[:2, :2] = False
    return Grid(blocked, start=(0, 0))


def random_obstacles(width: int, height: int, fraction: float, seed: int) -> Grid:
    """Each cell an obstacle with probability ``fraction``, the start (0, 0) always free.

    Cluttered ground: the greedy walk leaves single cells behind everywhere,
    so the planner backtracks about once every 25 cells, often far.
    """
    blocked = np.random.default_rng(seed).random((height, width)) < fraction
    blocked[0, 0] = False
    return Grid(blocked, start=(0, 0))


def _described(grid: Grid, text: str) -> Grid:
    grid.comments = [f" {text}"]
    return grid


def table2_maps(seed: int = DEFAULT_SEED) -> list[BenchMap]:
    """The paper's four sizes: the bundled files, or generated alike when they are absent."""
    rows = []
    for side, obstacles, matlab in TABLE_II:
        name = f"table2-{side}x{side}"
        path = BUNDLED_MAPS / f"{name}.txt"
        if path.is_file():
            grid, source = load_map(path), f"maps/{path.name}"
        else:
            source = f"generated: {obstacles} obstacle cells, seed {seed}"
            grid = _described(
                scattered_cells(side, side, obstacles, seed),
                f"Table II of Gajjar et al.: {side}x{side}, {source}, start (0,0).",
            )
        rows.append(BenchMap(name, grid, source, matlab))
    return rows


def standard_suite(seed: int = DEFAULT_SEED, quick: bool = False) -> list[BenchMap]:
    """Table II, then the larger generated maps (``quick``: only up to 300x300)."""
    suite = table2_maps(seed)
    recipes: list[tuple[str, str, Callable[[], Grid]]] = [
        (
            "scattered-300x300",
            "180 single obstacle cells (0.2%, Table II's density)",
            lambda: scattered_cells(300, 300, 180, seed),
        ),
        cluttered_recipe(100, seed),
    ]
    if not quick:
        recipes += [
            (
                "sparse-1000x1000",
                "rectangles with sides 1-8 on 0.2% of the cells",
                lambda: sparse_rectangles(1000, 1000, 0.002, seed),
            ),
            (
                "small-obstacles-1000x1000",
                "1x1 to 2x2 blocks on 5% of the cells",
                lambda: small_obstacles(1000, 1000, 0.05, seed),
            ),
            cluttered_recipe(1000, seed),
            cluttered_recipe(2000, seed),
        ]
    for name, what, build in recipes:
        source = f"generated: {what}, seed {seed}"
        text = f"ccpp-tui bench map {name}: {what}, seed {seed}, start (0,0)."
        suite.append(BenchMap(name, _described(build(), text), source))
    return suite


def cluttered_recipe(side: int, seed: int) -> tuple[str, str, Callable[[], Grid]]:
    """The name, description and builder of a ``cluttered-SIDExSIDE`` map."""
    return (
        f"cluttered-{side}x{side}",
        "each cell an obstacle with probability 10%",
        lambda: random_obstacles(side, side, 0.1, seed),
    )


def scaling_suite(seed: int = DEFAULT_SEED, quick: bool = False) -> list[BenchMap]:
    """The small-obstacles recipe at growing sizes, to show search work stays linear."""
    sides = (50, 100, 200) if quick else (250, 500, 1000)
    return [
        BenchMap(
            f"small-obstacles-{side}x{side}",
            small_obstacles(side, side, 0.05, seed),
            f"generated: 1x1 to 2x2 blocks on 5% of the cells, seed {seed}",
        )
        for side in sides
    ]


def folder_maps(
    folder: Path, settings: ImportSettings | None = None
) -> tuple[list[BenchMap], list[MapError]]:
    """Every map file in ``folder``, by name, and the load errors of the rest.

    Text, ``.map``, ROS map YAML and image files count; an image that a YAML
    in the folder names is read through that YAML only.  ``settings`` say how
    occupancy maps become cells.
    """
    from ccpp_tui.occupancy import YAML_SUFFIXES, read_map_yaml

    if not folder.is_dir():
        found = "a file" if folder.exists() else "no such folder"
        raise MapError(str(folder), found, "a folder of map files")
    paths = [
        path
        for path in sorted(folder.iterdir())
        if path.suffix.lower() in MAP_SUFFIXES and path.is_file()
    ]
    named = set()
    for path in paths:
        if path.suffix.lower() in YAML_SUFFIXES:
            with contextlib.suppress(MapError):
                named.add(read_map_yaml(path).image.resolve())
    maps, errors = [], []
    for path in paths:
        if path.resolve() in named:
            continue
        try:
            maps.append(BenchMap(path.stem, load_map(path, settings), str(path)))
        except MapError as error:
            errors.append(error)
    return maps, errors


def save_suite(maps: Iterable[BenchMap], folder: Path) -> list[Path]:
    """Write the maps as text files into ``folder`` (created if needed)."""
    from ccpp_tui.maps import save_map

    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for bench_map in maps:
        path = folder / f"{bench_map.name}.txt"
        save_map(bench_map.grid, path)
        written.append(path)
    return written


# -- measuring -------------------------------------------------------------


@dataclass(frozen=True)
class Timing:
    """Median, minimum and maximum of repeated runs, in seconds."""

    median: float
    min: float
    max: float
    runs: int

    @classmethod
    def of(cls, seconds: list[float]) -> Timing:
        return cls(statistics.median(seconds), min(seconds), max(seconds), len(seconds))


def timed(function: Callable[..., Any], *args: Any) -> tuple[float, Any]:
    """Seconds one call of ``function`` takes, and its result (see :func:`timed_cpu`)."""
    seconds, _, result = timed_cpu(function, *args)
    return seconds, result


def timed_cpu(function: Callable[..., Any], *args: Any) -> tuple[float, float, Any]:
    """Wall-clock and CPU seconds one call of ``function`` takes, and its result.

    The CPU time is the process's (``time.process_time``), which other work
    on a shared machine disturbs far less than the wall clock.  The garbage
    collector runs before, not during, the call, so that one run does not
    pay for the garbage of the previous one.
    """
    gc.collect()
    cpu_began = time.process_time()
    began = time.perf_counter()
    result = function(*args)
    return time.perf_counter() - began, time.process_time() - cpu_began, result


_STATUS = Path("/proc/self/status")
_CLEAR_REFS = Path("/proc/self/clear_refs")


def reset_peak_memory() -> bool:
    """Restart the peak-RSS count (Linux); False where it cannot be reset."""
    try:
        _CLEAR_REFS.write_text("5")
    except OSError:
        return False
    return True


def peak_memory_bytes() -> int:
    """Peak resident set size since :func:`reset_peak_memory` (or since the start)."""
    try:
        for line in _STATUS.read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak if sys.platform == "darwin" else peak * 1024  # macOS counts bytes, Linux KiB


@dataclass(frozen=True)
class MapResult:
    """One row of the Table II-shaped table."""

    name: str
    source: str
    width: int
    height: int
    obstacles: int
    reachable: int
    moves: int
    backtracks: int
    searched: int
    seconds: Timing
    #: the process's CPU time over the same runs
    cpu_seconds: Timing
    search_seconds: float
    #: reading ``plan.path`` and ``plan.kinds`` the first time (Python lists, built then)
    path_lists_seconds: float
    peak_rss_bytes: int
    paper_seconds: float | None

    @property
    def us_per_cell(self) -> float:
        """Median microseconds per covered cell."""
        return self.seconds.median / max(1, self.reachable) * 1e6

    @property
    def cpu_us_per_cell(self) -> float:
        """Median CPU microseconds per covered cell."""
        return self.cpu_seconds.median / max(1, self.reachable) * 1e6

    @property
    def speedup(self) -> float | None:
        """The paper's MATLAB time over ours (different hardware: indicative only)."""
        if self.paper_seconds is None:
            return None
        return self.paper_seconds / self.seconds.median

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["us_per_cell"] = self.us_per_cell
        data["cpu_us_per_cell"] = self.cpu_us_per_cell
        data["speedup"] = self.speedup
        return data


def _plan(grid: Grid, name: str = DEFAULT_PLANNER) -> Planner:
    planner = create(name, grid)
    planner.run()
    return planner


def measure_map(bench_map: BenchMap, runs: int, planner_name: str = DEFAULT_PLANNER) -> MapResult:
    """Plan ``bench_map`` end to end ``runs`` times; the peak memory is over those runs.

    One untimed run goes first, so that first-use costs (numpy's first
    calls, the allocator growing its pools) stay out of the timings.
    """
    grid = bench_map.grid
    _plan(grid, planner_name)
    reset_peak_memory()
    seconds = []
    cpu_seconds = []
    search_seconds = []
    planner = None
    for _ in range(runs):
        # Free the previous run first, so that the peak is one run's.
        planner = None
        elapsed, cpu, planner = timed_cpu(_plan, grid, planner_name)
        seconds.append(elapsed)
        cpu_seconds.append(cpu)
        search_seconds.append(planner.search_seconds)
    assert planner is not None  # runs >= 1
    stats = planner.stats()
    peak = peak_memory_bytes()
    plan = planner.plan()
    path_lists_seconds, _ = timed(lambda: (plan.path, plan.kinds))
    return MapResult(
        name=bench_map.name,
        source=bench_map.source,
        width=grid.width,
        height=grid.height,
        obstacles=int(np.count_nonzero(grid.blocked)),
        reachable=stats.reachable,
        moves=stats.moves,
        backtracks=stats.backtracks,
        searched=planner.searched,
        seconds=Timing.of(seconds),
        cpu_seconds=Timing.of(cpu_seconds),
        search_seconds=statistics.median(search_seconds),
        path_lists_seconds=path_lists_seconds,
        peak_rss_bytes=peak,
        paper_seconds=bench_map.paper_seconds,
    )


@dataclass(frozen=True)
class ReferenceResult:
    """The fast planner against the straightforward loop on one map, same run."""

    name: str
    moves: int
    same_path: bool
    fast: Timing
    reference: Timing

    @property
    def ratio(self) -> float:
        return self.reference.median / self.fast.median

    def to_dict(self) -> dict[str, Any]:
        return {**asdict(self), "ratio": self.ratio}


def measure_reference(bench_map: BenchMap, runs: int) -> ReferenceResult:
    """Time both planners, alternating runs so that machine noise hits both alike."""
    grid = bench_map.grid
    _plan(grid)
    reference_plan(grid)
    fast, reference = [], []
    planner = oracle = None
    for _ in range(runs):
        planner = oracle = None  # free the previous run's before this one
        elapsed, planner = timed(_plan, grid)
        fast.append(elapsed)
        elapsed, oracle = timed(reference_plan, grid)
        reference.append(elapsed)
    assert planner is not None and oracle is not None  # runs >= 1
    plan = planner.plan()
    return ReferenceResult(
        name=bench_map.name,
        moves=plan.stats.moves,
        same_path=plan.path == oracle.path and plan.kinds == oracle.kinds,
        fast=Timing.of(fast),
        reference=Timing.of(reference),
    )


@dataclass(frozen=True)
class SteppingResult:
    """Stepping one move at a time (as the UI does) against the batch run."""

    name: str
    moves: int
    batch: Timing
    stepping: Timing
    stepping_back: Timing

    @property
    def batch_us_per_move(self) -> float:
        return self.batch.median / self.moves * 1e6

    @property
    def step_us_per_move(self) -> float:
        return self.stepping.median / self.moves * 1e6

    @property
    def step_back_us(self) -> float:
        return self.stepping_back.median / self.moves * 1e6

    @property
    def ratio(self) -> float:
        """Cost of a move by ``step()`` over its cost in ``run()``."""
        return self.stepping.median / self.batch.median

    def to_dict(self) -> dict[str, Any]:
        return {
            **asdict(self),
            "batch_us_per_move": self.batch_us_per_move,
            "step_us_per_move": self.step_us_per_move,
            "step_back_us": self.step_back_us,
            "ratio": self.ratio,
        }


def measure_stepping(
    bench_map: BenchMap, runs: int, planner_name: str = DEFAULT_PLANNER
) -> SteppingResult:
    """``run()`` against a ``step()`` loop to the end, then ``step_back()`` to move 0.

    The planner is built outside the timed part in all three, so the
    figures compare moving only.
    """
    grid = bench_map.grid
    _step_to_end(create(planner_name, grid))
    batch, stepping, stepping_back = [], [], []
    for _ in range(runs):
        planner = create(planner_name, grid)
        elapsed, _ = timed(planner.run)
        batch.append(elapsed)
        planner = create(planner_name, grid)
        elapsed, _ = timed(_step_to_end, planner)
        stepping.append(elapsed)
        moves = planner.steps
        elapsed, _ = timed(_step_back_to_start, planner)
        stepping_back.append(elapsed)
    return SteppingResult(
        bench_map.name, moves, Timing.of(batch), Timing.of(stepping), Timing.of(stepping_back)
    )


def _step_to_end(planner: Planner) -> None:
    step = planner.step
    while step() is not None:
        pass


def _step_back_to_start(planner: Planner) -> None:
    step_back = planner.step_back
    while step_back() is not None:
        pass


@dataclass
class BenchReport:
    """Everything one ``ccpp-tui bench`` run measured."""

    runs: int
    seed: int
    quick: bool
    maps: list[MapResult]
    reference: list[ReferenceResult] = field(default_factory=list)
    stepping: list[SteppingResult] = field(default_factory=list)
    scaling: list[MapResult] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    machine: dict[str, Any] = field(default_factory=lambda: machine_info())

    def to_dict(self) -> dict[str, Any]:
        return {
            "runs": self.runs,
            "seed": self.seed,
            "quick": self.quick,
            "machine": self.machine,
            "memory": "process peak RSS over each map's runs (VmHWM, reset per map)",
            "maps": [row.to_dict() for row in self.maps],
            "reference": [row.to_dict() for row in self.reference],
            "stepping": [row.to_dict() for row in self.stepping],
            "search_scaling": [
                {
                    "name": row.name,
                    "reachable": row.reachable,
                    "backtracks": row.backtracks,
                    "searched": row.searched,
                    "search_seconds": row.search_seconds,
                    "ns_per_searched_cell": ns_per_searched_cell(row),
                }
                for row in self.scaling
            ],
            "skipped": self.skipped,
        }


def machine_info() -> dict[str, Any]:
    """What the numbers were measured on, including how busy the machine was."""
    cpu = platform.processor()
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    try:
        load = round(os.getloadavg()[0], 2)
    except OSError:
        load = None
    return {
        "cpu": cpu or "unknown",
        "cores": os.cpu_count(),
        "load_average": load,
        "python": platform.python_version(),
        "numpy": np.__version__,
    }


def ns_per_searched_cell(row: MapResult) -> float:
    return row.search_seconds / max(1, row.searched) * 1e9


def run_bench(
    maps: list[BenchMap],
    runs: int,
    seed: int,
    quick: bool,
    *,
    extras: bool = True,
    progress: Callable[[str], None] = lambda _: None,
    planner: str = DEFAULT_PLANNER,
) -> BenchReport:
    """Measure ``maps``; with ``extras`` also the reference ratio, stepping and search scaling.

    The extras use the maps of :func:`standard_suite` by name: the reference
    loop runs on ``table2-100x100`` (and ``scattered-300x300`` unless
    ``quick``), stepping on ``table2-100x100`` and (unless ``quick``)
    ``sparse-1000x1000``.
    """
    report = BenchReport(runs, seed, quick, [])
    for bench_map in maps:
        progress(f"planning {bench_map.name} ({runs} runs)")
        report.maps.append(measure_map(bench_map, runs, planner))
    if not extras:
        return report
    by_name = {bench_map.name: bench_map for bench_map in maps}
    # The reference loop plans as the paper does: only the paper's planner can match it.
    references = ("table2-100x100",) if quick else ("table2-100x100", "scattered-300x300")
    for name in references if planner == DEFAULT_PLANNER else ():
        progress(f"reference loop on {name}")
        report.reference.append(measure_reference(by_name[name], runs))
    stepped = [by_name["table2-100x100"]]
    if not quick:
        stepped.append(by_name["sparse-1000x1000"])
    for bench_map in stepped:
        progress(f"stepping through {bench_map.name}")
        report.stepping.append(measure_stepping(bench_map, runs, planner))
    measured = {row.name: row for row in report.maps}
    for bench_map in scaling_suite(seed, quick):
        if bench_map.name in measured:  # the same recipe, seed and size: measured already
            report.scaling.append(measured[bench_map.name])
            continue
        progress(f"search scaling on {bench_map.name}")
        report.scaling.append(measure_map(bench_map, runs, planner))
    return report
