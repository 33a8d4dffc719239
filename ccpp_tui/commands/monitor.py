"""``ccpp-tui monitor MAP --port URL --no-ui``: watch a robot's coverage headless.

Also home of the robot-link options (``--port``, ``--baud``, ``--exec``,
``--decode``, ``--replay``, ``--speed``, ``--record``) that the app launcher
shares, so both read a robot the same way.
"""

from __future__ import annotations

import argparse
import json
import queue
import shlex
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

from ccpp_tui.commands.common import add_map_arguments, bounded_number, load_with_start
from ccpp_tui.maps import MapError
from ccpp_tui.planner import plan_coverage
from ccpp_tui.robot.coverage import CoverageChange, CoverageState
from ccpp_tui.robot.link import (
    DEFAULT_BAUD,
    LINE_DECODERS,
    Diagnostic,
    ExecSpec,
    FeedLine,
    LineDecoder,
    LinkState,
    LinkStatus,
    ReplaySpec,
    RobotLink,
    Sent,
    SerialSpec,
    SourceSpec,
    load_decoder,
)
from ccpp_tui.robot.protocol import Malformed
from ccpp_tui.robot.recording import Recorder, RecordingError, read_recording

if TYPE_CHECKING:
    from ccpp_tui.ui.monitor import MonitorPanel

#: exit status when the link is lost for good before DONE (with --until-done)
EXIT_LOST = 1
#: seconds between progress lines
PROGRESS_INTERVAL = 1.0


def add_link_arguments(parser: argparse.ArgumentParser) -> None:
    """The options that say where the robot's feed comes from."""
    group = parser.add_argument_group("robot link")
    source = group.add_mutually_exclusive_group()
    source.add_argument(
        "--port",
        metavar="URL",
        help="serial device (/dev/ttyACM0) or pyserial URL: loop://, socket://HOST:PORT, "
        "rfc2217://HOST:PORT",
    )
    source.add_argument(
        "--exec",
        dest="exec_command",
        metavar="COMMAND",
        help="run COMMAND (a shell command) and read the robot's lines from its output",
    )
    source.add_argument("--replay", metavar="FILE", help="play back a recording made with --record")
    group.add_argument(
        "--baud",
        type=bounded_number(int, 1),
        default=DEFAULT_BAUD,
        help="baud rate for --port (default %(default)s)",
    )
    group.add_argument(
        "--speed",
        dest="replay_speed",
        type=bounded_number(float, 0, above=True),
        default=1.0,
        metavar="X",
        help="replay X times as fast as recorded (default %(default)s)",
    )
    group.add_argument(
        "--record", metavar="FILE", help="save every received line to FILE (JSON Lines)"
    )
    group.add_argument(
        "--feed-stderr",
        action="store_true",
        help="with --exec, read the command's standard error as feed too, not just log it "
        "(implied by --decode simavr: simavr prints the UART there)",
    )
    group.add_argument(
        "--decode",
        choices=["auto", "plain", *LINE_DECODERS],
        default="auto",
        help="how each line of the feed is unwrapped; auto picks simavr for an --exec "
        "command that runs simavr, else plain",
    )


def link_spec_from(args: argparse.Namespace) -> SourceSpec | None:
    """The source the link options name, or ``None`` if none was given."""
    if args.port is not None:
        return SerialSpec(args.port, args.baud)
    if args.exec_command is not None:
        return ExecSpec(
            args.exec_command, stderr_is_feed=args.feed_stderr or decoder_name(args) == "simavr"
        )
    if args.replay is not None:
        # Read it now, so a bad recording is a one-line error before anything starts.
        try:
            read_recording(args.replay)
        except RecordingError as error:
            raise MapError("--replay", str(error), "a recording made with --record") from None
        return ReplaySpec(args.replay, args.replay_speed)
    return None


def decoder_name(args: argparse.Namespace) -> str:
    """``--decode``, with ``auto`` settled: simavr for a command that runs simavr."""
    if args.decode != "auto":
        return str(args.decode)
    if args.exec_command is not None:
        try:
            words = shlex.split(args.exec_command) or [""]
        except ValueError:  # unbalanced quotes: the shell will say so
            words = [""]
        if Path(words[0]).name == "simavr":
            return "simavr"
    return "plain"


def decoder_from(args: argparse.Namespace) -> LineDecoder | None:
    name = decoder_name(args)
    try:
        return load_decoder(name)
    except ValueError as error:
        raise MapError("--decode", str(error), "an installed decoder") from None


def recorder_from(args: argparse.Namespace, spec: SourceSpec) -> Recorder | None:
    if args.record is None:
        return None
    try:
        return Recorder(args.record, spec.description)
    except RecordingError as error:
        raise MapError("--record", str(error), "a file that can be written") from None


def monitor_panel(args: argparse.Namespace) -> MonitorPanel:
    """The app's Monitor panel, reading from the link the options name (if any)."""
    from ccpp_tui.ui.monitor import MonitorPanel

    spec = link_spec_from(args)
    if spec is None and args.record is not None:
        raise MapError("--record", "no robot link", "--port URL, --exec COMMAND or --replay FILE")
    grid = plan = None
    if getattr(args, "start", None) is not None:
        # `monitor MAP --start X,Y` (without --no-ui): watch the plan from that start.
        grid, start = load_with_start(args)
        plan = plan_coverage(grid, start, args.order)
    return MonitorPanel(
        spec,
        grid=grid,
        plan=plan,
        decoder=decoder_from(args),
        recorder=None if spec is None else recorder_from(args, spec),
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_map_arguments(parser)
    add_link_arguments(parser)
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
        type=bounded_number(float, 0, above=True),
        default=30.0,
        metavar="S",
        help="give up after S seconds without the device (default %(default)s)",
    )


def run(args: argparse.Namespace) -> int:
    if not args.no_ui:
        from ccpp_tui.commands import app

        return int(app.run(args))
    spec = link_spec_from(args)
    if spec is None:
        raise MapError(
            "ccpp-tui monitor", "no robot link", "--port URL, --exec COMMAND or --replay FILE"
        )
    grid, start = load_with_start(args)
    plan = plan_coverage(grid, start, args.order)
    state = CoverageState(grid, plan, args.order)
    decoder = decoder_from(args)
    recorder = recorder_from(args, spec)
    out = sys.stderr if args.json else sys.stdout
    inbox: queue.SimpleQueue[list[FeedLine] | LinkStatus] = queue.SimpleQueue()
    link = RobotLink(
        spec,
        grid.size,
        inbox.put,
        inbox.put,
        decoder=decoder,
        recorder=recorder,
        retry_for=args.retry_for,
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
                print(progress_line(state, link.now(), link.state), file=out, flush=True)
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
    print(progress_line(state, link.now(), link.state), file=out, flush=True)
    if args.json:
        json.dump(state.summary(), sys.stdout, separators=(",", ":"))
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
    for item in lines:
        event = item.event
        if echo:
            print(f"{item.t:9.3f} {log_prefix(item)}{item.line}", file=out)
        elif isinstance(event, Malformed):
            print(f"malformed line {item.line!r}: {event.reason}", file=out)
    if change.replanned is not None:
        plan = change.replanned
        print(
            f"obstacle at {state.obstacles[-1]}: replanned {len(plan.path) - 1} moves from "
            f"{plan.start}, {state.cut_off} planned cells cut off",
            file=out,
        )
    if change.done:
        print("DONE", file=out)
    out.flush()


def log_prefix(item: FeedLine) -> str:
    """How the log marks a line: ``>`` sent to the robot, ``!`` not from the robot."""
    if isinstance(item.event, Sent):
        return "> "
    if isinstance(item.event, Diagnostic):
        return "! "
    return "  "


def progress_line(state: CoverageState, now: float, link_state: LinkState) -> str:
    since = state.since_last(now)
    quiet = "-" if since is None else f"{since:.1f}s"
    return (
        f"{state.elapsed(now):7.1f}s  {link_state.value:<12} "
        f"reached {state.reached}/{state.planned_count} ({state.coverage:.1%})  "
        f"lines {state.lines} ({state.line_rate(now):.0f}/s)  malformed {state.malformed}  "
        f"off-plan {state.off_plan_count}  obstacles {len(state.obstacles)}  last {quiet}"
    )
