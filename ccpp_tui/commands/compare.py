"""``ccpp-tui compare MAP...``: every planner on the same maps, side by side."""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from ccpp_tui.commands.export_options import check_export_targets
from ccpp_tui.commands.options import (
    add_import_arguments,
    add_robot_arguments,
    bounded_number,
    compile_kernels,
    import_settings_from,
    robot_from,
)
from ccpp_tui.commands.tables import Column, fitted_table, table_console
from ccpp_tui.errors import InputError
from ccpp_tui.files import write_atomic, writing
from ccpp_tui.fleet import MAX_ROBOTS, reachable
from ccpp_tui.fleet.compare import compare_fleets
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner.compare import Comparison, compare_maps, geometric_mean_ratio
from ccpp_tui.planner.metrics import RobotModel
from ccpp_tui.planner.registry import planner_info, planner_names

#: with this many maps or more, a progress bar runs on stderr
PROGRESS_MAPS = 3

CSV_FIELDS = (
    "map",
    "planner",
    "moves",
    "turns",
    "revisits",
    "coverage",
    "drive_seconds",
    "seconds",
    "moves_ratio",
    "turns_ratio",
    "revisits_ratio",
    "drive_ratio",
    "seconds_ratio",
)


def planner_list(text: str) -> list[str]:
    names = [name.strip() for name in text.split(",") if name.strip()]
    if not names:
        raise argparse.ArgumentTypeError("expected planner names separated by commas")
    for name in names:
        try:
            planner_info(name)
        except ValueError as error:
            raise argparse.ArgumentTypeError(str(error)) from None
    return names


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.description = (
        "Plan each map with several planners from the map's start and print one row per map "
        "and planner: moves, turns, revisits, coverage, drive time, planning time, and the "
        "ratio of each to the best on that map (the best among the planners that cover "
        "every reachable cell). The best value in each column is highlighted."
    )
    parser.add_argument(
        "maps",
        nargs="+",
        metavar="MAP",
        help="map files: text, MovingAI .map, ROS map YAML, or images with --resolution",
    )
    parser.add_argument(
        "--planners",
        type=planner_list,
        default=planner_names(),
        metavar="A,B,C",
        help=f"planners to compare (default all: {','.join(planner_names())})",
    )
    parser.add_argument(
        "--robots",
        type=bounded_number(int, 1, MAX_ROBOTS),
        default=1,
        metavar="K",
        help=f"compare the planners as fleets of K robots, 1 to {MAX_ROBOTS}, by makespan:"
        " drive s is the makespan, moves, turns and revisits the fleet's (default %(default)s)",
    )
    add_robot_arguments(parser)
    add_import_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print the rows as JSON on stdout")
    parser.add_argument("--csv", metavar="FILE", help="also write the rows as CSV to FILE")


def run(args: argparse.Namespace) -> int:
    check_export_targets(args)  # --csv: the table's file, checked as the exports' are
    robot = robot_from(args)
    settings = import_settings_from(args)
    grids = [(path, load_map(path, settings)) for path in args.maps]
    for path, grid in grids:
        check_room_for(args.robots, path, grid)
    compile_kernels()
    if len(grids) >= PROGRESS_MAPS:
        with Progress(console=Console(stderr=True), transient=True) as progress:
            task = progress.add_task("comparing", total=len(grids))
            rows = compared(args, grids, robot, lambda _: progress.advance(task))
    else:
        rows = compared(args, grids, robot)
    if args.csv is not None:
        with writing(args.csv):
            write_atomic(args.csv, csv_text(rows).encode())
    if args.json:
        json.dump([row.to_dict() for row in rows], sys.stdout, separators=(",", ":"))
        sys.stdout.write("\n")
    else:
        console = table_console()
        console.print(comparison_table(rows, args.planners, console.width))
    return 0


def compared(
    args: argparse.Namespace,
    grids: list[tuple[str, Grid]],
    robot: RobotModel,
    progress: Callable[[str], None] | None = None,
) -> list[Comparison]:
    """The rows: the planners as one robot each, or as fleets of ``--robots``."""
    if args.robots > 1:
        return compare_fleets(grids, args.robots, args.planners, robot, progress)
    return compare_maps(grids, args.planners, robot, progress)


def csv_text(rows: Sequence[Comparison]) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, CSV_FIELDS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        stats = row.stats
        writer.writerow(
            {
                "map": row.map,
                "planner": row.planner,
                "moves": stats.moves,
                "turns": stats.turns,
                "revisits": stats.revisits,
                "coverage": f"{stats.coverage:.6f}",
                "drive_seconds": f"{stats.drive_seconds:.2f}",
                "seconds": f"{stats.seconds:.6f}",
                **{
                    f"{'drive' if metric == 'drive_seconds' else metric}_ratio": (
                        "" if ratio is None else f"{ratio:.4f}"
                    )
                    for metric, ratio in row.ratios.items()
                },
            }
        )
    return out.getvalue()


def _ratio(value: float | None) -> str:
    return "" if value is None else f"{value:.2f}"


#: the comparison's columns; on a narrow terminal the planning-time ratio goes first
COLUMNS = (
    Column("map", justify="left"),
    Column("planner", justify="left"),
    Column("moves", keep=5),
    Column("turns", keep=3),
    Column("revisits", keep=2),
    Column("cover"),
    Column("drive s"),
    Column("×best"),
    Column("plan ms", keep=4),
    Column("×best plan", keep=1),
)


def comparison_table(rows: Sequence[Comparison], planners: Sequence[str], width: int) -> Table:
    """The comparison as a Rich table no wider than ``width`` (it leaves columns out, never
    cuts a number); the best value of a map in each column in bold green."""
    cells = []
    sections = []
    for index, row in enumerate(rows):
        stats = row.stats

        def mark(metric: str, text: str, row: Comparison = row) -> str:
            return f"[bold green]{text}[/]" if metric in row.best else text

        coverage = f"{stats.coverage:.1%}"
        if index + 1 == len(rows) or rows[index + 1].map != row.map:
            sections.append(index)
        cells.append(
            (
                Path(row.map).stem if index == 0 or rows[index - 1].map != row.map else "",
                row.planner,
                mark("moves", f"{stats.moves:,}"),
                mark("turns", f"{stats.turns:,}"),
                mark("revisits", f"{stats.revisits:,}"),
                coverage if row.complete else f"[yellow]{coverage}[/]",
                mark("drive_seconds", f"{stats.drive_seconds:,.0f}"),
                _ratio(row.ratios.get("drive_seconds")),
                mark("seconds", f"{stats.seconds * 1000:,.1f}"),
                _ratio(row.ratios.get("seconds")),
            )
        )
    return fitted_table(
        "planners compared",
        COLUMNS,
        cells,
        width,
        caption=_caption(rows, planners),
        sections=sections,
        every_column="--json and --csv give every column",
    )


def _caption(rows: Sequence[Comparison], planners: Sequence[str]) -> str:
    parts = []
    incomplete = {row.planner for row in rows if not row.complete}
    for planner in planners:
        if planner in incomplete:
            continue
        mean = geometric_mean_ratio(rows, planner, "drive_seconds")
        if mean is not None:
            parts.append(f"{planner} {mean:.3f}")
    caption = "×best: over the best planner covering every reachable cell on that map."
    if not parts:  # one planner alone, or drive times of 0 (a one-cell map): no ratio
        return caption
    return (
        f"{caption} Drive time over the best other complete planner, geometric mean: "
        + ", ".join(parts)
    )


def check_room_for(robots: int, source: str, grid: Grid) -> None:
    """A fleet needs a cell a robot in the component of the map's start: else a one-line error."""
    start = grid.effective_start
    assert start is not None  # a loaded map has a free cell
    if robots == 1:
        return
    cells = int(np.count_nonzero(reachable(grid, start)))
    if robots > cells:
        raise InputError(
            "--robots", f"{robots} robots for the {cells} cells of {source}", "a cell a robot"
        )
