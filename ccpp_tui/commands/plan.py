"""``ccpp-tui plan MAP``: plan coverage headless and print the metrics or JSON."""

from __future__ import annotations

import argparse
import sys

from rich.console import Console
from rich.table import Table

from ccpp_tui.commands.options import (
    add_export_arguments,
    add_map_arguments,
    add_planner_argument,
    add_robot_arguments,
    check_export_targets,
    check_picture_size,
    compile_kernels,
    exports_to_stdout,
    load_with_start,
    robot_from,
    write_exports,
)
from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import Plan
from ccpp_tui.planner.registry import DEFAULT_PLANNER, plan_with


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_map_arguments(parser)
    add_planner_argument(parser)
    add_robot_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    add_export_arguments(parser)


def run(args: argparse.Namespace) -> int:
    check_export_targets(args)
    grid, start = load_with_start(args)
    check_picture_size(args, grid)
    robot = robot_from(args)
    compile_kernels()
    plan = plan_with(args.planner, grid, start, args.order, robot)
    write_exports(args, plan, grid, robot)
    if args.json:
        sys.stdout.writelines(plan.json_text(frame_fields(grid)))
        sys.stdout.write("\n")
    else:
        # With an export on standard output (--csv -), the table goes to stderr, out of its way.
        table = summary_table(plan, args.map, grid, args.planner)
        Console(stderr=exports_to_stdout(args)).print(table)
    return 0


def frame_fields(grid: Grid) -> dict[str, object]:
    """What the plan's JSON adds for an imported map: its metric frame and footprint share."""
    data: dict[str, object] = {}
    if grid.frame is not None:
        data["frame"] = grid.frame.to_json()
        if grid.frame.free_area_covered is not None:
            data["free_area_covered"] = grid.frame.free_area_covered
    return data


def summary_table(
    plan: Plan, source: str, grid: Grid | None = None, planner: str = DEFAULT_PLANNER
) -> Table:
    stats = plan.stats
    table = Table(
        title=f"{source}  {plan.width}x{plan.height}",
        caption=f"planner {planner}, start {plan.start}, order {plan.order}",
    )
    table.add_column("metric")
    table.add_column("value", justify="right")
    rows = [
        ("moves", f"{stats.moves:,}"),
        ("covered", f"{stats.covered:,}"),
        ("reachable", f"{stats.reachable:,}"),
        ("unreachable", f"{stats.unreachable:,}"),
        ("coverage", f"{stats.coverage:.1%}"),
        ("revisits", f"{stats.revisits:,}"),
        ("turns", f"{stats.turns:,}"),
        ("backtracks", f"{stats.backtracks:,}"),
        ("planning time", f"{stats.seconds * 1000:.1f} ms"),
        ("est. drive time", f"{stats.drive_seconds:,.0f} s ({stats.drive_seconds / 60:.1f} min)"),
    ]
    frame = None if grid is None else grid.frame
    if frame is not None:
        rows.append(("cell size", f"{frame.cell_size:g} m"))
        rows.append(("origin", f"({frame.origin_x:g}, {frame.origin_y:g}, {frame.yaw:g})"))
        if frame.free_area_covered is not None:
            rows.append(("free area covered", f"{frame.free_area_covered:.1%}"))
    for name, value in rows:
        table.add_row(name, value)
    return table
