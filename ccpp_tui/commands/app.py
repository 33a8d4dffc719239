"""``ccpp-tui [MAP]``: open the Textual app on a map (a new blank one if MAP does not exist)."""

from __future__ import annotations

import argparse

from ccpp_tui.commands.launch import run_app
from ccpp_tui.commands.link_options import add_link_arguments
from ccpp_tui.commands.monitor_fleet import fleet_request_from, is_fleet
from ccpp_tui.commands.options import (
    add_import_arguments,
    add_planner_argument,
    cell_argument,
    order_argument,
)
from ccpp_tui.maps.document import DEFAULT_SIZE
from ccpp_tui.planner import DEFAULT_ORDER
from ccpp_tui.robot.fleet_links import FleetRequest
from ccpp_tui.robot.fleet_run import ROBOT_TIMEOUT


def add_arguments(parser: argparse.ArgumentParser) -> None:
    width, height = DEFAULT_SIZE
    parser.add_argument(
        "map",
        nargs="?",
        metavar="MAP",
        help=(
            "map file to open (text format, MovingAI .map, a ROS map YAML, or an image with"
            " --resolution); if it does not exist, "
            f"a blank {width}x{height} map that ctrl+s saves there"
        ),
    )
    parser.add_argument(
        "--start",
        type=cell_argument,
        metavar="X,Y",
        help="start cell (y up) for the planner and the monitor; overrides the map's S",
    )
    parser.add_argument(
        "--order",
        type=order_argument,
        default=DEFAULT_ORDER,
        metavar="NSEW",
        help="the planner's tie-break direction order (default %(default)s)",
    )
    add_planner_argument(parser)
    add_import_arguments(parser)
    # --port, --exec or --replay open Monitor mode already reading the robot;
    # given once a robot, the fleet.
    add_link_arguments(parser, fleet=True)


def run(args: argparse.Namespace) -> int:
    return run_app(args, fleet=fleet_request(args))


def fleet_request(args: argparse.Namespace) -> FleetRequest | None:
    """The fleet several links name (checked, as ``monitor`` checks them), else ``None``."""
    # monitor's fleet options, with their defaults
    args.robots, args.robot_timeout, args.retry_for = 1, ROBOT_TIMEOUT, None
    args.start = [] if args.start is None else [args.start]
    request = fleet_request_from(args)[1] if is_fleet(args) else None
    args.start = args.start[0] if args.start else None
    return request
