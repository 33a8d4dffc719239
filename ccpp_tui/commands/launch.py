"""Opening the app from the command line: ``ccpp-tui MAP`` and ``monitor MAP`` without ``--no-ui``.

Shared by both commands so that neither imports the other.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from ccpp_tui.commands.link_options import link_options_from
from ccpp_tui.commands.options import import_settings_from
from ccpp_tui.maps.document import MapDocument
from ccpp_tui.maps.load import check_start

if TYPE_CHECKING:
    from ccpp_tui.robot.fleet_links import FleetRequest
    from ccpp_tui.ui.app import CcppApp


def run_app(args: argparse.Namespace, fleet: FleetRequest | None = None) -> int:
    """Open the app on ``args.map`` (Monitor mode when a robot link is named); its exit status.

    ``fleet``: watch these robots (the options checked already).
    """
    app = app_from(args, fleet)
    app.run()
    return app.return_code or 0


def app_from(args: argparse.Namespace, fleet: FleetRequest | None = None) -> CcppApp:
    """The app as the options describe it, not yet running."""
    # The map is read before Textual starts, so a bad file is one line on stderr
    # (an InputError, printed by cli.main with exit status 2), never a broken screen.
    document = MapDocument.open(args.map, import_settings_from(args))
    start = args.start
    if isinstance(start, list):  # monitor's --start, once a robot: the app watches one
        start = start[0] if start else None
    if start is not None:
        # The start the planner and the monitor use, as --start means for every command.
        document.grid.start = check_start(document.grid, start, args.map or "--start")
    link = None if fleet is not None else link_options_from(args)
    from ccpp_tui.ui.app import CcppApp
    from ccpp_tui.ui.preferences import default_path

    return CcppApp(
        document,
        order=args.order,
        planner=args.planner,
        link=link,
        fleet=fleet,
        mode="edit" if link is None and fleet is None else "monitor",
        preferences=default_path(),
    )
