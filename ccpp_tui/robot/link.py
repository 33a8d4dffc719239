"""The robot link: the one class, :class:`RobotLink`, that the app, the headless
monitor and the tests all read a robot through.

A link reads bytes from a source (:mod:`ccpp_tui.robot.sources`), frames them
into lines with its own :class:`~ccpp_tui.robot.protocol.LineBuffer`, parses
each line into a protocol event, and hands the lines to its ``on_lines``
callback in batches, at most :data:`FLUSH_HZ` a second however fast they
arrive.  Connection changes go to ``on_status`` as they happen.  Both
callbacks run on the link's own thread: the app's callbacks only call
``post_message`` (which is thread-safe) and never touch a widget.

**Per-line decoders.**  A feed that wraps the protocol in something else,
such as simavr's UART log (ANSI colour codes around each line, ``.`` in place
of ``\\r`` and ``\\n``), is unwrapped by a :data:`LineDecoder` given to
:class:`RobotLink` as ``decoder=``: it gets each raw line (split on ``\\n``,
``\\r`` stripped, UTF-8 decoded) and returns the protocol lines it holds,
none, one or several.  Decoders are registered by name in
:data:`LINE_DECODERS` as ``"module:factory"``, a callable that makes a fresh
decoder for one feed (a decoder may hold state between lines), so that
``--decode NAME`` loads one only when asked; ``simavr`` is
:class:`ccpp_tui.robot.simavr.SimavrDecoder`.  Recordings store the decoded
lines, so a replay (a :class:`~ccpp_tui.robot.sources.LineSource`, whose
lines come framed) is not decoded again.

**Sessions.**  A link given a :class:`LinkSession` (``session=``) hands it
every line instead of parsing it, logs what the session makes of it, writes
the lines the session queues (after each line, and from its
:meth:`LinkSession.poll` between reads), and passes ``PAUSE``, ``RESUME``
and ``STOP`` through it.  Version 2's
:class:`~ccpp_tui.robot.feeder.StreamFeeder` is one: it answers the robot
and streams the path from the link's own thread, so a replan never waits
on the UI, and it parses version-1 lines as the link would until a checked
line arrives.  :attr:`RobotLink.session` may be replaced from another thread
(a new run in the app); the link takes the new one between lines.

**Recording.**  Each batch is written to the recorder before it is handed
over.  If that fails (a full disk), the recording stops, the batch carries
one warning :class:`~ccpp_tui.robot.protocol.Diagnostic` saying why, and the
run goes on: every line is still delivered.
"""

from __future__ import annotations

import importlib
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Protocol

from ccpp_tui.robot.protocol import (
    MAX_LINE_BYTES,
    Control,
    Diagnostic,
    Event,
    FeedLine,
    LineBuffer,
    Malformed,
    Ready,
    Sent,
    command_bytes,
    parse_line,
)
from ccpp_tui.robot.recording import Record, Recorder
from ccpp_tui.robot.sources import (
    READ_TIMEOUT,
    ByteSource,
    LineSource,
    LinkError,
    SourceEnded,
    SourceSpec,
)

#: Most batches a second handed to ``on_lines``; a display needs no more.
FLUSH_HZ = 30
#: Opening a serial port resets most Arduinos (DTR); commands wait for the
#: firmware's READY, or this long, so the boot loader does not eat them.
BOOT_SECONDS = 2.0
#: Reconnect back-off: first delay, doubling up to the cap.
RETRY_FIRST = 0.25
RETRY_MAX = 5.0

LineDecoder = Callable[[str], Iterable[str]]

#: ``--decode`` names: ``"module:factory"`` of a :data:`LineDecoder`.
LINE_DECODERS: dict[str, str] = {
    "simavr": "ccpp_tui.robot.simavr:SimavrDecoder",
}


@dataclass(frozen=True)
class LinkOptions:
    """What a link reads through, as the command line names it: a source, a decoder, a recorder."""

    spec: SourceSpec
    decoder: LineDecoder | None = None
    recorder: Recorder | None = None


class LinkSession(Protocol):
    """A conversation the link carries on with the robot for the host, on the link's thread."""

    def receive(self, line: str, t: float) -> list[tuple[str, Event]]:
        """A line from the robot, at link time ``t``: the lines to log for it and their events."""
        ...

    def poll(self, t: float) -> list[tuple[str, Event]]:
        """Called between reads: queue what is due (a line sent again); what it found (a replan)."""
        ...

    def connected(self, t: float) -> None:
        """The source (re)opened."""
        ...

    def command(self, name: str, t: float) -> bool:
        """Queue ``name`` (``PAUSE``, ...) its own way; False: send it plain."""
        ...

    def outgoing(self) -> list[str]:
        """The lines queued to send, without line ends; taking them empties the queue."""
        ...


class LinkState(str, Enum):
    CONNECTING = "connecting"
    CONNECTED = "connected"
    RETRYING = "retrying"  # lost, or not there yet: retried with back-off
    DISCONNECTED = "disconnected"  # by request; reconnect() resumes
    ENDED = "ended"  # the feed finished: a replay ran out, a command exited
    FAILED = "failed"  # cannot go on: no permission, or gave up retrying
    STOPPED = "stopped"  # stop() was called

    @property
    def final(self) -> bool:
        return self in (LinkState.ENDED, LinkState.FAILED, LinkState.STOPPED)


@dataclass(frozen=True, slots=True)
class LinkStatus:
    state: LinkState
    message: str
    retry_in: float | None = None


def load_decoder(name: str) -> LineDecoder | None:
    """A fresh decoder of the kind registered as ``name``; ``"plain"`` is none.

    Raises ``ValueError`` for an unknown or missing one.
    """
    if name == "plain":
        return None
    target = LINE_DECODERS.get(name)
    if target is None:
        raise ValueError(f"unknown decoder {name!r}; expected plain or {', '.join(LINE_DECODERS)}")
    module_name, _, factory_name = target.partition(":")
    try:
        factory = getattr(importlib.import_module(module_name), factory_name)
    except (ImportError, AttributeError):
        raise ValueError(f"the {name} decoder ({target}) is not installed") from None
    decoder: LineDecoder = factory()
    return decoder


# -- the link ---------------------------------------------------------------------


class RobotLink:
    """Read a robot through one source, reconnecting as the source allows.

    ``run()`` is the reader loop; call it on a thread of its own (``start()``
    does) or in a Textual thread worker.  ``stop()``, ``send()``,
    ``reconnect()`` and ``disconnect()`` may be called from any thread.

    ``size`` is the map's ``(width, height)``, so a position outside it is
    malformed; it may be changed from any thread (a new run on a resized
    map), and applies from the next lines read.

    ``retry_for`` is how long to keep retrying a lost or missing device
    before giving up (``None``: for ever).  Lines the robot sent are written
    to ``recorder``; its owner closes it once ``run()`` has returned, so one
    recording can span several links (a new connection in the app).
    """

    def __init__(
        self,
        spec: SourceSpec,
        size: tuple[int, int] | None,
        on_lines: Callable[[list[FeedLine]], None],
        on_status: Callable[[LinkStatus], None],
        *,
        decoder: LineDecoder | None = None,
        recorder: Recorder | None = None,
        retry_for: float | None = None,
        flush_hz: float = FLUSH_HZ,
        max_line: int = MAX_LINE_BYTES,
        session: LinkSession | None = None,
    ) -> None:
        self.spec = spec
        self.size = size
        self._on_lines = on_lines
        self._on_status = on_status
        self._decoder = decoder
        self._recorder = recorder
        self.session = session
        self.retry_for = retry_for
        self._flush_interval = 1.0 / flush_hz
        self._max_line = max_line
        self._stop = threading.Event()
        self._wake = threading.Event()
        self._lock = threading.Lock()
        self._request: str | None = None
        self._commands: deque[str] = deque()
        self._pending: list[FeedLine] = []
        self._next_flush = 0.0
        self._t0 = time.monotonic()
        self.state = LinkState.CONNECTING
        #: lines from the robot, batches handed over, lines cut for length
        self.lines = 0
        self.batches = 0
        self.cut = 0

    # -- control, from any thread --------------------------------------------

    def start(self) -> threading.Thread:
        thread = threading.Thread(target=self.run, name="robot-link", daemon=True)
        thread.start()
        return thread

    def stop(self) -> None:
        self._stop.set()
        self._wake.set()

    def reconnect(self) -> None:
        """Drop the connection (if any) and open it again now, back-off reset."""
        self._ask("reconnect")

    def disconnect(self) -> None:
        """Close the connection and stay closed until :meth:`reconnect`."""
        self._ask("disconnect")

    def send(self, command: str) -> bool:
        """Queue ``PAUSE``, ``RESUME`` or ``STOP``; False if not connected.

        After a serial port opens, commands wait for the robot's READY (or
        :data:`BOOT_SECONDS`): the reset the opening caused would lose them.
        """
        command_bytes(command)
        if self.state is not LinkState.CONNECTED:
            return False
        self._commands.append(command.strip().upper())
        return True

    def now(self) -> float:
        """Seconds since the link was made, the clock of :attr:`FeedLine.t`."""
        return time.monotonic() - self._t0

    def _ask(self, request: str) -> None:
        with self._lock:
            self._request = request
        self._wake.set()

    def _take_request(self) -> str | None:
        with self._lock:
            request, self._request = self._request, None
        return request

    # -- the reader loop -----------------------------------------------------

    def run(self) -> LinkStatus:
        """Read until stopped or the feed ends for good; return the final status.

        A defect below the link (a session's replanning, say) ends it FAILED
        with the error and where it was raised: the thread would otherwise
        die, and the monitor and the app wait on it for ever.
        """
        try:
            return self._run()
        except Exception as error:
            where = traceback.extract_tb(error.__traceback__)[-1]
            return self._status(
                LinkState.FAILED,
                f"internal error, link stopped ({type(error).__name__}: {error}, at "
                f"{Path(where.filename).name}:{where.lineno}); please report it",
            )
        finally:
            self._flush()

    def _run(self) -> LinkStatus:
        held = False
        lost = False  # the connection was lost (rather than never made)
        attempt = 0
        failing_since: float | None = None
        while not self._stop.is_set():
            request = self._take_request()
            if request == "disconnect":
                held = True
            elif request == "reconnect":
                held, attempt, failing_since = False, 0, None
            if held:
                self._flush()  # what was read before the disconnect, not after the reconnect
                self._status(LinkState.DISCONNECTED, "disconnected; reconnect to resume")
                self._wait(None)
                continue
            self._status(LinkState.CONNECTING, f"connecting to {self.spec.description}")
            try:
                source = self.spec.open()
            except LinkError as error:
                if error.permanent:
                    return self._status(LinkState.FAILED, error.message)
                now = time.monotonic()
                failing_since = now if failing_since is None else failing_since
                if self.retry_for is not None and now - failing_since >= self.retry_for:
                    return self._status(
                        LinkState.FAILED, f"{error.message}; gave up after {self.retry_for:g} s"
                    )
                delay = min(RETRY_MAX, RETRY_FIRST * 2**attempt)
                attempt += 1
                retrying = f"retrying in {delay:.1f} s"
                self._status(
                    LinkState.RETRYING,
                    f"disconnected, {retrying}: {error.message}"
                    if lost
                    else f"{error.message}; {retrying}",
                    delay,
                )
                self._wait(delay)
                continue
            attempt, failing_since, lost = 0, None, False
            self._status(LinkState.CONNECTED, f"connected to {self.spec.description}")
            try:
                self._pump(source)
            except LinkError as error:
                self._flush()
                if error.permanent:  # a replay met a bad record
                    return self._status(LinkState.FAILED, error.message)
                if not self.spec.reconnects:
                    return self._status(LinkState.ENDED, error.message)
                failing_since, lost = time.monotonic(), True
                self._status(
                    LinkState.RETRYING, f"disconnected, retrying: {error.message}", RETRY_FIRST
                )
                self._wait(RETRY_FIRST)
                attempt = 1
            except SourceEnded as error:
                self._flush()
                return self._status(LinkState.ENDED, str(error))
            finally:
                source.close()
        return self._status(LinkState.STOPPED, "stopped")

    def _pump(self, source: ByteSource | LineSource) -> None:
        """Read one connection until a stop or request; raises when it is lost or ends."""
        lines = LineBuffer(self._max_line)
        opened = time.monotonic()
        booted = not source.resets_on_open
        self._commands.clear()
        session = self.session
        if session is not None:
            session.connected(opened - self._t0)
            self._write_session(source, opened)
        try:
            while not self._stop.is_set() and self._request is None:
                now = time.monotonic()
                if self._commands and (booted or now - opened >= BOOT_SECONDS):
                    self._send_queued(source, now)
                wait = min(
                    max(0.0, self._next_flush - now) if self._pending else READ_TIMEOUT,
                    READ_TIMEOUT,
                )
                if isinstance(source, LineSource):
                    framed, decode = source.read_lines(wait), False
                else:
                    data = source.read(wait)
                    framed, decode = (lines.feed(data) if data else []), True
                now = time.monotonic()
                if framed:
                    booted = self._take(framed, now, decode) or booted
                session = self.session  # a new run may have put another in its place
                if session is not None:
                    t = now - self._t0
                    self._pending += [FeedLine(t, text, found) for text, found in session.poll(t)]
                    self._write_session(source, now)
                for note in source.diagnostics():
                    self._pending.append(FeedLine(now - self._t0, note, Diagnostic()))
                if self._pending and now >= self._next_flush:
                    self._flush()
        except SourceEnded:
            # The feed ended: a last line without its newline still counts.
            if lines.pending:
                self._take(lines.feed(b"\n"), time.monotonic())
            raise
        finally:
            self.cut += lines.cut_count

    def _take(self, framed: list[tuple[str, bool]], now: float, decode: bool = True) -> bool:
        """Parse framed lines into the pending batch; True if one was READY.

        ``decode=False`` for lines that were decoded already (a replay's).
        """
        t = now - self._t0
        size = self.size
        decoder = self._decoder if decode else None
        pending = self._pending
        ready = False
        session = self.session
        for text, cut in framed:
            for line in decoder(text) if decoder is not None else (text,):
                self.lines += 1
                if cut:
                    event: Event = Malformed(f"line longer than {self._max_line} bytes, cut")
                elif session is not None:
                    for logged, found in session.receive(line, t):
                        pending.append(FeedLine(t, logged, found))
                        ready = ready or isinstance(found, Ready) or found == Control("READY")
                    continue
                else:
                    event = parse_line(line, size)
                    ready = ready or isinstance(event, Ready)
                pending.append(FeedLine(t, line, event, cut))
        return ready

    def _write_session(self, source: ByteSource | LineSource, now: float) -> None:
        """Send what the session has queued, and log it."""
        assert self.session is not None
        for line in self.session.outgoing():
            source.write(line.encode("ascii") + b"\n")
            self._pending.append(FeedLine(now - self._t0, line, Sent()))

    def _send_queued(self, source: ByteSource | LineSource, now: float) -> None:
        while self._commands:
            command = self._commands.popleft()
            if self.session is not None and self.session.command(command, now - self._t0):
                self._write_session(source, now)
                continue
            source.write(command_bytes(command))
            self._pending.append(FeedLine(now - self._t0, command, Sent()))

    def _flush(self) -> None:
        if not self._pending:
            return
        batch, self._pending = self._pending, []
        if self._recorder is not None:
            stopped = self._recorder.write(
                [Record(item.t, item.line, item.cut) for item in batch if item.from_robot]
            )
            if stopped is not None:
                batch.append(FeedLine(batch[-1].t, stopped, Diagnostic(warning=True)))
        self.batches += 1
        self._next_flush = time.monotonic() + self._flush_interval
        self._on_lines(batch)

    def _status(self, state: LinkState, message: str, retry_in: float | None = None) -> LinkStatus:
        status = LinkStatus(state, message, retry_in)
        self.state = state
        self._on_status(status)
        return status

    def _wait(self, seconds: float | None) -> None:
        """Sleep until ``seconds`` pass or a stop or request wakes us."""
        self._wake.wait(seconds)
        self._wake.clear()
