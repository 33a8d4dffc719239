"""``ccpp-tui plan MAP``: plan coverage headless and print the metrics or JSON."""

from __future__ import annotations

import argparse
import sys

from rich.console import Console
from rich.table import Table

from ccpp_tui.commands.export_options import (
    add_export_arguments,
    check_export_targets,
    check_picture_size,
    exports_to_stdout,
    write_exports,
    write_fleet_exports,
)
from ccpp_tui.commands.options import (
    add_map_arguments,
    add_planner_argument,
    add_robot_arguments,
    compile_kernels,
    load_with_starts,
    planner_from,
    robot_from,
)
from ccpp_tui.fleet import FleetPlan, plan_fleet
from ccpp_tui.floor.route import Route
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import Plan, RobotModel
from ccpp_tui.planner.registry import DEFAULT_PLANNER, plan_with


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_map_arguments(parser, fleet=True)
    add_planner_argument(parser, fleet=True)
    add_robot_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    add_export_arguments(parser)


def run(args: argparse.Namespace) -> int:
    check_export_targets(args)
    grid, starts = load_with_starts(args)
    check_picture_size(args, grid)
    robot = robot_from(args)
    compile_kernels()
    planner = planner_from(args)
    if args.robots > 1:
        return run_fleet(args, grid, starts, planner, robot)
    plan = plan_with(planner, grid, starts[0], args.order, robot)
    export = write_exports(args, plan, grid, robot)
    floor = floor_fields(export.route)
    if args.json:
        sys.stdout.writelines(plan.json_text(frame_fields(grid) | floor))
        sys.stdout.write("\n")
    else:
        # With an export on standard output (--csv -), the table goes to stderr, out of its way.
        table = summary_table(plan, args.map, grid, planner, floor)
        Console(stderr=exports_to_stdout(args)).print(table)
    return 0


def run_fleet(
    args: argparse.Namespace, grid: Grid, starts: list[Cell], planner: str, robot: RobotModel
) -> int:
    fleet = plan_fleet(grid, starts, planner, args.order, robot)
    write_fleet_exports(args, fleet, grid)
    if args.json:
        sys.stdout.writelines(fleet.json_text(frame_fields(grid)))
        sys.stdout.write("\n")
    else:
        Console().print(fleet_table(fleet, args.map))
    return 0


def fleet_table(fleet: FleetPlan, source: str) -> Table:
    """One row a robot, and the fleet's makespan, lower bound and coverage in the caption."""
    table = Table(
        title=f"{source}  {fleet.width}x{fleet.height}  {len(fleet.robots)} robots",
        caption=f"planner {fleet.planner}, order {fleet.order}; makespan"
        f" {fleet.makespan_seconds:,.0f} s ({fleet.makespan_seconds / 60:.1f} min), lower bound"
        f" {fleet.lower_bound_seconds:,.0f} s, sum {fleet.sum_seconds:,.0f} s; coverage"
        f" {fleet.coverage:.1%} of {fleet.reachable:,} reachable cells; planning time"
        f" {fleet.seconds * 1000:,.0f} ms",
    )
    for name in ("robot", "start", "cells", "moves", "turns", "revisits", "waits s", "drive s"):
        table.add_column(name, justify="left" if name == "start" else "right")
    for robot in fleet.robots:
        stats = robot.plan.stats
        table.add_row(
            str(robot.number),
            f"{robot.start[0]},{robot.start[1]}",
            f"{robot.territory_cells:,}",
            f"{stats.moves:,}",
            f"{stats.turns:,}",
            f"{stats.revisits:,}",
            f"{robot.wait_seconds:,.1f}",
            f"{robot.drive_seconds:,.0f}",
        )
    return table


def frame_fields(grid: Grid) -> dict[str, object]:
    """What the plan's JSON adds for an imported map: its metric frame and footprint share."""
    data: dict[str, object] = {}
    if grid.frame is not None:
        data["frame"] = grid.frame.to_json()
        if grid.frame.free_area_covered is not None:
            data["free_area_covered"] = grid.frame.free_area_covered
    return data


def floor_fields(route: Route) -> dict[str, object]:
    """What the plan's JSON adds for a map with a floor: the share of it the metric path sweeps.

    ``floor_covered`` sweeps the tool (a cell wide) along the whole metric
    path, edge passes included; ``edge_passes`` counts the excursions that
    come back to the cell they leave (passes, pocket trips and spurs, not a
    backtrack's shortcuts) and ``metric_length`` is the path's length in metres.
    """
    covered = route.floor_covered()
    if covered is None:
        return {}
    return {
        "floor_covered": covered,
        "edge_passes": sum(1 for excursion in route.excursions if excursion.rejoin is None),
        "metric_length": route.length(),
    }


def summary_table(
    plan: Plan,
    source: str,
    grid: Grid | None = None,
    planner: str = DEFAULT_PLANNER,
    floor: dict[str, object] | None = None,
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
    if floor:
        rows.append(("floor covered", f"{floor['floor_covered']:.1%}"))
        rows.append(("edge passes", f"{floor['edge_passes']:,}"))
        rows.append(("metric path", f"{floor['metric_length']:,.1f} m"))
    for name, value in rows:
        table.add_row(name, value)
    return table
