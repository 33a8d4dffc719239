"""Recordings of a robot's feed: JSON Lines, one received line per record.

The first record is a header, then one record per line the robot sent::

    {"format": "ccpp-tui recording", "version": 1, "started": "2026-...Z", "source": "/dev/ttyACM0"}
    {"t": 0.000, "line": "READY"}
    {"t": 0.105, "line": "POS,0,0"}
    {"t": 0.210, "line": "POS,0,1 and 4 KB of junk...", "cut": true}

``t`` is seconds since the recording started.  Lines are stored as the
protocol parser saw them (after any per-line decoding, such as simavr's), so
a replay needs no decoder and goes through exactly the same parsing and
coverage code as the live run.  A line the reader cut for being longer than
:data:`~ccpp_tui.robot.protocol.MAX_LINE_BYTES` is stored as the head it
kept, with ``"cut": true``, so the replay sees it malformed too.

**Never losing a good file.**  A recording is written to ``FILE.partial``
and flushed after every batch, then renamed to ``FILE`` when it is closed: a
crash leaves the ``.partial`` file with everything up to the last batch.
``FILE`` is replaced only by a recording of at least one line; a run that
recorded nothing leaves it as it was.  :func:`check_target` refuses, before
a run starts, a target that is a folder or a special file, and (unless
forced) one that is the map or an existing file that is not a recording.
A target that is a symbolic link is written through: its target is replaced.

**A full disk** does not stop the run: :meth:`Recorder.write` says once why
the recording stopped, keeps the lines that fitted (cut back to the last
whole record) and records no more.

**Reading** streams the file a line at a time (:func:`iter_recording`), each
line at most :data:`MAX_RECORD_BYTES`, so a recording of any length replays
in constant memory and ``/dev/zero`` is refused at its first line.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import math
import os
import stat
from collections.abc import Generator, Iterable
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from ccpp_tui.errors import InputError, printable
from ccpp_tui.files import what_failed
from ccpp_tui.robot.protocol import MAX_LINE_BYTES, visible

FORMAT = "ccpp-tui recording"
#: a fleet's recording (:mod:`ccpp_tui.robot.fleet_recording`)
FLEET_FORMAT = "ccpp-tui fleet recording"
VERSION = 1
#: Longest line of a recording file, in bytes.  A received line holds at most
#: MAX_LINE_BYTES bytes, which JSON writes as up to six characters each
#: (``\\u001b``); the rest of a record is its time and keys.
MAX_RECORD_BYTES = 6 * MAX_LINE_BYTES + 1024
#: Latest ``t`` a record may have (about 31 years): a later one would make a
#: replay wait for ever.
MAX_SECONDS = 1e9


class RecordingError(Exception):
    """A recording that cannot be read or written; the message says where and why.

    ``found`` is the why alone (``no such folder``), for a one-line error naming the file.
    """

    def __init__(self, message: str, found: str | None = None) -> None:
        super().__init__(message)
        self.found = message if found is None else found


#: What a recording that cannot be replayed was expected to be.
EXPECTED_RECORDING = "a recording made with --record"


class BadRecording(RecordingError):
    """A recording that cannot be read: its file, the line (``None`` for the whole file), what
    was found and what was expected, said as every bad input is (``FILE:LINE: found ...,
    expected ...``)."""

    def __init__(
        self, source: Path, line: int | None, found: str, expected: str = EXPECTED_RECORDING
    ) -> None:
        where = str(source) if line is None else f"{source}:{line}"
        super().__init__(printable(f"{where}: found {found}, expected {expected}"), found)
        self.source = str(source)
        self.line = line
        self.expected = expected


@dataclass(frozen=True, slots=True)
class Record:
    t: float
    line: str
    #: the line was longer than the reader keeps; ``line`` is the head it kept
    cut: bool = False


# -- writing -------------------------------------------------------------------------


def check_target(
    path: str | os.PathLike[str], *, force: bool = False, keep: Iterable[str] = ()
) -> None:
    """Refuse a ``--record`` target that recording to would lose something.

    Always refused: a folder and a special file (a device, a FIFO, a socket).
    Refused unless ``force``: one of the files in ``keep`` (the map being
    monitored) and an existing file that holds something other than a
    recording.  An empty file or a missing one is fine.  Raises
    :class:`~ccpp_tui.errors.InputError`.
    """
    target = Path(os.path.realpath(path))
    try:
        info = target.stat()
    except FileNotFoundError:
        return
    except OSError as error:
        raise InputError(str(path), (error.strerror or str(error)).lower(), "a file") from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError(str(path), "a folder", "a file to record to (a name in the folder)")
    if not stat.S_ISREG(info.st_mode):
        raise InputError(str(path), "a special file", "a regular file to record to")
    if force:
        return
    for other in keep:
        with contextlib.suppress(OSError):
            if os.path.samefile(target, other):
                raise InputError(
                    str(path), "the map", "another file to record to (--force replaces the map)"
                )
    if info.st_size and not _is_recording(target):
        raise InputError(
            str(path),
            "a file that is not a recording",
            "a new file or an old recording (--force replaces it)",
        )


def _is_recording(path: Path) -> bool:
    """Whether the file's first line is a recording's header or record."""
    try:
        with open(path, "rb") as file:
            first = file.readline(MAX_RECORD_BYTES + 1)
        item = json.loads(first)
    except (OSError, ValueError):
        return False
    if not isinstance(item, dict):
        return False
    return item.get("format") in (FORMAT, FLEET_FORMAT) or {"t", "line"} <= item.keys()


class Recorder:
    """Write received lines to a recording as they arrive; see the module docstring."""

    def __init__(
        self,
        path: str | os.PathLike[str],
        source: str,
        header: dict[str, object] | None = None,
    ) -> None:
        """``header``: another kind of recording's header (a fleet's), in place of one robot's."""
        self.path = Path(path)
        # Through a symbolic link: the file it names is the one replaced.
        self._target = Path(os.path.realpath(path))
        self._partial = self._target.with_name(self._target.name + ".partial")
        if header is None:
            header = {"format": FORMAT, "version": VERSION, "source": source}
        header = {
            **header,
            "started": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        }
        fd = self._open_locked()
        self._fd: int | None = fd
        #: bytes written to the file so far
        self._written = 0
        #: records written
        self.count = 0
        #: why the recording stopped early, if it did
        self.error: str | None = None
        self._append((json.dumps(header) + "\n").encode())
        if self.error is not None:
            self._abandon()
            raise RecordingError(f"cannot write recording {self.path}: {self.error}", self.error)

    def _open_locked(self) -> int:
        """``FILE.partial``, opened empty and locked: no other run records to the same file.

        It is truncated only once locked, so a second run never empties the
        first's recording; and the lock is checked to be on the file that
        still bears the name, not one a run that just finished renamed.
        """
        while True:
            try:
                # O_NOFOLLOW: a stray link named FILE.partial is not written through.
                fd = os.open(self._partial, os.O_WRONLY | os.O_CREAT | os.O_NOFOLLOW, 0o666)
            except OSError as error:
                found = what_failed(error)
                raise RecordingError(
                    f"cannot write recording {self.path}: {found}", found
                ) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                found = f"being recorded by another run (into {self._partial.name})"
                raise RecordingError(
                    f"cannot write recording {self.path}: it is {found}", found
                ) from None
            try:
                named = os.stat(self._partial, follow_symlinks=False).st_ino
            except FileNotFoundError:
                named = None  # renamed or removed by the run that held it: open the name again
            if named == os.fstat(fd).st_ino:
                os.ftruncate(fd, 0)
                return fd
            os.close(fd)

    def write(self, records: list[Record]) -> str | None:
        """Append ``records``; ``None``, or (once) the message saying why recording stopped.

        The file is written unbuffered, so each batch is on disk (in the
        page cache) when this returns.  A failed write (a full disk) keeps
        the records that were written whole, cuts off the one it broke, and
        stops the recording; the caller goes on without it.
        """
        return self.write_json([_record_json(record) for record in records])

    def write_json(self, items: list[str]) -> str | None:
        """Append ``items``, a JSON object each; what :meth:`write` returns."""
        if self._fd is None or self.error is not None or not items:
            return None
        # backslashreplace: a lone surrogate (a replayed recording may hold one)
        # becomes the JSON escape \udXXX it came from, so the file stays UTF-8.
        lines = [(item + "\n").encode("utf-8", errors="backslashreplace") for item in items]
        written = self._append(b"".join(lines))
        whole = 0
        for line in lines:
            if written < len(line):
                break
            written -= len(line)
            whole += 1
        self.count += whole
        if self.error is None:
            return None
        with contextlib.suppress(OSError):
            os.ftruncate(self._fd, self._written - written)  # no half record at the end
        return (
            f"recording to {self.path} stopped after {self.count} lines: {self.error}; "
            "the run goes on"
        )

    def _append(self, data: bytes) -> int:
        """Write ``data``; the bytes written (all, unless :attr:`error` now says why not)."""
        assert self._fd is not None
        view = memoryview(data)
        try:
            while view:
                view = view[os.write(self._fd, view) :]
        except OSError as error:
            self.error = (error.strerror or str(error)).lower()
        written = len(data) - len(view)
        self._written += written
        return written

    def close(self) -> str | None:
        """Finish the recording: fsync it and rename it over ``FILE``.

        A recording of no lines is thrown away and ``FILE`` left as it was.
        Returns a message when the user should hear of it (nothing recorded,
        or the recording could not be saved), else ``None``.
        """
        if self._fd is None:
            return None
        if self.count == 0:
            self._abandon()
            if self.error is not None:
                return None  # said when the recording stopped
            return f"nothing was recorded; {self.path} is left as it was"
        fd, self._fd = self._fd, None
        try:
            try:
                os.fsync(fd)
                # Renamed while locked, so no other run takes FILE.partial half way.
                os.replace(self._partial, self._target)
            finally:
                os.close(fd)
        except OSError as error:
            return (
                f"recording not saved to {self.path}: {(error.strerror or str(error)).lower()}"
                f" (what was recorded is in {self._partial})"
            )
        return None

    def _abandon(self) -> None:
        # Removed while locked: another run's FILE.partial is never the one removed.
        with contextlib.suppress(OSError):
            os.unlink(self._partial)
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def _record_json(record: Record) -> str:
    item: dict[str, object] = {"t": round(record.t, 4), "line": record.line}
    if record.cut:
        item["cut"] = True
    return json.dumps(item, ensure_ascii=False)


# -- reading -------------------------------------------------------------------------


def iter_recording(path: str | os.PathLike[str]) -> Generator[Record, None, None]:
    """The records of a recording, read a line at a time.

    Raises :class:`BadRecording` naming the file and the line at the first
    problem: not a regular file, a line longer than :data:`MAX_RECORD_BYTES`,
    not UTF-8, not a record, a time that is not a finite number of seconds
    or that goes back.
    """
    source = Path(path)
    try:
        file = open(source, "rb")  # noqa: SIM115 (closed below, also when abandoned)
        kind = os.fstat(file.fileno()).st_mode
    except FileNotFoundError:
        raise BadRecording(source, None, "no such file") from None
    except IsADirectoryError:
        raise BadRecording(source, None, "a directory") from None
    except OSError as error:
        raise BadRecording(source, None, (error.strerror or str(error)).lower()) from None
    with file:
        if not stat.S_ISREG(kind):
            raise BadRecording(source, None, "a special file (not a regular file)")
        last_t = 0.0
        number = 0
        while True:
            try:
                raw = file.readline(MAX_RECORD_BYTES + 1)
            except OSError as error:
                found = f"a read error ({(error.strerror or str(error)).lower()})"
                raise BadRecording(source, number + 1, found) from None
            if not raw:
                return
            number += 1
            if len(raw) > MAX_RECORD_BYTES:
                raise BadRecording(source, number, f"a line longer than {MAX_RECORD_BYTES} bytes")
            record = _parse_record(raw, source, number)
            if record is None:
                continue
            if record.t < last_t:
                raise BadRecording(
                    source,
                    number,
                    f"time {record.t} going back from {last_t}",
                    "times that never go back, as in a recording made with --record",
                )
            last_t = record.t
            yield record


def _parse_record(raw: bytes, source: Path, number: int) -> Record | None:
    """Line ``number``'s record; ``None`` for a blank line or the header."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise BadRecording(source, number, "bytes that are not UTF-8 text") from None
    if not text.strip():
        return None
    try:
        item = json.loads(text)
    except (ValueError, RecursionError):  # ValueError: also a number of 5,000 digits
        raise BadRecording(source, number, "a line that is not a JSON object") from None
    if not isinstance(item, dict):
        raise BadRecording(source, number, "a line that is not a JSON object")
    if number == 1 and item.get("format") == FORMAT:
        if item.get("version") != VERSION:
            raise BadRecording(
                source,
                number,
                f"recording version {visible(repr(item.get('version')))[:60]}",
                f"version {VERSION}, {EXPECTED_RECORDING}",
            )
        return None
    t = item.get("t")
    line = item.get("line")
    cut = item.get("cut", False)
    if (
        not isinstance(t, int | float)
        or isinstance(t, bool)
        or not isinstance(line, str)
        or not isinstance(cut, bool)
    ):
        raise BadRecording(
            source,
            number,
            visible(text.strip()[:60]),
            '{"t": seconds, "line": text}, a record of ' + EXPECTED_RECORDING,
        )
    # json reads NaN, Infinity and 1e999 (inf); a replay would spin or wait for ever on them.
    seconds = float(t) if abs(t) <= MAX_SECONDS else math.inf
    if not (math.isfinite(seconds) and seconds >= 0):
        raise BadRecording(
            source,
            number,
            f"time {json.dumps(t)[:30]}",
            f"a number of seconds from 0 to {MAX_SECONDS:g}",
        )
    return Record(seconds, line, cut)
