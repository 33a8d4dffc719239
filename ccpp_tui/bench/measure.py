"""Measurements behind ``ccpp-tui bench``: timings, peak memory, and one report of a suite.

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

The planners' compiled kernels are timed apart (:func:`measure_compile`): a
first compile of all of them into an empty cache, and loading them from that
cache, each in a new process as a first and a later run of the CLI would.
"""

from __future__ import annotations

import contextlib
import gc
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ccpp_tui.bench.suite import BenchMap, scaling_suite
from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner.base import Planner
from ccpp_tui.planner.reference import reference_plan
from ccpp_tui.planner.registry import DEFAULT_PLANNER, create

if TYPE_CHECKING:
    pass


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
    planner = None
    for _ in range(runs):
        # Free the previous run first, so that the peak is one run's.
        planner = None
        elapsed, cpu, planner = timed_cpu(_plan, grid, planner_name)
        seconds.append(elapsed)
        cpu_seconds.append(cpu)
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


@dataclass(frozen=True)
class CompileTimes:
    """What making the planners' compiled kernels ready takes, each in a new process."""

    #: an empty cache: every kernel compiled (the first run on a machine)
    cold_seconds: float
    #: the same cache again: every kernel loaded (every later run)
    warm_seconds: float
    #: the CPU time (user and system) of each, which a busy machine inflates less
    cold_cpu_seconds: float
    warm_cpu_seconds: float


#: what the processes of measure_compile() run: every module with kernels imported first
_COMPILE_ALL = (
    "import ccpp_tui.planner, ccpp_tui.export.plan_csv, ccpp_tui.ui.drawing.trail; "
    "from ccpp_tui.planner.kernels import compile_all; compile_all()"
)


def measure_compile() -> CompileTimes:
    """Time compiling every kernel into a fresh cache, then loading them from it.

    Both include starting Python and importing the planners, as a CLI run does.
    """
    with tempfile.TemporaryDirectory(prefix="ccpp-tui-kernels-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        command = [sys.executable, "-c", _COMPILE_ALL]
        cold_cpu = _children_cpu_seconds()
        cold, _ = timed(lambda: subprocess.run(command, env=env, check=True))
        warm_cpu = _children_cpu_seconds()
        warm, _ = timed(lambda: subprocess.run(command, env=env, check=True))
        done_cpu = _children_cpu_seconds()
    return CompileTimes(cold, warm, warm_cpu - cold_cpu, done_cpu - warm_cpu)


def _children_cpu_seconds() -> float:
    """User and system time of the finished child processes so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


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
    compile: CompileTimes | None = None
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
                }
                for row in self.scaling
            ],
            "skipped": self.skipped,
            "compile": None if self.compile is None else asdict(self.compile),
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


def run_bench(
    maps: list[BenchMap],
    runs: int,
    seed: int,
    quick: bool,
    *,
    extras: bool = True,
    progress: Callable[[str], None] = lambda _: None,
    planner: str = DEFAULT_PLANNER,
    measured: Callable[[MapResult], None] = lambda _: None,
) -> BenchReport:
    """Measure ``maps``; with ``extras`` also the reference ratio, stepping and search scaling.

    With ``extras`` and unless ``quick``, the kernels' compile and load times come first.

    The extras use the maps of :func:`standard_suite` by name: the reference
    loop runs on ``table2-100x100`` (and ``scattered-300x300`` unless
    ``quick``), stepping on ``table2-100x100`` and (unless ``quick``)
    ``sparse-1000x1000``.  ``measured(row)`` gets each map's row as soon as
    it is measured (a full run takes minutes).
    """
    report = BenchReport(runs, seed, quick, [])
    if extras and not quick:
        progress("compiling the planner kernels into an empty cache")
        report.compile = measure_compile()
    for bench_map in maps:
        progress(f"planning {bench_map.name} ({runs} runs)")
        report.maps.append(measure_map(bench_map, runs, planner))
        measured(report.maps[-1])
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
    done = {row.name: row for row in report.maps}
    for bench_map in scaling_suite(seed, quick):
        if bench_map.name in done:  # the same recipe, seed and size: measured already
            report.scaling.append(done[bench_map.name])
            continue
        progress(f"search scaling on {bench_map.name}")
        report.scaling.append(measure_map(bench_map, runs, planner))
        measured(report.scaling[-1])
    return report
