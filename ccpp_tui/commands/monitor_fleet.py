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

from ccpp_tui.commands.link_options import fleet_links_from
from ccpp_tui.commands.options import bounded_number, load_with_starts
from ccpp_tui.errors import InputError
from ccpp_tui.fleet import plan_fleet
from ccpp_tui.robot.feeder import Phase
from ccpp_tui.robot.fleet_run import ROBOT_TIMEOUT, FleetRobot, FleetRun
from ccpp_tui.robot.link import LinkState, LinkStatus
from ccpp_tui.robot.protocol import FeedLine, Malformed, Rerouted, log_line
from ccpp_tui.robot.run import LineInbox

#: seconds between looks at the inboxes
LOOK_SECONDS = 0.05
#: seconds the done robots have, once the fleet is done, to hear their DONE answered
FAREWELL_SECONDS = 3.0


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
    """Several links, or ``--robots`` above 1, or ``--start`` more than once."""
    links = getattr(args, "links", None) or []
    return len(links) > 1 or args.robots > 1 or len(args.start or []) > 1


def one_start(args: argparse.Namespace) -> None:
    """One robot: ``args.start`` is its one cell (or ``None``), as the one-robot run reads it."""
    args.start = args.start[0] if args.start else None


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
    if not args.no_ui:
        raise InputError(
            "ccpp-tui monitor", f"{count} robot links", "--no-ui (the app watches one robot)"
        )
    args.robots = count
    grid, starts = load_with_starts(args)
    plan = plan_fleet(grid, starts, args.planner, args.order)
    fleet = FleetRun(
        grid,
        plan,
        args.order,
        args.planner,
        [link.spec.description for link in links],
        robot_timeout=args.robot_timeout,
    )
    out = output()
    inboxes = [LineInbox() for _ in links]
    robot_links = [
        robot.run.link(
            options.spec,
            inbox.put,
            inbox.put,
            decoder=options.decoder,
            recorder=options.recorder,
            retry_for=args.retry_for,
        )
        for robot, options, inbox in zip(fleet.robots, links, inboxes, strict=True)
    ]
    threads = [link.start() for link in robot_links]
    ended = [False] * count
    interrupted = False
    done_at: float | None = None
    next_progress = time.monotonic() + progress_every

    def take_all(report: bool = True) -> None:
        for index, inbox in enumerate(inboxes):
            robot = fleet.robots[index]
            for item in inbox.take_all():
                if isinstance(item, list):
                    robot.run.apply(item)
                    if report:
                        _report(robot, item, args.echo, out)
                    continue
                fleet.link_status(robot.number, item)
                _status(robot, item, out)
                ended[index] = ended[index] or item.state.final

    try:
        while not all(ended):
            take_all()
            fleet.check()
            out.print_all(fleet.take_notes(), keep=True)
            now = time.monotonic()
            if fleet.done and done_at is None:
                done_at = now
                out.print(f"fleet done: {fleet.summary()['covered']} cells covered", keep=True)
            if args.until_done and done_at is not None and _farewell_over(fleet, now - done_at):
                break
            if out.broken:
                break
            if now >= next_progress:
                out.print_all(progress_lines(fleet))
                next_progress = now + progress_every
            time.sleep(LOOK_SECONDS)
    except KeyboardInterrupt:
        interrupted = True
        out.drop_waiting()
    fleet.stop()
    for link in robot_links:
        link.stop()
    while any(thread.is_alive() for thread in threads) or any(i.waiting for i in inboxes):
        take_all(report=not interrupted)
        time.sleep(LOOK_SECONDS)
    for thread in threads:
        thread.join()
    for options in links:
        if options.recorder is not None:
            note = options.recorder.close()
            if note is not None:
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
    failed = any(link.state is LinkState.FAILED for link in robot_links)
    return lost_status if failed else 0


def _farewell_over(fleet: FleetRun, since_done: float) -> bool:
    """The fleet is done: every robot still there has heard its DONE answered, or time is up."""
    if since_done >= FAREWELL_SECONDS:
        return True
    return all(
        not robot.taking or robot.feeder.status.phase is Phase.FINISHED for robot in fleet.robots
    )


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
