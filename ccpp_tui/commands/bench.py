"""``ccpp-tui bench``: planning times in the shape of the paper's Table II, and beyond."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from rich import box
from rich.console import Console
from rich.table import Table

from ccpp_tui.bench.fleets import ROBOT_COUNTS, FleetTargets, measure_big_map, measure_fleets
from ccpp_tui.bench.measure import BenchReport, ns_per_searched_cell, run_bench
from ccpp_tui.bench.planners import SUBJECT, PlannerTargets, measure_planner_targets
from ccpp_tui.bench.suite import DEFAULT_SEED, folder_maps, save_suite, standard_suite
from ccpp_tui.commands.options import (
    SEED,
    add_import_arguments,
    add_planner_argument,
    bounded_number,
    import_settings_from,
)
from ccpp_tui.errors import InputError
from ccpp_tui.files import writing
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
        maps = standard_suite(args.seed, args.quick)
        if args.save is not None:
            expected = "a folder to save the maps in"
            if args.save.exists() and not args.save.is_dir():
                raise InputError(str(args.save), "a file", expected)
            with writing(args.save, expected):
                written = save_suite(maps, args.save)
            errors.print(f"saved {len(written)} maps in {args.save}", highlight=False)
    with errors.status("benchmarking") as status:
        report = run_bench(
            maps,
            runs,
            args.seed,
            args.quick,
            extras=args.maps is None,
            progress=lambda text: status.update(text),
            planner=args.planner or DEFAULT_PLANNER,
        )
    report.skipped = skipped
    if args.json:
        json.dump(report.to_dict(), sys.stdout, separators=(",", ":"))
        sys.stdout.write("\n")
    else:
        show(report, wide_console())
    return 0


def wide_console() -> Console:
    """A console for the tables: the terminal's width, or 120 columns into a file or pipe."""
    console = Console()
    if not console.is_terminal and "COLUMNS" not in os.environ:
        console = Console(width=120)
    return console


def _ms(seconds: float) -> str:
    return f"{seconds * 1000:,.1f}" if seconds < 0.1 else f"{seconds * 1000:,.0f}"


def _table(title: str, columns: tuple[str, ...], caption: str | None = None) -> Table:
    table = Table(title=title, caption=caption, box=box.SIMPLE_HEAD, collapse_padding=True)
    for column in columns:
        if column == "map":
            table.add_column(column, no_wrap=True)
        else:
            table.add_column(column, justify="right")
    return table


def show(report: BenchReport, console: Console) -> None:
    """Print the report as Rich tables."""
    machine = report.machine
    console.print(
        f"{machine['cpu']}, {machine['cores']} cores, load average {machine['load_average']} "
        f"at the start; Python {machine['python']}, numpy {machine['numpy']}",
        highlight=False,
    )
    console.print(maps_table(report))
    console.print(search_table(report))
    if report.reference:
        table = _table(
            "Against a straightforward per-cell Python loop, same run",
            ("map", "moves", "same path", "fast ms", "loop ms", "faster"),
        )
        for row in report.reference:
            table.add_row(
                row.name,
                f"{row.moves:,}",
                "yes" if row.same_path else "[red]NO[/]",
                _ms(row.fast.median),
                _ms(row.reference.median),
                f"{row.ratio:.1f}x",
            )
        console.print(table)
    if report.stepping:
        table = _table(
            "Stepping one move at a time (as the UI does) against run()",
            ("map", "moves", "run() µs/move", "step() µs/move", "ratio", "step_back() µs"),
        )
        for stepping in report.stepping:
            table.add_row(
                stepping.name,
                f"{stepping.moves:,}",
                f"{stepping.batch_us_per_move:.2f}",
                f"{stepping.step_us_per_move:.2f}",
                f"{stepping.ratio:.2f}x",
                f"{stepping.step_back_us:.2f}",
            )
        console.print(table)


def maps_table(report: BenchReport) -> Table:
    """The shape of the paper's Table II, with its MATLAB times where it has them."""
    table = _table(
        f"Planning time end to end, median of {report.runs} run{'s' if report.runs > 1 else ''}; "
        "paper = MATLAB on an "
        "Intel i5-5200 (other hardware: the speed-up is indicative)",
        (
            "map",
            "size",
            "obstacles",
            "reachable",
            "moves",
            "median ms",
            "min-max ms",
            "µs/cell",
            "CPU µs/cell",
            "peak MB",
            "paper s",
            "speed-up",
        ),
        caption="µs/cell = median over covered cells (CPU: the process's CPU time, which a busy "
        "machine disturbs less); peak = process peak RSS over the runs",
    )
    for row in report.maps:
        table.add_row(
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
    return table


def search_table(report: BenchReport) -> Table:
    """Backtracking work per map; the scaling rows show it stays linear as maps grow."""
    table = _table(
        "Backtracking: breadth-first search work (cells expanded) and its time",
        ("map", "size", "backtracks", "cells searched", "search ms", "ns/cell searched"),
    )
    for row in report.maps + report.scaling:
        table.add_row(
            row.name,
            f"{row.width}x{row.height}",
            f"{row.backtracks:,}",
            f"{row.searched:,}",
            _ms(row.search_seconds),
            f"{ns_per_searched_cell(row):.0f}" if row.searched else "",
        )
    return table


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
    with errors.status("comparing planners") as status:
        targets = measure_planner_targets(maps, runs, progress=lambda text: status.update(text))
    if as_json:
        json.dump(targets.to_dict(), sys.stdout, separators=(",", ":"))
        sys.stdout.write("\n")
    else:
        show_planner_targets(targets, wide_console())
    return 0


def show_planner_targets(targets: PlannerTargets, console: Console) -> None:
    machine = targets.machine
    console.print(
        f"{machine['cpu']}, {machine['cores']} cores, load average {machine['load_average']} "
        f"at the start; Python {machine['python']}, numpy {machine['numpy']}",
        highlight=False,
    )
    names = [row.planner for row in targets.maps[0].rows] if targets.maps else []
    table = _table(
        f"Drive time (s) per planner; {SUBJECT} against the best other complete planner, "
        f"and its planning time per cell against ccost (median of {targets.runs})",
        ("map", "cells", *names, "best other", f"{SUBJECT} ×", "µs/cell", "ccost µs", "time ×"),
        caption="a planner that leaves cells uncovered shows its coverage; it is not a peer",
    )
    for row in targets.maps:
        cells = []
        for comparison in row.rows:
            text = f"{comparison.stats.drive_seconds:,.0f}"
            if not comparison.complete:
                text += f" ({comparison.stats.coverage:.0%})"
            if comparison.planner == SUBJECT and "drive_seconds" in comparison.best:
                text = f"[bold green]{text}[/]"
            cells.append(text)
        table.add_row(
            row.map,
            f"{row.rows[0].stats.reachable:,}",
            *cells,
            row.best_peer,
            f"{row.drive_ratio:.3f}",
            f"{row.subject_us_per_cell:.2f}",
            f"{row.paper_us_per_cell:.2f}",
            f"{row.time_ratio:.2f}",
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
        show_fleet_targets(targets, wide_console())
    return 0


def show_fleet_targets(targets: FleetTargets, console: Console) -> None:
    machine = targets.machine
    console.print(
        f"{machine['cpu']}, {machine['cores']} cores, load average {machine['load_average']} "
        f"at the start; Python {machine['python']}, numpy {machine['numpy']}",
        highlight=False,
    )
    table = _table(
        f"Fleets planned with {targets.planner}: makespan x K over one drive robot's time"
        " (efficiency) and over the lower bound",
        ("map", "cells", "K", "one robot s", "makespan s", "efficiency", "÷ bound", "cover",
         "plan ms"),
    )  # fmt: skip
    for row in targets.rows:
        table.add_row(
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
