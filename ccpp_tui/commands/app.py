"""``ccpp-tui [MAP]``: open the Textual app on a map (a new blank one if MAP does not exist)."""

from __future__ import annotations

import argparse

from ccpp_tui.commands.common import order_argument
from ccpp_tui.editing import DEFAULT_SIZE, MapDocument
from ccpp_tui.planner import DEFAULT_ORDER


def add_arguments(parser: argparse.ArgumentParser) -> None:
    width, height = DEFAULT_SIZE
    parser.add_argument(
        "map",
        nargs="?",
        metavar="MAP",
        help=(
            "map file to open (text format or MovingAI .map); if it does not exist, "
            f"a blank {width}x{height} map that ctrl+s saves there"
        ),
    )
    parser.add_argument(
        "--order",
        type=order_argument,
        default=DEFAULT_ORDER,
        metavar="NSEW",
        help="the planner's tie-break direction order (default %(default)s)",
    )
    # --port, --exec or --replay open Monitor mode already reading the robot.
    from ccpp_tui.commands.monitor import add_link_arguments

    add_link_arguments(parser)


def run(args: argparse.Namespace) -> int:
    # The map is read before Textual starts, so a bad file is one line on stderr
    # (MapError, printed by cli.main with exit status 2), never a broken screen.
    document = MapDocument.open(args.map)
    from ccpp_tui.commands.monitor import monitor_panel
    from ccpp_tui.ui.app import CcppApp

    panel = monitor_panel(args)
    mode = "monitor" if panel.spec is not None else "edit"
    app = CcppApp(document, order=args.order, monitor=panel, mode=mode)
    app.run()
    return app.return_code or 0
