"""The robot link: the one class, :class:`RobotLink`, that the app, the headless
monitor and the tests all read a robot through.

A link reads bytes from a *source*, frames them into lines with its own
:class:`~ccpp_tui.robot.protocol.LineBuffer`, parses each line into a protocol
event, and hands the lines to its ``on_lines`` callback in batches, at most
:data:`FLUSH_HZ` a second however fast they arrive.  Connection changes go to
``on_status`` as they happen.  Both callbacks run on the link's own thread:
the app's callbacks only call ``post_message`` (which is thread-safe) and
never touch a widget.

Sources (each spec's ``open()`` gives a fresh connection):

* :class:`SerialSpec`: a device path or a pyserial URL (``loop://``,
  ``socket://host:port``, ``rfc2217://host:port``), opened with
  ``serial_for_url(url, baudrate, timeout=0.1, exclusive=True)``.  A lost
  device is retried with back-off; coverage state lives with the caller, so
  nothing is lost while it is away.
* :class:`ExecSpec`: a shell command whose standard output is the robot's
  feed (an emulator, ``socat``, ``ssh robot cat /dev/ttyUSB0``).  Commands
  sent to the robot go to its standard input; its standard error is shown in
  the log as :class:`Diagnostic` lines, never parsed, unless
  ``stderr_is_feed`` makes both streams the feed (simavr prints the UART on
  standard error); the two are then interleaved a whole line at a time, never
  mid-line.  When it exits, the feed has ended.
* :class:`ReplaySpec`: a recording (see :mod:`ccpp_tui.robot.recording`),
  played back at its own pace times ``speed``.  ``PAUSE``, ``RESUME`` and
  ``STOP`` pause, resume and end the playback, as they would the robot.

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
lines.
"""

from __future__ import annotations

import contextlib
import errno
import importlib
import os
import select
import signal
import subprocess
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from enum import Enum
from typing import Protocol

import serial

from ccpp_tui.robot.protocol import (
    MAX_LINE_BYTES,
    Event,
    LineBuffer,
    Malformed,
    Ready,
    command_bytes,
    parse_line,
)
from ccpp_tui.robot.recording import Record, Recorder, RecordingError, read_recording

#: Most batches a second handed to ``on_lines``; a display needs no more.
FLUSH_HZ = 30
#: The serial read timeout, and so the longest a stop or a request waits.
READ_TIMEOUT = 0.1
#: Opening a serial port resets most Arduinos (DTR); commands wait for the
#: firmware's READY, or this long, so the boot loader does not eat them.
BOOT_SECONDS = 2.0
#: Reconnect back-off: first delay, doubling up to the cap.
RETRY_FIRST = 0.25
RETRY_MAX = 5.0
DEFAULT_BAUD = 115200

LineDecoder = Callable[[str], Iterable[str]]

#: ``--decode`` names: ``"module:factory"`` of a :data:`LineDecoder`.
LINE_DECODERS: dict[str, str] = {
    "simavr": "ccpp_tui.robot.simavr:SimavrDecoder",
}


class LinkError(Exception):
    """The link cannot be opened or went away; ``permanent`` means retrying will not help."""

    def __init__(self, message: str, permanent: bool = False) -> None:
        super().__init__(message)
        self.message = message
        self.permanent = permanent


class SourceEnded(Exception):
    """The feed has ended for good: a replay ran out or a command exited."""


@dataclass(frozen=True, slots=True)
class Sent:
    """A command the host sent to the robot (``FeedLine.line`` is the command)."""


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """A line about the feed rather than from the robot, e.g. a command's stderr."""


@dataclass(frozen=True, slots=True)
class FeedLine:
    """One line of the log: ``t`` seconds since the link started."""

    t: float
    line: str
    event: Event | Sent | Diagnostic

    @property
    def from_robot(self) -> bool:
        return not isinstance(self.event, Sent | Diagnostic)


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


class ByteSource(Protocol):
    """One open connection to the robot."""

    #: True if opening it reboots the robot (DTR), so commands wait for READY.
    resets_on_open: bool

    def read(self, wait: float) -> bytes:
        """Bytes that have arrived, waiting up to ``wait`` s for some; ``b""`` if none.

        Raises :class:`LinkError` when the connection is lost and
        :class:`SourceEnded` when the feed is over.
        """

    def write(self, data: bytes) -> None: ...

    def diagnostics(self) -> list[str]:
        """Lines about the feed gathered since the last call (not robot lines)."""

    def close(self) -> None: ...


class SourceSpec(Protocol):
    """How to open a source; ``reconnects`` says whether a lost one is retried."""

    description: str
    reconnects: bool

    def open(self) -> ByteSource: ...


# -- serial ----------------------------------------------------------------------


def open_error_message(port: str, error: Exception) -> LinkError:
    """A clear message, and whether to retry, for a port that would not open."""
    code = getattr(error, "errno", None)
    if isinstance(error, ValueError):
        return LinkError(f"{port}: {error}", permanent=True)
    if code == errno.EACCES:
        return LinkError(
            f"permission denied for {port}: add your user to the dialout group "
            "(sudo usermod -aG dialout $USER), then log out and in again",
            permanent=True,
        )
    if code in (errno.EBUSY, errno.EAGAIN):
        return LinkError(
            f"{port} is busy: another program has it open "
            "(an Arduino IDE serial monitor, screen, minicom, another ccpp-tui?)"
        )
    if code in (errno.ENOENT, errno.ENODEV, errno.ENXIO):
        return LinkError(
            f"no device at {port}: is the robot plugged in? (ccpp-tui ports lists ports)"
        )
    return LinkError(f"cannot open {port}: {error}")


class SerialSource:
    """An open pyserial port (any URL kind) as a byte source."""

    def __init__(self, port: serial.SerialBase, resets_on_open: bool) -> None:
        self._port = port
        self.resets_on_open = resets_on_open

    def read(self, wait: float) -> bytes:
        port = self._port
        try:
            waiting = port.in_waiting
            if waiting:
                return port.read(waiting)
            if wait >= READ_TIMEOUT:
                data = port.read(1)  # blocks up to the port's timeout
                waiting = port.in_waiting if data else 0
                return data + port.read(waiting) if waiting else data
            # Shorter than the port's timeout: a batch is due soon.
            time.sleep(wait)
            waiting = port.in_waiting
            return port.read(waiting) if waiting else b""
        except (serial.SerialException, OSError) as error:
            raise LinkError(f"the device went away ({error})") from None

    def write(self, data: bytes) -> None:
        try:
            self._port.write(data)
        except (serial.SerialException, OSError) as error:
            raise LinkError(f"the device went away ({error})") from None

    def diagnostics(self) -> list[str]:
        return []

    def close(self) -> None:
        with contextlib.suppress(serial.SerialException, OSError):
            self._port.close()


@dataclass(frozen=True)
class SerialSpec:
    """A serial device path or pyserial URL at a baud rate."""

    url: str
    baudrate: int = DEFAULT_BAUD
    reconnects: bool = True

    @property
    def description(self) -> str:
        return f"{self.url} at {self.baudrate} baud"

    def open(self) -> ByteSource:
        try:
            port = serial.serial_for_url(
                self.url, baudrate=self.baudrate, timeout=READ_TIMEOUT, exclusive=True
            )
        except (serial.SerialException, OSError, ValueError) as error:
            raise open_error_message(self.url, error) from None
        # Only a real device has a DTR line wired to the board's reset.
        return SerialSource(port, resets_on_open="://" not in self.url)


# -- a command's output ----------------------------------------------------------------


class _ExecSource:
    resets_on_open = False

    def __init__(self, command: str, stderr_is_feed: bool) -> None:
        self._stderr_is_feed = stderr_is_feed
        try:
            self._process = subprocess.Popen(
                ["/bin/sh", "-c", command],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                bufsize=0,
                # Its own process group, so close() ends the whole pipeline.
                start_new_session=True,
            )
        except OSError as error:
            raise LinkError(f"cannot run {command!r}: {error.strerror}", permanent=True) from None
        assert self._process.stdout is not None and self._process.stderr is not None
        self._out: int | None = self._process.stdout.fileno()
        self._err: int | None = self._process.stderr.fileno()
        self._err_deadline = 0.0
        self._err_lines = LineBuffer()
        # With both streams as the feed, each is framed on its own and whole
        # lines are passed on, so one stream never splits the other's line.
        self._out_lines = LineBuffer() if stderr_is_feed else None
        self._notes: list[str] = []

    def read(self, wait: float) -> bytes:
        if self._out is None and (self._err is None or time.monotonic() > self._err_deadline):
            raise self._ended()
        fds = [fd for fd in (self._out, self._err) if fd is not None]
        ready, _, _ = select.select(fds, [], [], wait)
        feed = b""
        for fd in ready:
            chunk = os.read(fd, 65536)
            if fd == self._err:
                if not chunk:
                    self._err = None
                    chunk = b"\n" if self._err_lines.pending else b""  # its last line
                framed = self._err_lines.feed(chunk)
                if self._stderr_is_feed:
                    feed += _whole_lines(framed)
                else:
                    self._notes.extend(text for text, _cut in framed)
            else:
                if not chunk:
                    self._out = None
                    # The process is going: give its standard error a moment to drain.
                    self._err_deadline = time.monotonic() + 1.0
                    if self._out_lines is None or not self._out_lines.pending:
                        continue
                    chunk = b"\n"  # its last line
                if self._out_lines is None:
                    feed += chunk
                else:
                    feed += _whole_lines(self._out_lines.feed(chunk))
        return feed

    def _ended(self) -> SourceEnded:
        try:
            status = self._process.wait(timeout=2)
        except subprocess.TimeoutExpired:
            return SourceEnded("the command closed its output")
        return SourceEnded(f"the command exited with status {status}")

    def write(self, data: bytes) -> None:
        stdin = self._process.stdin
        if stdin is None:
            return
        try:
            stdin.write(data)
        except (BrokenPipeError, ValueError):
            # A command that does not read its input (a plain emulator) is fine.
            self._notes.append(f"the command does not take input; {data.strip()!r} not sent")
            self._process.stdin = None

    def diagnostics(self) -> list[str]:
        notes, self._notes = self._notes, []
        return notes

    def close(self) -> None:
        process = self._process
        if process.poll() is None:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(process.pid, signal.SIGTERM)
            try:
                process.wait(timeout=1)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        for stream in (process.stdin, process.stdout, process.stderr):
            if stream is not None:
                with contextlib.suppress(OSError):
                    stream.close()


def _whole_lines(framed: list[tuple[str, bool]]) -> bytes:
    return b"".join(text.encode("utf-8") + b"\n" for text, _cut in framed)


@dataclass(frozen=True)
class ExecSpec:
    """A shell command whose standard output (and optionally error) is the robot's feed."""

    command: str
    stderr_is_feed: bool = False
    reconnects: bool = False

    @property
    def description(self) -> str:
        return f"command {self.command!r}"

    def open(self) -> ByteSource:
        return _ExecSource(self.command, self.stderr_is_feed)


# -- replay -----------------------------------------------------------------------


class _ReplaySource:
    resets_on_open = False
    #: most records handed over per read, so a fast replay stays stoppable
    CHUNK = 2000

    def __init__(self, records: list[Record], speed: float) -> None:
        self._records = records
        self._speed = speed
        self._next = 0
        first = records[0].t if records else 0.0
        self._origin = time.monotonic() - first / speed
        self._paused_at: float | None = None

    def _clock(self) -> float:
        """Where playback is, in recording seconds."""
        now = self._paused_at if self._paused_at is not None else time.monotonic()
        return (now - self._origin) * self._speed

    def read(self, wait: float) -> bytes:
        records = self._records
        if self._next >= len(records):
            raise SourceEnded("the replay is finished")
        ahead = (records[self._next].t - self._clock()) / self._speed
        if self._paused_at is not None or ahead > 0:
            time.sleep(wait if self._paused_at is not None else min(wait, ahead))
        clock = self._clock()
        first = self._next
        last = min(len(records), first + self.CHUNK)
        end = first
        while end < last and records[end].t <= clock:
            end += 1
        self._next = end
        return "".join(record.line + "\n" for record in records[first:end]).encode()

    def write(self, data: bytes) -> None:
        for command in data.decode("ascii", errors="replace").split():
            if command == "PAUSE" and self._paused_at is None:
                self._paused_at = time.monotonic()
            elif command == "RESUME" and self._paused_at is not None:
                self._origin += time.monotonic() - self._paused_at
                self._paused_at = None
            elif command == "STOP":
                self._next = len(self._records)

    def diagnostics(self) -> list[str]:
        return []

    def close(self) -> None:
        pass


@dataclass(frozen=True)
class ReplaySpec:
    """A recording played back ``speed`` times as fast as it was recorded."""

    path: str
    speed: float = 1.0
    reconnects: bool = False

    @property
    def description(self) -> str:
        return f"replay of {self.path} at {self.speed:g}x"

    def open(self) -> ByteSource:
        if not self.speed > 0:
            raise LinkError(f"replay speed must be above 0, got {self.speed}", permanent=True)
        try:
            records = read_recording(self.path)
        except RecordingError as error:
            raise LinkError(str(error), permanent=True) from None
        return _ReplaySource(records, self.speed)


@dataclass(frozen=True, slots=True)
class PortInfo:
    device: str
    description: str
    hwid: str


def list_ports() -> list[PortInfo]:
    """The serial ports the system knows, by device name (``serial.tools.list_ports``)."""
    from serial.tools import list_ports as tools

    found = [
        PortInfo(p.device, p.description if p.description != "n/a" else "", p.hwid or "")
        for p in tools.comports()
    ]
    return sorted(found, key=lambda p: p.device)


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
    malformed.  ``retry_for`` is how long to keep retrying a lost or missing
    device before giving up (``None``: for ever).  Lines the robot sent are
    written to ``recorder``; its owner closes it once ``run()`` has returned,
    so one recording can span several links (a new connection in the app).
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
    ) -> None:
        self.spec = spec
        self.size = size
        self._on_lines = on_lines
        self._on_status = on_status
        self._decoder = decoder
        self._recorder = recorder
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
        """Read until stopped or the feed ends for good; return the final status."""
        try:
            return self._run()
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

    def _pump(self, source: ByteSource) -> None:
        """Read one connection until a stop or request; raises when it is lost or ends."""
        lines = LineBuffer(self._max_line)
        opened = time.monotonic()
        booted = not source.resets_on_open
        self._commands.clear()
        try:
            while not self._stop.is_set() and self._request is None:
                now = time.monotonic()
                if self._commands and (booted or now - opened >= BOOT_SECONDS):
                    self._send_queued(source, now)
                wait = max(0.0, self._next_flush - now) if self._pending else READ_TIMEOUT
                data = source.read(min(wait, READ_TIMEOUT))
                now = time.monotonic()
                if data:
                    booted = self._take(lines.feed(data), now) or booted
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

    def _take(self, framed: list[tuple[str, bool]], now: float) -> bool:
        """Parse framed lines into the pending batch; True if one was READY."""
        t = now - self._t0
        size = self.size
        decoder = self._decoder
        pending = self._pending
        ready = False
        for text, cut in framed:
            for line in decoder(text) if decoder is not None else (text,):
                if cut:
                    event: Event = Malformed(f"line longer than {self._max_line} bytes, cut")
                else:
                    event = parse_line(line, size)
                    ready = ready or isinstance(event, Ready)
                pending.append(FeedLine(t, line, event))
                self.lines += 1
        return ready

    def _send_queued(self, source: ByteSource, now: float) -> None:
        while self._commands:
            command = self._commands.popleft()
            source.write(command_bytes(command))
            self._pending.append(FeedLine(now - self._t0, command, Sent()))

    def _flush(self) -> None:
        if not self._pending:
            return
        batch, self._pending = self._pending, []
        if self._recorder is not None:
            self._recorder.write([Record(item.t, item.line) for item in batch if item.from_robot])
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
