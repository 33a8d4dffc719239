"""Recordings of a robot's feed: JSON Lines, one received line per record.

The first record is a header, then one record per line the robot sent::

    {"format": "ccpp-tui recording", "version": 1, "started": "2026-...Z", "source": "/dev/ttyACM0"}
    {"t": 0.000, "line": "READY"}
    {"t": 0.105, "line": "POS,0,0"}

``t`` is seconds since the recording started.  Lines are stored as the
protocol parser saw them (after any per-line decoding, such as simavr's), so
a replay needs no decoder and goes through exactly the same parsing and
coverage code as the live run.

A recording is written to ``FILE.partial`` and flushed after every batch,
then renamed to ``FILE`` when it is closed: a crash leaves the
``.partial`` file with everything up to the last batch, and an existing
``FILE`` is only replaced by a complete recording.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import IO

FORMAT = "ccpp-tui recording"
VERSION = 1


class RecordingError(Exception):
    """A recording that cannot be read or written; the message says where and why."""


@dataclass(frozen=True, slots=True)
class Record:
    t: float
    line: str


class Recorder:
    """Write received lines to a recording as they arrive."""

    def __init__(self, path: str | os.PathLike[str], source: str) -> None:
        self.path = Path(path)
        self._partial = self.path.with_name(self.path.name + ".partial")
        try:
            self._file: IO[str] | None = open(self._partial, "w", encoding="utf-8")  # noqa: SIM115
        except OSError as error:
            raise RecordingError(f"cannot write recording {self.path}: {error.strerror}") from None
        header = {
            "format": FORMAT,
            "version": VERSION,
            "started": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "source": source,
        }
        self._file.write(json.dumps(header) + "\n")
        self.count = 0

    def write(self, records: list[Record]) -> None:
        """Append ``records`` and flush them to the file."""
        if self._file is None or not records:
            return
        self._file.write(
            "".join(
                json.dumps({"t": round(r.t, 4), "line": r.line}, ensure_ascii=False) + "\n"
                for r in records
            )
        )
        self._file.flush()
        self.count += len(records)

    def close(self) -> None:
        """Finish the recording: fsync it and rename it into place."""
        if self._file is None:
            return
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        self._file = None
        os.replace(self._partial, self.path)


def read_recording(path: str | os.PathLike[str]) -> list[Record]:
    """Load a recording; raises :class:`RecordingError` naming the bad line."""
    source = Path(path)
    try:
        text = source.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        reason = error.strerror if isinstance(error, OSError) else "it is not UTF-8 text"
        raise RecordingError(f"cannot read recording {source}: {reason}") from None
    records: list[Record] = []
    last_t = 0.0
    # split("\n"), not splitlines(): a line may hold U+2028 and such, unescaped.
    for number, raw in enumerate(text.split("\n"), start=1):
        if not raw.strip():
            continue
        try:
            item = json.loads(raw)
        except json.JSONDecodeError:
            raise RecordingError(f"{source}:{number}: not a JSON object") from None
        if not isinstance(item, dict):
            raise RecordingError(f"{source}:{number}: not a JSON object")
        if number == 1 and item.get("format") == FORMAT:
            if item.get("version") != VERSION:
                raise RecordingError(
                    f"{source}:1: recording version {item.get('version')!r}, expected {VERSION}"
                )
            continue
        t = item.get("t")
        line = item.get("line")
        if not isinstance(t, int | float) or isinstance(t, bool) or not isinstance(line, str):
            raise RecordingError(
                f'{source}:{number}: expected {{"t": seconds, "line": text}}, got {raw[:60]}'
            )
        if t < last_t:
            raise RecordingError(f"{source}:{number}: time {t} goes back from {last_t}")
        last_t = float(t)
        records.append(Record(float(t), line))
    return records
