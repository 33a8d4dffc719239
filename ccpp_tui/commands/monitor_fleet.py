"""``ccpp-tui monitor MAP --port URL --port URL ... --no-ui``: stream and watch a fleet headless.

Robot i is on the i-th link (``--port``, ``--exec`` and ``--replay`` in any
mix) and starts at the i-th ``--start``, or at the start the fleet plan
chooses (:func:`ccpp_tui.fleet.plan_fleet`, printed on stderr).  The fleet's
coordination is :class:`~ccpp_tui.robot.fleet_run.FleetRun`'s; this module
reads each link's inbox, prints what happens, and ends with the summary.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from typing import Protocol, TextIO

from ccpp_tui.commands.launch import run_app
from ccpp_tui.commands.link_options import (
    fleet_links_from,
    fleet_record_from,
    fleet_replay_from,
)
from ccpp_tui.commands.options import (
    bounded_number,
    import_settings_from,
    load_with_starts,
)
from ccpp_tui.errors import InputError
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.robot.fleet_links import STEP_SECONDS, FleetLinks, FleetNews, FleetRequest
from ccpp_tui.robot.fleet_recording import check_replay
from ccpp_tui.robot.fleet_run import ROBOT_TIMEOUT, FleetRobot, FleetRun
from ccpp_tui.robot.link import LinkState, LinkStatus
from ccpp_tui.robot.protocol import FeedLine, Malformed, Rerouted, log_line
from ccpp_tui.robot.recording import BadRecording, RecordingError


class Output(Protocol):
    """Where the run prints: the headless monitor's ``OutputLines``."""

    stream: TextIO
    broken: bool

    def print(self, line: str, *, keep: bool = False) -> None: ...

    def print_all(self, lines: list[str], *, keep: bool = False) -> None: ...

    def drop_waiting(self) -> None: ...

    def close(self) -> None: ...


def add_fleet_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--robot-timeout",
        type=bounded_number(float, 0, 86_400, above=True),
        default=ROBOT_TIMEOUT,
        metavar="S",
        help="with several robots: one that sends nothing for S seconds has failed, and its"
        " cells go to the others (default %(default)s)",
    )


def is_fleet(args: argparse.Namespace) -> bool:
    """Several links, ``--robots`` above 1, ``--start`` more than once, or a fleet's replay."""
    links = getattr(args, "links", None) or []
    return (
        len(links) > 1
        or args.robots > 1
        or len(args.start or []) > 1
        or fleet_replay_from(args) is not None
    )


def one_start(args: argparse.Namespace) -> None:
    """One robot: ``args.start`` is its one cell (or ``None``), as the one-robot run reads it."""
    args.start = args.start[0] if args.start else None


def fleet_request_from(args: argparse.Namespace) -> tuple[Grid, FleetRequest]:
    """The map and the fleet the options ask for, every option checked (one-line errors)."""
    replay = fleet_replay_from(args)
    if replay is not None:
        grid = load_map(args.map, import_settings_from(args))
        try:
            check_replay(replay, grid)
        except BadRecording as error:
            raise InputError(error.source, error.found, error.expected, error.line) from None
        if args.record is not None:
            raise InputError("--record", "a fleet's replay", "a live fleet to record")
        return grid, FleetRequest(replay=replay, replay_speed=args.replay_speed)
    links = fleet_links_from(args)
    count = len(links)
    if count < 2:
        raise InputError(
            "--start" if args.robots == 1 else "--robots",
            f"{max(args.robots, len(args.start or []))} robots with {count} link(s)",
            "a --port, --exec or --replay for each robot",
        )
    if args.robots not in (1, count):
        raise InputError("--robots", f"{args.robots} with {count} links", "one link a robot")
    args.robots = count
    grid, starts = load_with_starts(args)
    request = FleetRequest(
        tuple(links),
        starts=tuple(starts),
        record=fleet_record_from(args),
        robot_timeout=args.robot_timeout,
        retry_for=args.retry_for,
    )
    return grid, request


def open_request(grid: Grid, request: FleetRequest, planner: str, order: str) -> FleetLinks:
    """``request.open(...)``, a recording that cannot be written a one-line error."""
    try:
        return request.open(grid, planner, order)
    except RecordingError as error:
        raise InputError(request.record or "--record", error.found, "a file to record to") from None


def run_fleet(
    args: argparse.Namespace,
    output: Callable[[], Output],
    *,
    lost_status: int,
    progress_every: float,
) -> int:
    """Run the fleet until done (``--until-done``) or every link ends; the exit status.

    ``output()`` makes what the run prints to, once the options are found good.

    ``lost_status`` is the status when the fleet is not done (``--until-done``)
    or a link failed.
    """
    grid, request = fleet_request_from(args)
    if not args.no_ui:
        return run_app(args, fleet=request)
    links = open_request(grid, request, args.planner, args.order)
    fleet = links.fleet
    out = output()
    links.start()
    interrupted = False
    next_progress = time.monotonic() + progress_every

    def report(news: FleetNews) -> None:
        for number, lines, _change in news.batches:
            _report(fleet.robot(number), lines, args.echo, out)
        for number, status in news.statuses:
            _status(fleet.robot(number), status, out)
        out.print_all(news.notes, keep=True)
        if news.done:
            out.print(f"fleet done: {fleet.summary()['covered']} cells covered", keep=True)

    try:
        while not links.over:
            report(links.step())
            if args.until_done and links.farewell_over():
                break
            if out.broken:
                break
            now = time.monotonic()
            if now >= next_progress:
                out.print_all(progress_lines(fleet))
                next_progress = now + progress_every
            time.sleep(STEP_SECONDS)
    except KeyboardInterrupt:
        interrupted = True
        out.drop_waiting()
    links.stop()
    while links.running:
        news = links.step(apply=not interrupted)
        if not interrupted:
            report(news)
        time.sleep(STEP_SECONDS)
    for note in links.join():
        print(f"ccpp-tui: {note}", file=sys.stderr, flush=True)
    out.print_all(progress_lines(fleet), keep=True)
    out.close()
    if out.broken:
        raise BrokenPipeError
    summary = fleet.summary()
    if args.json:
        json.dump(summary, sys.stdout, separators=(",", ":"))
        sys.stdout.write("\n")
        sys.stdout.flush()
    if interrupted:
        return 130
    if args.until_done:
        return 0 if fleet.done else lost_status
    return lost_status if links.failed() else 0


def _report(robot: FleetRobot, lines: list[FeedLine], echo: bool, out: Output) -> None:
    name = f"robot {robot.number}"
    shown: list[str] = []
    for item in lines:
        event = item.event
        if echo:
            shown.append(f"{name}: {log_line(item)}")
        elif isinstance(event, Malformed):
            shown.append(f"{name}: malformed line {item.line!r}: {event.reason}")
        elif isinstance(event, Rerouted):
            shown.append(f"{name}: {item.line}")
    out.print_all(shown, keep=True)


def _status(robot: FleetRobot, status: LinkStatus, out: Output) -> None:
    out.print(f"robot {robot.number}: [{status.state.value}] {status.message}", keep=True)
    if status.state is LinkState.FAILED and out.stream is not sys.stderr:
        print(f"ccpp-tui: robot {robot.number}: {status.message}", file=sys.stderr, flush=True)


def progress_lines(fleet: FleetRun) -> list[str]:
    """One line for the fleet, then one a robot."""
    summary = fleet.summary()
    lines = [
        f"{summary['makespan_s']:7.1f}s  fleet: covered {summary['covered']}/"
        f"{summary['reachable']}  cut off {summary['cut_off']}  "
        f"obstacles {len(summary['obstacles'])}  hand-overs {summary['hand_overs']}"
        + ("  DONE" if summary["done"] else "")
    ]
    for each in summary["robots"]:
        lines.append(
            f"{'':9}robot {each['robot']} {each['state']:<11} covered {each['covered']:>5}  "
            f"steps {each['steps']:>5}  waits {each['waits']}  replans {each['replans']}  "
            f"at {tuple(each['cell'])}"
        )
    return lines
