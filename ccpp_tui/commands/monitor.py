"""``ccpp-tui monitor MAP --port URL --no-ui``: watch a robot's coverage headless.

Without ``--no-ui`` it opens the app in Monitor mode, as ``ccpp-tui MAP --port URL`` does.

**Bounded memory under any feed.**  The run is the app's
(:class:`~ccpp_tui.robot.run.MonitorRun`), and the link hands its batches and
statuses over through the same :class:`~ccpp_tui.robot.run.LineInbox`, which
holds at most :data:`~ccpp_tui.robot.run.INBOX_LINES` lines; when it is full
the link waits, so the feed waits in the pipe or the port, not in memory (at
ordinary rates it is never full, so a version-2 robot is answered at once).
Every batch is applied to the coverage state as it arrives, however slow the
output is:
printing is done by an :class:`OutputLines` thread that holds at most
:data:`OUTPUT_BACKLOG` lines; lines beyond that (``--echo`` lines, malformed
lines, progress) are skipped and counted, and a line saying how many goes out
when the output catches up.  The counters and the JSON summary always count
every line.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import queue
import signal
import sys
import threading
import time
from collections import deque
from typing import TextIO

from ccpp_tui.commands import monitor_fleet
from ccpp_tui.commands.launch import run_app
from ccpp_tui.commands.link_options import add_link_arguments, link_options_from
from ccpp_tui.commands.options import (
    add_map_arguments,
    add_planner_argument,
    bounded_number,
    compile_kernels,
    load_with_start,
)
from ccpp_tui.errors import InputError
from ccpp_tui.planner.registry import plan_with
from ccpp_tui.robot.coverage import CoverageChange, CoverageState
from ccpp_tui.robot.feeder import VERSION, StreamStatus
from ccpp_tui.robot.link import LinkState, LinkStatus
from ccpp_tui.robot.protocol import (
    Diagnostic,
    FeedLine,
    Malformed,
    Rerouted,
    SensorFault,
    log_line,
    visible,
)
from ccpp_tui.robot.run import LineInbox, MonitorRun

#: exit status when the link is lost for good before DONE (with --until-done)
EXIT_LOST = 1
#: seconds between progress lines
PROGRESS_INTERVAL = 1.0
#: lines waiting to be printed; more are skipped (and counted) until the output catches up
OUTPUT_BACKLOG = 5000
#: lines the output thread writes at once
WRITE_LINES = 100


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_map_arguments(parser, fleet=True)
    add_planner_argument(parser)
    add_link_arguments(parser, speed_alias=True, fleet=True)
    monitor_fleet.add_fleet_arguments(parser)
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
    if monitor_fleet.is_fleet(args):
        return monitor_fleet.run_fleet(
            args,
            lambda: OutputLines(sys.stderr if args.json else sys.stdout),
            lost_status=EXIT_LOST,
            progress_every=PROGRESS_INTERVAL,
        )
    monitor_fleet.one_start(args)
    if not args.no_ui:
        return run_app(args)
    link_options = link_options_from(args)
    if link_options is None:
        raise InputError(
            "ccpp-tui monitor", "no robot link", "--port URL, --exec COMMAND or --replay FILE"
        )
    grid, start = load_with_start(args)
    compile_kernels()
    plan = plan_with(args.planner, grid, start, args.order)
    monitor = MonitorRun.prepare(grid, plan, args.order, args.planner)
    assert monitor is not None  # (nothing cancels it)
    state, feeder = monitor.state, monitor.feeder
    recorder = link_options.recorder
    out = OutputLines(sys.stderr if args.json else sys.stdout)
    inbox = LineInbox()
    # Version 2 robots are fed the path from the link's thread; version 1 ones only read.
    link = monitor.link(
        link_options.spec,
        inbox.put,
        inbox.put,
        decoder=link_options.decoder,
        recorder=recorder,
        retry_for=args.retry_for,
    )

    def take(item: list[FeedLine] | LinkStatus, report: bool = True) -> LinkStatus | None:
        """Apply a batch (``report``: and print it) or show a status; the status if final."""
        if isinstance(item, list):
            change = monitor.apply(item)
            if report:
                _report(state, item, change, args.echo, out)
            if args.until_done and state.done:
                link.stop()
            return None
        out.print(f"[{item.state.value}] {item.message}", keep=True)
        if item.state is LinkState.FAILED and out.stream is not sys.stderr:
            print(f"ccpp-tui: {item.message}", file=sys.stderr, flush=True)
        return item if item.state.final else None

    with StopSignals() as stops:
        thread = link.start()
        final: LinkStatus | None = None
        interrupted = False
        stopped_by = signal.SIGINT
        next_progress = time.monotonic() + PROGRESS_INTERVAL
        try:
            stops.arm()
            while final is None:
                with contextlib.suppress(queue.Empty):
                    final = take(inbox.get(timeout=0.2))
                if out.broken:
                    link.stop()  # the reader went away (`| head`): stop, as SIGPIPE would
                if time.monotonic() >= next_progress:
                    out.print(progress_line(state, link.now(), link.state, feeder.status))
                    next_progress = time.monotonic() + PROGRESS_INTERVAL
        except KeyboardInterrupt as stop:
            interrupted = True
            if isinstance(stop, StopSignal):
                stopped_by = stop.signum
            link.stop()
            # Whoever pressed ctrl+C wants out, not the backlog: on a slow output
            # (a pager, a slow pipe) printing it could take minutes.
            out.drop_waiting()
        finally:
            stops.disarm()  # the clean-up below runs to its end
        # Until the link's thread ends, it may be waiting to hand over a batch.
        while thread.is_alive() or inbox.waiting:
            with contextlib.suppress(queue.Empty):
                # After ctrl+C the lines still count, but are not printed.
                take(inbox.get(timeout=0.1), report=not interrupted)
        thread.join()
        if recorder is not None:
            note = recorder.close()
            if note is not None:
                print(f"ccpp-tui: {note}", file=sys.stderr, flush=True)
        out.print(progress_line(state, link.now(), link.state, feeder.status), keep=True)
        out.close()
        if out.broken:
            raise BrokenPipeError  # cli.main ends quietly, with the status a SIGPIPE gives
        if args.json:
            json.dump(monitor.summary(), sys.stdout, separators=(",", ":"))
            sys.stdout.write("\n")
            sys.stdout.flush()
        if interrupted:
            return 128 + stopped_by
        if args.until_done:
            return 0 if state.done else EXIT_LOST
        return EXIT_LOST if final is not None and final.state is LinkState.FAILED else 0


class StopSignal(KeyboardInterrupt):
    """SIGTERM or SIGHUP, taken as ctrl+C is: the run stops and cleans up."""

    def __init__(self, signum: signal.Signals) -> None:
        super().__init__(signum.name)
        self.signum = signum


class StopSignals:
    """While armed, SIGTERM and SIGHUP raise :class:`StopSignal` in the main thread.

    Their default action ends the process at once: the ``--exec`` command
    would be left running, the recording left as ``FILE.partial`` and no
    summary printed.  Raised as a ``KeyboardInterrupt``, they go the way
    ctrl+C goes.  One that comes before :meth:`arm` is raised there; once
    disarmed (after the first, or as the run ends) they are ignored, so the
    clean-up runs to its end; it is bounded (the command is killed after
    1 s).  The handlers before are put back on leaving.
    """

    STOPS = (signal.SIGTERM, signal.SIGHUP)

    def __init__(self) -> None:
        self._armed = False
        self._over = False
        self._pending: signal.Signals | None = None
        self._before: dict[signal.Signals, object] = {}

    def __enter__(self) -> StopSignals:
        if threading.current_thread() is threading.main_thread():
            self._before = {stop: signal.signal(stop, self._interrupt) for stop in self.STOPS}
        return self

    def __exit__(self, *_exc: object) -> None:
        self.disarm()
        for stop, handler in self._before.items():
            signal.signal(stop, handler)  # type: ignore[arg-type]

    def arm(self) -> None:
        """From now on a stop signal raises; one that came already is raised now."""
        self._armed = True
        if self._pending is not None:
            self._stop(self._pending)

    def disarm(self) -> None:
        self._armed, self._over = False, True

    def _interrupt(self, signum: int, _frame: object) -> None:
        if self._armed:
            self._stop(signal.Signals(signum))
        elif not self._over:
            self._pending = signal.Signals(signum)

    def _stop(self, signum: signal.Signals) -> None:
        self.disarm()
        raise StopSignal(signum)


class OutputLines:
    """Print lines on a thread of its own, so a slow or stuck output never holds up the run.

    At most ``backlog`` lines wait; :meth:`print` skips (and counts) a line
    offered when that many are waiting, unless ``keep`` (link statuses, the
    last progress line), which may wait up to twice as many.  The count of
    skipped lines is printed when the output has caught up with those before
    them.  A closed pipe sets :attr:`broken` (the run then stops, as SIGPIPE
    would stop a shell tool); other output errors end the printing, not the run.
    """

    def __init__(self, stream: TextIO, backlog: int = OUTPUT_BACKLOG) -> None:
        self.stream = stream
        self._backlog = backlog
        self._lines: deque[str] = deque()
        self._skipped = 0
        self._closed = False
        #: the reader of the output went away (a closed pipe)
        self.broken = False
        self._ready = threading.Condition()
        self._thread = threading.Thread(target=self._run, name="monitor-output", daemon=True)
        self._thread.start()

    def print(self, line: str, *, keep: bool = False) -> None:
        self.print_all([line], keep=keep)

    def print_all(self, lines: list[str], *, keep: bool = False) -> None:
        """:meth:`print` each of ``lines``, taking the lock once."""
        if not lines:
            return
        with self._ready:
            room = self._backlog * (2 if keep else 1) - len(self._lines)
            if room <= 0:
                self._skipped += len(lines)
                return
            if self._skipped:
                self._lines.append(_skipped_note(self._skipped))
                self._skipped = 0
            self._lines.extend(lines[:room])
            self._skipped += max(0, len(lines) - room)
            self._ready.notify()

    def drop_waiting(self) -> None:
        """Skip (and count) the lines not yet handed to the output; later ones print."""
        with self._ready:
            self._skipped += len(self._lines)
            self._lines.clear()

    def close(self) -> None:
        """Print what is waiting, then stop."""
        with self._ready:
            if self._skipped:
                self._lines.append(_skipped_note(self._skipped))
                self._skipped = 0
            self._closed = True
            self._ready.notify()
        self._thread.join()

    def _run(self) -> None:
        while True:
            with self._ready:
                while not self._lines and not self._closed:
                    self._ready.wait()
                if not self._lines:
                    return
                # A chunk at a time: what waits can still be dropped while a
                # slow output takes this one.
                lines = [self._lines.popleft() for _ in range(min(WRITE_LINES, len(self._lines)))]
            try:
                self.stream.write("".join(line + "\n" for line in lines))
                self.stream.flush()
            except BrokenPipeError:
                self.broken = True  # the reader went away; the run stops
                return
            except (OSError, ValueError):
                return  # the output failed otherwise: the run goes on without it


def _skipped_note(count: int) -> str:
    return f"[{count:,} lines not shown: the output is slower than the feed]"


def _report(
    state: CoverageState,
    lines: list[FeedLine],
    change: CoverageChange,
    echo: bool,
    out: OutputLines,
) -> None:
    shown: list[str] = []
    rerouted = False
    for item in lines:
        event = item.event
        if echo:
            shown.append(log_line(item))
        elif isinstance(event, Malformed):
            # repr() shows control characters as escapes, as visible() does.
            shown.append(f"malformed line {item.line!r}: {event.reason}")
        elif isinstance(event, Rerouted):
            shown.append(visible(item.line))
        rerouted = rerouted or isinstance(event, Rerouted)
        if isinstance(event, SensorFault) or (isinstance(event, Diagnostic) and event.warning):
            # Said once, on stderr, whatever is shown of the feed.
            print(f"ccpp-tui: {visible(item.line)}", file=sys.stderr, flush=True)
    out.print_all(shown)
    if change.replanned is not None and not rerouted:
        plan = change.replanned
        out.print(
            f"obstacle at {state.obstacles[-1]}: replanned {len(plan.xy) - 1} moves from "
            f"{plan.start}, {state.cut_off} planned cells cut off",
            keep=True,
        )
    if change.done:
        out.print(f"DONE{done_note(state)}", keep=True)


def done_note(state: CoverageState) -> str:
    """What a finished run left undone: the planned cells the obstacles found cut off."""
    if not state.cut_off:
        return ""
    return f": {state.cut_off:,} planned cells cut off by the obstacles found"


def progress_line(
    state: CoverageState, now: float, link_state: LinkState, stream: StreamStatus | None = None
) -> str:
    since = state.since_last(now)
    quiet = "-" if since is None else f"{since:.1f}s"
    line = (
        f"{state.elapsed(now):7.1f}s  {link_state.value:<12} "
        f"reached {state.reached}/{state.planned_count} ({state.coverage:.1%})  "
        f"lines {state.lines} ({state.line_rate(now):.0f}/s)  malformed {state.malformed}  "
        f"off-plan {state.off_plan_count}  obstacles {len(state.obstacles)}"
        + (f" (cut off {state.cut_off})" if state.cut_off else "")
        + f"  last {quiet}"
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
        + (f"  duplicates {stream.duplicates}" if stream.duplicates else "")
        + (f"  sensor faults {stream.sensor_faults}" if stream.sensor_faults else "")
    )
