"""``ccpp-tui ports``: list the serial ports a robot may be on."""

from __future__ import annotations

import argparse
import json
import sys

from ccpp_tui.robot.sources import list_ports


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON array")


def run(args: argparse.Namespace) -> int:
    ports = list_ports()
    if args.json:
        json.dump(
            [{"device": p.device, "description": p.description, "hwid": p.hwid} for p in ports],
            sys.stdout,
        )
        sys.stdout.write("\n")
        return 0
    if not ports:
        print(
            "no serial ports found.  Plug the robot in (an Arduino shows as /dev/ttyACM0 or "
            "/dev/ttyUSB0), or try `ccpp-tui simulate MAP` for a simulated one."
        )
        return 0
    width = max(len(p.device) for p in ports)
    for p in ports:
        print(f"{p.device:<{width}}  {p.description}  [{p.hwid}]")
    return 0
