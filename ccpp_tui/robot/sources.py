"""The byte sources a :class:`~ccpp_tui.robot.link.RobotLink` reads a robot through.

Each spec's ``open()`` gives a fresh connection, a :class:`ByteSource`:

* :class:`SerialSpec`: a device path or a pyserial URL of one of the kinds
  in :data:`PORT_SCHEMES` (``loop://``, ``socket://host:port``,
  ``rfc2217://host:port``, ``hwgrep://pattern``), opened with
  ``serial_for_url(url, baudrate, timeout=0.1, exclusive=True)``.  Other
  pyserial handlers (``spy://``, ``alt://``, ...) are refused: ``spy://``
  writes a log file its URL names.  A lost
  device is retried with back-off; coverage state lives with the caller, so
  nothing is lost while it is away.
* :class:`ExecSpec`: a shell command whose standard output is the robot's
  feed (an emulator, ``socat``, ``ssh robot cat /dev/ttyUSB0``).  Commands
  sent to the robot go to its standard input; its standard error is shown in
  the log as diagnostic lines, never parsed, unless ``stderr_is_feed`` makes
  both streams the feed (simavr prints the UART on standard error); the two
  are then interleaved a whole line at a time, never mid-line.  When it
  exits, the feed has ended.
* :class:`ReplaySpec`: a recording (see :mod:`ccpp_tui.robot.recording`),
  played back at its own pace times ``speed``.  ``PAUSE``, ``RESUME`` and
  ``STOP`` pause, resume and end the playback, as they would the robot.  A
  replay is a :class:`LineSource`: it hands over the recorded lines as the
  live reader framed them, a cut line still cut, read from the file as they
  are due.

:func:`list_ports` lists the serial ports the system knows.
"""

from __future__ import annotations

import contextlib
import errno
import os
import select
import signal
import subprocess
import time
import urllib.parse
from collections.abc import Generator
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import serial

from ccpp_tui.robot.checked import unframe
from ccpp_tui.robot.protocol import LineBuffer
from ccpp_tui.robot.recording import Record, RecordingError, iter_recording

#: The serial read timeout, and so the longest a stop or a request waits.
READ_TIMEOUT = 0.1
#: Most bytes a socket read takes at once.
READ_CHUNK = 1 << 16
DEFAULT_BAUD = 115200


class LinkError(Exception):
    """The link cannot be opened or went away; ``permanent`` means retrying will not help."""

    def __init__(self, message: str, permanent: bool = False) -> None:
        super().__init__(message)
        self.message = message
        self.permanent = permanent


class SourceEnded(Exception):
    """The feed has ended for good: a replay ran out or a command exited."""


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


@runtime_checkable
class LineSource(Protocol):
    """One open source that hands over whole lines, already framed (a replay)."""

    resets_on_open: bool

    def read_lines(self, wait: float) -> list[tuple[str, bool]]:
        """Lines due, as ``(text, cut)`` pairs as :class:`LineBuffer` frames them.

        Waits up to ``wait`` s for some; raises as :meth:`ByteSource.read` does.
        """

    def write(self, data: bytes) -> None: ...

    def diagnostics(self) -> list[str]: ...

    def close(self) -> None: ...


class SourceSpec(Protocol):
    """How to open a source; ``reconnects`` says whether a lost one is retried."""

    @property
    def description(self) -> str: ...

    @property
    def reconnects(self) -> bool: ...

    def open(self) -> ByteSource | LineSource: ...


# -- serial ----------------------------------------------------------------------


def open_error_message(port: str, error: Exception) -> LinkError:
    """A clear message, and whether to retry, for a port that would not open."""
    code = getattr(error, "errno", None)
    if isinstance(error, ValueError):
        return LinkError(f"{port}: {error}", permanent=True)
    if isinstance(error, KeyError):  # pyserial's loop:// and socket:// on an unknown option
        return LinkError(f"{port}: invalid URL option {error}", permanent=True)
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
            data: bytes
            if waiting:
                data = port.read(waiting)
                return data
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


class SocketSource(SerialSource):
    """A ``socket://`` port, opened with no timeout: pyserial's ``in_waiting`` there says
    only whether a byte is waiting (0 or 1), so the source waits on the socket itself and
    then takes all that is there in one read."""

    def read(self, wait: float) -> bytes:
        port = self._port
        try:
            ready, _, _ = select.select([port.fileno()], [], [], wait)
            data: bytes = port.read(READ_CHUNK) if ready else b""
            return data
        except (serial.SerialException, OSError) as error:
            raise LinkError(f"the device went away ({error})") from None


#: The pyserial URL schemes a port may be (besides a device path), as the docs list them.
PORT_SCHEMES = ("loop", "socket", "rfc2217", "hwgrep")
PORT_KINDS = "a device path, loop://, socket://HOST:PORT, rfc2217://HOST:PORT or hwgrep://PATTERN"


class PortError(ValueError):
    """A ``--port`` that can never be opened; ``found`` says what it is."""

    def __init__(self, found: str) -> None:
        super().__init__(f"{found}; expected {PORT_KINDS}")
        self.found = found


def check_port(port: str) -> str:
    """``port`` if it is a device path or a URL of a kind in :data:`PORT_SCHEMES`.

    Raises :class:`PortError` (a ``ValueError``) saying what is accepted.  pyserial takes anything
    with ``://`` as a URL, its scheme in any case, so this does too.
    """
    if not port.strip():
        raise PortError("an empty port")
    scheme, is_url, _ = port.partition("://")
    if is_url and scheme.lower() not in PORT_SCHEMES:
        raise PortError(f"a {scheme[:20]!r} URL")
    if is_url and scheme.lower() in ("socket", "rfc2217") and not _has_host_and_port(port):
        # pyserial would fail on every retry, once with a TypeError of its own.
        raise PortError(f"a {scheme.lower()}:// URL without HOST:PORT")
    if not is_url and (os.path.isdir(port) or os.path.isfile(port)):
        # A device may appear later, so a missing path is waited for; these never become one.
        kind = "a directory" if os.path.isdir(port) else "a regular file"
        raise PortError(f"{kind}, not a serial device")
    return port


def _has_host_and_port(url: str) -> bool:
    """Whether ``url`` names a host and a port number from 0 to 65535."""
    try:
        parts = urllib.parse.urlsplit(url)
        return bool(parts.hostname) and parts.port is not None
    except ValueError:  # an invalid IPv6 address, a port out of range or not a number
        return False


@dataclass(frozen=True)
class SerialSpec:
    """A serial device path or pyserial URL at a baud rate; ``ValueError`` for another URL kind."""

    url: str
    baudrate: int = DEFAULT_BAUD
    reconnects: bool = True

    def __post_init__(self) -> None:
        check_port(self.url)

    @property
    def description(self) -> str:
        return f"{self.url} at {self.baudrate} baud"

    def open(self) -> ByteSource:
        socket = self.url.lower().startswith("socket://")
        try:
            port = serial.serial_for_url(
                self.url,
                baudrate=self.baudrate,
                timeout=0 if socket else READ_TIMEOUT,
                exclusive=True,
            )
        except (serial.SerialException, OSError, ValueError, KeyError) as error:
            raise open_error_message(self.url, error) from None
        if socket:
            return SocketSource(port, resets_on_open=False)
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
    #: most lines handed over per read, so a fast replay stays stoppable
    CHUNK = 2000

    def __init__(
        self, first: Record | None, rest: Generator[Record, None, None], speed: float
    ) -> None:
        self._next = first
        self._records = rest
        self._speed = speed
        # A bad record ahead: raised once the lines before it are handed over.
        self._error: str | None = None
        self._origin = time.monotonic() - (first.t if first is not None else 0.0) / speed
        self._paused_at: float | None = None

    def _advance(self) -> Record | None:
        try:
            return next(self._records, None)
        except RecordingError as error:
            self._error = str(error)
            return None

    def _clock(self) -> float:
        """Where playback is, in recording seconds."""
        now = self._paused_at if self._paused_at is not None else time.monotonic()
        return (now - self._origin) * self._speed

    def read_lines(self, wait: float) -> list[tuple[str, bool]]:
        if self._next is None:
            if self._error is not None:
                raise LinkError(self._error, permanent=True)
            raise SourceEnded("the replay is finished")
        ahead = (self._next.t - self._clock()) / self._speed
        if self._paused_at is not None or ahead > 0:
            time.sleep(wait if self._paused_at is not None else min(wait, ahead))
        clock = self._clock()
        lines: list[tuple[str, bool]] = []
        record: Record | None = self._next
        while record is not None and record.t <= clock and len(lines) < self.CHUNK:
            lines.append((record.line, record.cut))
            record = self._advance()
        self._next = record
        return lines

    def write(self, data: bytes) -> None:
        for word in data.decode("ascii", errors="replace").split():
            # A version-2 host sends them checked, $PAUSE,7*HH; its other lines mean nothing here.
            body = unframe(word)
            command = word if body is None else body.split(",")[0]
            if command == "PAUSE" and self._paused_at is None:
                self._paused_at = time.monotonic()
            elif command == "RESUME" and self._paused_at is not None:
                self._origin += time.monotonic() - self._paused_at
                self._paused_at = None
            elif command == "STOP":
                self._next = None
                self._error = None
                self._records.close()

    def diagnostics(self) -> list[str]:
        return []

    def close(self) -> None:
        self._records.close()


@dataclass(frozen=True)
class ReplaySpec:
    """A recording played back ``speed`` times as fast as it was recorded."""

    path: str
    speed: float = 1.0
    reconnects: bool = False

    @property
    def description(self) -> str:
        return f"replay of {self.path} at {self.speed:g}x"

    def open(self) -> LineSource:
        if not self.speed > 0:
            raise LinkError(f"replay speed must be above 0, got {self.speed}", permanent=True)
        records = iter_recording(self.path)
        try:
            first = next(records, None)
        except RecordingError as error:
            raise LinkError(str(error), permanent=True) from None
        return _ReplaySource(first, records, self.speed)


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
