"""``ccpp-tui bench``: planning times in the shape of the paper's Table II, and beyond."""

from __future__ import annotations

import argparse
import json
import stat
import sys
from collections.abc import Callable
from pathlib import Path

from rich.console import Console
from rich.table import Table

from ccpp_tui.bench.fleets import ROBOT_COUNTS, FleetTargets, measure_big_map, measure_fleets
from ccpp_tui.bench.measure import (
    BenchReport,
    CompileTimes,
    MapResult,
    run_bench,
)
from ccpp_tui.bench.planners import SUBJECT, PlannerTargets, measure_planner_targets
from ccpp_tui.bench.suite import DEFAULT_SEED, folder_maps, save_suite, standard_suite
from ccpp_tui.commands.options import (
    SEED,
    add_import_arguments,
    add_planner_argument,
    bounded_number,
    compile_kernels,
    import_settings_from,
)
from ccpp_tui.commands.tables import Column, fitted_table, table_console
from ccpp_tui.errors import InputError
from ccpp_tui.files import mode_of, writing
from ccpp_tui.fleet import FLEET_PLANNER, MAX_ROBOTS
from ccpp_tui.planner.registry import DEFAULT_PLANNER

#: runs per measurement, by default and with --quick
DEFAULT_RUNS = 5
QUICK_RUNS = 3


#: ``--runs``: enough for a stable median, few enough to finish.
RUNS = bounded_number(int, 1, 1000)


def say_skipped(errors: Console, failure: object) -> None:
    """One line for a map left out, never broken at the terminal's width."""
    errors.print(f"ccpp-tui: skipping {failure}", markup=False, highlight=False, soft_wrap=True)


def folder_name(text: str) -> Path:
    """A ``DIR`` option's folder; an empty name (``Path("")`` is ``.``) is refused."""
    if not text:
        raise argparse.ArgumentTypeError("expected a folder name (. for this one), got ''")
    return Path(text)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.description = (
        "Time the planner on the paper's Table II sizes (5x5 to 100x100, against its "
        "MATLAB times), on generated maps up to 2000x2000, or on every map in a folder. "
        "Also compares it with a straightforward per-cell loop, times stepping against "
        "the batch run, and shows that backtracking search work grows linearly."
    )
    source = parser.add_mutually_exclusive_group()
    source.add_argument(
        "--maps",
        type=folder_name,
        metavar="DIR",
        help="benchmark every map in DIR (.txt, .map, ROS map .yaml, images with --resolution)"
        " instead of the generated suite",
    )
    source.add_argument(
        "--planners",
        type=folder_name,
        nargs="+",
        metavar="DIR",
        help="instead: compare every planner on every map in each DIR and check the drive "
        "planner's targets (drive time, coverage, planning time against ccost)",
    )
    source.add_argument(
        "--fleet",
        type=folder_name,
        nargs="+",
        metavar="DIR",
        help="instead: plan fleets of --fleet-robots robots on every map in each DIR, print"
        " the fleet efficiency (makespan x K over one drive robot's time) and the makespan over"
        " the lower bound, and time 8 robots on a 1000x1000 map (not with --quick)",
    )
    source.add_argument(
        "--save",
        type=folder_name,
        metavar="DIR",
        help="also write the benchmark maps as text files into DIR (created if needed)",
    )
    parser.add_argument(
        "--runs",
        type=RUNS,
        metavar="N",
        help=f"timed runs per map, 1 to 1000; the median is reported (default {DEFAULT_RUNS}, "
        f"{QUICK_RUNS} with --quick)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="a short run: maps up to 300x300 only",
    )
    parser.add_argument(
        "--seed",
        type=SEED,
        default=DEFAULT_SEED,
        help="seed of the generated maps, 0 to 4294967295 (default %(default)s)",
    )
    parser.add_argument(
        "--fleet-robots",
        type=robot_counts,
        default=ROBOT_COUNTS,
        metavar="K,K,...",
        help=f"robot counts for --fleet (default {','.join(map(str, ROBOT_COUNTS))})",
    )
    add_planner_argument(parser, fleet=True)
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    add_import_arguments(parser)


def robot_counts(text: str) -> tuple[int, ...]:
    """``--fleet-robots``: robot counts from 1 to the most a fleet has, separated by commas."""
    count = bounded_number(int, 1, MAX_ROBOTS)
    parts = [part.strip() for part in text.split(",")]
    if not all(parts):
        raise argparse.ArgumentTypeError(f"expected counts separated by commas, got {text!r}")
    return tuple(int(count(part)) for part in parts)


def run(args: argparse.Namespace) -> int:
    runs = args.runs or (QUICK_RUNS if args.quick else DEFAULT_RUNS)
    errors = Console(stderr=True)
    if args.planners:
        return run_planner_targets(args.planners, runs, errors, args.json)
    if args.fleet:
        return run_fleet_targets(args, errors)
    skipped: list[str] = []
    if args.maps is not None:
        maps, failures = folder_maps(args.maps, import_settings_from(args))
        for failure in failures:
            say_skipped(errors, failure)
            skipped.append(str(failure))
        if not maps:
            raise InputError(str(args.maps), "no readable map file", "a folder of maps")
    else:
        expected = "a folder to save the maps in"
        if args.save is not None:  # checked before the maps are made, which takes a while
            mode = mode_of(args.save, expected)
            if mode is not None and not stat.S_ISDIR(mode):
                raise InputError(str(args.save), "a file", expected)
        maps = standard_suite(args.seed, args.quick)
        if args.save is not None:
            with writing(args.save, expected):
                written = save_suite(maps, args.save)
            errors.print(f"saved {len(written)} maps in {args.save}", highlight=False)
    compile_kernels()
    console = table_console()
    with errors.status("benchmarking") as status:
        say = row_printer(console, errors, args.json)
        report = run_bench(
            maps,
            runs,
            args.seed,
            args.quick,
            extras=args.maps is None,
            progress=lambda text: status.update(text),
            planner=args.planner or DEFAULT_PLANNER,
            measured=lambda row: say(measured_line(row)),
        )
    report.skipped = skipped
    if args.json:
        json.dump(report.to_dict(), sys.stdout, separators=(",", ":"))
        sys.stdout.write("\n")
    else:
        console.print()
        show(report, console)
    return 0


def row_printer(console: Console, errors: Console, as_json: bool) -> Callable[[str], None]:
    """Where a row goes as soon as it is measured: stdout (flushed), so that ``bench > log``
    fills the log as it runs; through the spinner's console on a terminal (which it would
    garble otherwise); nowhere with ``--json`` (stdout is one JSON object)."""
    if as_json:
        return lambda line: None
    out = errors if console.is_terminal else console
    return lambda line: out.print(line, highlight=False, markup=False)


def _ms(seconds: float) -> str:
    return f"{seconds * 1000:,.1f}" if seconds < 0.1 else f"{seconds * 1000:,.0f}"


def machine_line(machine: dict[str, object]) -> str:
    return (
        f"{machine['cpu']}, {machine['cores']} cores, load average {machine['load_average']} "
        f"at the start; Python {machine['python']}, numpy {machine['numpy']}"
    )


def compile_lines(times: CompileTimes) -> list[str]:
    """The first compile of every kernel and the later loads, a line each."""
    return [
        f"Planner kernels, first compile (an empty cache): {times.cold_seconds:.1f} s, "
        f"{times.cold_cpu_seconds:.1f} s of CPU (a new process)",
        f"Planner kernels, loaded from the cache: {times.warm_seconds:.1f} s, "
        f"{times.warm_cpu_seconds:.1f} s of CPU (a new process)",
    ]


def show(report: BenchReport, console: Console) -> None:
    """Print the report as Rich tables no wider than the console."""
    console.print(machine_line(report.machine), highlight=False)
    if report.compile is not None:
        for line in compile_lines(report.compile):
            console.print(line, highlight=False)
    console.print(maps_table(report, console.width))
    console.print(search_table(report, console.width))
    if report.reference:
        columns = (
            Column("map", justify="left"),
            Column("moves", keep=1),
            Column("same path"),
            Column("fast ms"),
            Column("loop ms"),
            Column("faster"),
        )
        rows = [
            (
                row.name,
                f"{row.moves:,}",
                "yes" if row.same_path else "[red]NO[/]",
                _ms(row.fast.median),
                _ms(row.reference.median),
                f"{row.ratio:.1f}x",
            )
            for row in report.reference
        ]
        title = "Against a straightforward per-cell Python loop, same run"
        console.print(fitted_table(title, columns, rows, console.width))
    if report.stepping:
        columns = (
            Column("map", justify="left"),
            Column("moves", keep=2),
            Column("run() µs/move"),
            Column("step() µs/move"),
            Column("ratio"),
            Column("step_back() µs", keep=1),
        )
        rows = [
            (
                stepping.name,
                f"{stepping.moves:,}",
                f"{stepping.batch_us_per_move:.2f}",
                f"{stepping.step_us_per_move:.2f}",
                f"{stepping.ratio:.2f}x",
                f"{stepping.step_back_us:.2f}",
            )
            for stepping in report.stepping
        ]
        title = "Stepping one move at a time (as the UI does) against run()"
        console.print(fitted_table(title, columns, rows, console.width))


#: the Table II columns; on a narrow terminal the least telling go first
MAP_COLUMNS = (
    Column("map", justify="left"),
    Column("size", keep=9),
    Column("obstacles", keep=3),
    Column("reachable", keep=5),
    Column("moves", keep=7),
    Column("median ms"),
    Column("min-max ms", keep=2),
    Column("µs/cell", keep=8),
    Column("CPU µs/cell", keep=1),
    Column("peak MB", keep=4),
    Column("paper s", keep=6),
    Column("speed-up", keep=6),
)


def map_row(row: MapResult) -> tuple[str, ...]:
    """One map's cells of the Table II table (also printed alone, as soon as it is measured)."""
    return (
        row.name,
        f"{row.width}x{row.height}",
        f"{row.obstacles:,}",
        f"{row.reachable:,}",
        f"{row.moves:,}",
        _ms(row.seconds.median),
        f"{_ms(row.seconds.min)}-{_ms(row.seconds.max)}",
        f"{row.us_per_cell:.2f}",
        f"{row.cpu_us_per_cell:.2f}",
        f"{row.peak_rss_bytes / 1e6:,.0f}",
        "" if row.paper_seconds is None else f"{row.paper_seconds:.3f}",
        "" if row.speedup is None else f"{row.speedup:,.0f}x",
    )


def measured_line(row: MapResult) -> str:
    """One line for a map as soon as it is measured: a long run shows its rows as they come."""
    return (
        f"measured {row.name} ({row.width}x{row.height}): {row.moves:,} moves,"
        f" median {_ms(row.seconds.median)} ms, {row.us_per_cell:.2f} µs/cell"
    )


def maps_table(report: BenchReport, width: int) -> Table:
    """The shape of the paper's Table II, with its MATLAB times where it has them."""
    return fitted_table(
        f"Planning time end to end, median of {report.runs} run{'s' if report.runs > 1 else ''}; "
        "paper = MATLAB on an "
        "Intel i5-5200 (other hardware: the speed-up is indicative)",
        MAP_COLUMNS,
        [map_row(row) for row in report.maps],
        width,
        caption="µs/cell = median over covered cells (CPU: the process's CPU time, which a busy "
        "machine disturbs less); peak = process peak RSS over the runs",
    )


def search_table(report: BenchReport, width: int) -> Table:
    """Backtracking work per map; the scaling rows show it stays linear as maps grow."""
    columns = (
        Column("map", justify="left"),
        Column("size", keep=2),
        Column("backtracks", keep=1),
        Column("cells searched"),
        Column("searched per cell"),
    )
    rows = [
        (
            row.name,
            f"{row.width}x{row.height}",
            f"{row.backtracks:,}",
            f"{row.searched:,}",
            f"{row.searched / max(1, row.reachable):.2f}",
        )
        for row in report.maps + report.scaling
    ]
    title = "Backtracking: breadth-first search work (cells expanded)"
    return fitted_table(title, columns, rows, width)


def run_planner_targets(folders: list[Path], runs: int, errors: Console, as_json: bool) -> int:
    """``bench --planners DIR...``: every planner on every map, and the drive planner's targets."""
    maps = []
    for folder in folders:
        found, failures = folder_maps(folder)
        for failure in failures:
            say_skipped(errors, failure)
        if not found:
            raise InputError(str(folder), "no readable .txt or .map file", "a folder of maps")
        maps += found
    compile_kernels()
    console = table_console()
    with errors.status("comparing planners") as status:
        say = row_printer(console, errors, as_json)
        targets = measure_planner_targets(
            maps,
            runs,
            progress=lambda text: status.update(text),
            measured=lambda row: say(
                f"measured {row.map}: {SUBJECT} drive time {row.drive_ratio:.3f}x"
                f" the best other ({row.best_peer})"
            ),
        )
    if as_json:
        json.dump(targets.to_dict(), sys.stdout, separators=(",", ":"))
        sys.stdout.write("\n")
    else:
        console.print()
        show_planner_targets(targets, console)
    return 0


def show_planner_targets(targets: PlannerTargets, console: Console) -> None:
    console.print(machine_line(targets.machine), highlight=False)
    names = [row.planner for row in targets.maps[0].rows] if targets.maps else []
    columns = (
        Column("map", justify="left"),
        Column("cells", keep=1),
        *(Column(name, keep=2 + (name == SUBJECT)) for name in names),
        Column("best other"),
        Column(f"{SUBJECT} ×"),
        Column("µs/cell", keep=4),
        Column("ccost µs", keep=4),
        Column("time ×", keep=5),
    )
    rows = []
    for row in targets.maps:
        cells = []
        for comparison in row.rows:
            text = f"{comparison.stats.drive_seconds:,.0f}"
            if not comparison.complete:
                text += f" ({comparison.stats.coverage:.0%})"
            if comparison.planner == SUBJECT and "drive_seconds" in comparison.best:
                text = f"[bold green]{text}[/]"
            cells.append(text)
        rows.append(
            (
                row.map,
                f"{row.rows[0].stats.reachable:,}",
                *cells,
                row.best_peer,
                f"{row.drive_ratio:.3f}",
                f"{row.subject_us_per_cell:.2f}",
                f"{row.paper_us_per_cell:.2f}",
                f"{row.time_ratio:.2f}",
            )
        )
    table = fitted_table(
        f"Drive time (s) per planner; {SUBJECT} against the best other complete planner, "
        f"and its planning time per cell against ccost (median of {targets.runs})",
        columns,
        rows,
        console.width,
        caption="a planner that leaves cells uncovered shows its coverage; it is not a peer",
    )
    console.print(table)
    console.print(
        f"geometric mean of {SUBJECT}'s drive time over the best other complete planner: "
        f"{targets.geometric_mean:.3f}; "
        f"time per cell over ccost, median {targets.time_ratio_median:.2f}x",
        highlight=False,
    )
    for target, met in targets.met.items():
        console.print(f"  {'[green]met[/]' if met else '[red]NOT met[/]'}: {target}")


def run_fleet_targets(args: argparse.Namespace, errors: Console) -> int:
    """``bench --fleet DIR...``: fleets on every map, and the fleet targets."""
    maps = []
    for folder in args.fleet:
        found, failures = folder_maps(folder, import_settings_from(args))
        for failure in failures:
            say_skipped(errors, failure)
        if not found:
            raise InputError(str(folder), "no readable map file", "a folder of maps")
        maps += found
    planner = args.planner or FLEET_PLANNER
    with errors.status("planning fleets") as status:
        rows = measure_fleets(
            maps, args.fleet_robots, planner, progress=lambda text: status.update(text)
        )
        big = None
        if not args.quick:
            status.update("8 robots on 1000x1000")
            big = measure_big_map(planner)
    targets = FleetTargets(planner, rows, big)
    if args.json:
        json.dump(targets.to_dict(), sys.stdout, separators=(",", ":"))
        sys.stdout.write("\n")
    else:
        show_fleet_targets(targets, table_console())
    return 0


def show_fleet_targets(targets: FleetTargets, console: Console) -> None:
    machine = targets.machine
    console.print(
        f"{machine['cpu']}, {machine['cores']} cores, load average {machine['load_average']} "
        f"at the start; Python {machine['python']}, numpy {machine['numpy']}",
        highlight=False,
    )
    columns = (
        Column("map", justify="left"),
        Column("cells", keep=1),
        Column("K"),
        Column("one robot s", keep=2),
        Column("makespan s"),
        Column("efficiency"),
        Column("÷ bound"),
        Column("cover", keep=3),
        Column("plan ms", keep=1),
    )
    rows = [
        (
            row.map,
            f"{row.cells:,}",
            str(row.robots),
            f"{row.one_robot_seconds:,.0f}",
            f"{row.makespan_seconds:,.0f}",
            f"{row.efficiency:.3f}",
            f"{row.over_bound:.2f}",
            f"{row.coverage:.1%}",
            f"{row.planning_seconds * 1000:,.0f}",
        )
        for row in targets.rows
    ]
    table = fitted_table(
        f"Fleets planned with {targets.planner}: makespan x K over one drive robot's time"
        " (efficiency) and over the lower bound",
        columns,
        rows,
        console.width,
    )
    console.print(table)
    console.print(
        f"fleet efficiency: geometric mean {targets.geometric_mean:.3f}, worst"
        f" {targets.worst:.3f} over {len(targets.rows)} maps and robot counts",
        highlight=False,
    )
    if targets.big is not None:
        big = targets.big
        console.print(
            f"{big.side}x{big.side}, 10% obstacles: one robot planned in"
            f" {big.one_robot_seconds:.1f} s, {big.robots} robots in {big.fleet_seconds:.1f} s"
            f" ({big.ratio:.2f}x)",
            highlight=False,
        )
    for target, met in targets.met.items():
        console.print(f"  {'[green]met[/]' if met else '[red]NOT met[/]'}: {target}")
