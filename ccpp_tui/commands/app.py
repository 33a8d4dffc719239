"""``ccpp-tui [MAP]``: open the Textual app (the UI issue fills this in)."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "map", nargs="?", help="map file to open (created on first save if missing)"
    )


def run(args: argparse.Namespace) -> int:
    raise SystemExit("ccpp-tui: the terminal app is not built yet; use `ccpp-tui plan MAP`")
