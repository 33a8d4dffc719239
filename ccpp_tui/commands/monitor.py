"""``ccpp-tui monitor MAP --port URL --no-ui``: watch a robot's coverage headless.

Without ``--no-ui`` it opens the app in Monitor mode, as ``ccpp-tui MAP --port URL`` does.
"""

from __future__ import annotations

import argparse
import json
import queue
import sys
import time
from typing import TextIO

from ccpp_tui.commands.launch import run_app
from ccpp_tui.commands.options import (
    add_link_arguments,
    add_map_arguments,
    add_planner_argument,
    bounded_number,
    link_options_from,
    load_with_start,
)
from ccpp_tui.errors import InputError
from ccpp_tui.planner.registry import plan_with
from ccpp_tui.robot.coverage import CoverageChange, CoverageState
from ccpp_tui.robot.link import LinkState, LinkStatus, RobotLink
from ccpp_tui.robot.protocol import FeedLine, Malformed, Rerouted, log_line
from ccpp_tui.robot.stream import VERSION, StreamFeeder, StreamStatus

#: exit status when the link is lost for good before DONE (with --until-done)
EXIT_LOST = 1
#: seconds between progress lines
PROGRESS_INTERVAL = 1.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_map_arguments(parser)
    add_planner_argument(parser)
    add_link_arguments(parser, speed_alias=True)
    parser.add_argument(
        "--no-ui",
        action="store_true",
        help="run headless, printing progress lines (without it, open the app's Monitor mode)",
    )
    parser.add_argument(
        "--until-done",
        action="store_true",
        help="exit 0 once the robot sends DONE, 1 if the link is lost for good first",
    )
    parser.add_argument("--json", action="store_true", help="end with one JSON summary on stdout")
    parser.add_argument(
        "--echo", action="store_true", help="print every line received, not just progress"
    )
    parser.add_argument(
        "--retry-for",
        type=bounded_number(float, 0, 86_400, above=True),
        default=30.0,
        metavar="S",
        help="give up after S seconds without the device, at most 86400 (default %(default)s)",
    )


def run(args: argparse.Namespace) -> int:
    if not args.no_ui:
        return run_app(args)
    link_options = link_options_from(args)
    if link_options is None:
        raise InputError(
            "ccpp-tui monitor", "no robot link", "--port URL, --exec COMMAND or --replay FILE"
        )
    grid, start = load_with_start(args)
    plan = plan_with(args.planner, grid, start, args.order)
    state = CoverageState(grid, plan, args.order, planner=args.planner)
    # Version 2 robots are fed the path from the link's thread; version 1 ones only read.
    feeder = StreamFeeder(grid, plan, args.order, planner=args.planner)
    recorder = link_options.recorder
    out = sys.stderr if args.json else sys.stdout
    inbox: queue.SimpleQueue[list[FeedLine] | LinkStatus] = queue.SimpleQueue()
    link = RobotLink(
        link_options.spec,
        grid.size,
        inbox.put,
        inbox.put,
        decoder=link_options.decoder,
        recorder=recorder,
        retry_for=args.retry_for,
        session=feeder,
    )
    thread = link.start()
    final: LinkStatus | None = None
    interrupted = False
    next_progress = time.monotonic() + PROGRESS_INTERVAL
    try:
        while final is None:
            try:
                item = inbox.get(timeout=0.2)
            except queue.Empty:
                item = None
            if isinstance(item, list):
                change = state.apply(item)
                _report(state, item, change, args.echo, out)
                if args.until_done and state.done:
                    link.stop()
            elif isinstance(item, LinkStatus):
                print(f"[{item.state.value}] {item.message}", file=out, flush=True)
                if item.state is LinkState.FAILED and out is not sys.stderr:
                    print(f"ccpp-tui: {item.message}", file=sys.stderr, flush=True)
                if item.state.final:
                    final = item
            if time.monotonic() >= next_progress:
                print(
                    progress_line(state, link.now(), link.state, feeder.status),
                    file=out,
                    flush=True,
                )
                next_progress = time.monotonic() + PROGRESS_INTERVAL
    except KeyboardInterrupt:
        interrupted = True
        link.stop()
    thread.join()
    if recorder is not None:
        recorder.close()
    while not inbox.empty():
        item = inbox.get()
        if isinstance(item, list):
            _report(state, item, state.apply(item), args.echo, out)
    print(progress_line(state, link.now(), link.state, feeder.status), file=out, flush=True)
    if args.json:
        summary = state.summary()
        if feeder.status.version == VERSION:
            summary.update(feeder.status.summary())
        json.dump(summary, sys.stdout, separators=(",", ":"))
        sys.stdout.write("\n")
        sys.stdout.flush()
    if interrupted:
        return 130
    if args.until_done:
        return 0 if state.done else EXIT_LOST
    return EXIT_LOST if final is not None and final.state is LinkState.FAILED else 0


def _report(
    state: CoverageState, lines: list[FeedLine], change: CoverageChange, echo: bool, out: TextIO
) -> None:
    rerouted = False
    for item in lines:
        event = item.event
        if echo:
            print(log_line(item), file=out)
        elif isinstance(event, Malformed):
            print(f"malformed line {item.line!r}: {event.reason}", file=out)
        elif isinstance(event, Rerouted):
            print(item.line, file=out)
        rerouted = rerouted or isinstance(event, Rerouted)
    if change.replanned is not None and not rerouted:
        plan = change.replanned
        print(
            f"obstacle at {state.obstacles[-1]}: replanned {len(plan.path) - 1} moves from "
            f"{plan.start}, {state.cut_off} planned cells cut off",
            file=out,
        )
    if change.done:
        print("DONE", file=out)
    out.flush()


def progress_line(
    state: CoverageState, now: float, link_state: LinkState, stream: StreamStatus | None = None
) -> str:
    since = state.since_last(now)
    quiet = "-" if since is None else f"{since:.1f}s"
    line = (
        f"{state.elapsed(now):7.1f}s  {link_state.value:<12} "
        f"reached {state.reached}/{state.planned_count} ({state.coverage:.1%})  "
        f"lines {state.lines} ({state.line_rate(now):.0f}/s)  malformed {state.malformed}  "
        f"off-plan {state.off_plan_count}  obstacles {len(state.obstacles)}  last {quiet}"
    )
    if stream is None or stream.version != VERSION:
        return line
    return f"{line}\n{' ' * 10}{stream_line(stream)}"


def stream_line(stream: StreamStatus) -> str:
    """Version 2's window and acknowledgement state, and its fault counts, in one line."""
    waiting = ", ".join(stream.in_flight) or "nothing"
    return (
        f"v2 {stream.phase.value}: route {stream.route}, step {stream.robot_step}, "
        f"robot holds to {stream.acked_end} of {stream.route_end}, awaiting {waiting}  "
        f"corrupt {stream.corrupt}  lost {stream.lost}  resent {stream.resent}  "
        f"replans {stream.replans} (longest {stream.longest_replan:.2f} s)"
    )
