"""A fleet's recording: every call that changed the run, in order, replayable as the same run.

One robot's recording (:mod:`ccpp_tui.robot.recording`) keeps the lines it
sent; a replay feeds them to a new host, which answers as the first did, since
a robot's lines alone decide what its host does.  A fleet's host also decides
on the clock and on the order the robots' lines came in (who was held, when a
silent robot failed, who covered a cell first), so a fleet's recording keeps
those too: :class:`FleetJournal` takes every call into the fleet (a robot's
line, a poll between reads, a link opened or lost, the coordinator's looks
for failed robots) one at a time, reads the clock once for each, and writes
it down::

    {"format": "ccpp-tui fleet recording", "version": 1, "robots": [...], ...}
    {"t": 0.0012, "r": 1, "connected": 0.0009}
    {"t": 0.0523, "r": 2, "line": "READY,V2,1*5F", "lt": 0.0511}
    {"t": 0.1014, "r": 2, "poll": 0.1002}
    {"t": 1.7, "r": 2, "status": "retrying", "message": "disconnected, ..."}
    {"t": 1.75, "check": true}
    {"t": 13.4, "stop": true}

``t`` is the fleet's clock (seconds since the run began), ``lt`` the robot's
link's.  :class:`FleetReplay` makes the same calls again, in the same order,
on the recorded clock, so every hold, hand-over and route comes out as it
did, and the summary is the same.  A recorded fleet run takes its calls one
at a time (a replan holds up the other robots' lines for its milliseconds);
a run not recorded does not.  No Textual here.
"""

from __future__ import annotations

import hashlib
import json
import math
import threading
import time
from collections.abc import Callable, Generator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.robot.link import LinkState, LinkStatus
from ccpp_tui.robot.protocol import Event, FeedLine, Sent
from ccpp_tui.robot.recording import (
    FLEET_FORMAT,
    MAX_RECORD_BYTES,
    VERSION,
    BadRecording,
    Recorder,
)
from ccpp_tui.robot.run import LineInbox

if TYPE_CHECKING:
    from ccpp_tui.robot.fleet_feeder import FleetFeeder
    from ccpp_tui.robot.fleet_run import FleetRun

EXPECTED = "a fleet recording made with --record"
#: decimals of a second the clocks of a recorded fleet run are read to (0.1 ms)
DIGITS = 4


def map_digest(grid: Grid) -> str:
    """A short digest of the map's cells: a fleet recording replays on its own map only."""
    blocked = grid.blocked
    data = f"{grid.width}x{grid.height}:".encode() + blocked.tobytes()
    return hashlib.sha256(data).hexdigest()[:16]


@dataclass(frozen=True)
class FleetHeader:
    """What a fleet recording says of its run: enough to make the same fleet again."""

    starts: tuple[Cell, ...]
    links: tuple[str, ...]
    planner: str
    order: str
    robot_timeout: float
    map_digest: str

    def json(self) -> dict[str, object]:
        return {
            "format": FLEET_FORMAT,
            "version": VERSION,
            "robots": [
                {"start": list(start), "link": link}
                for start, link in zip(self.starts, self.links, strict=True)
            ],
            "planner": self.planner,
            "order": self.order,
            "robot_timeout": self.robot_timeout,
            "map": self.map_digest,
        }


class FleetJournal:
    """Takes a fleet's calls one at a time, on one clock, and records each; see the module.

    :meth:`clock` is the fleet's clock: the time the current call began
    (or the last one did), 0 before the first.
    """

    def __init__(self, recorder: Recorder, now: Callable[[], float] = time.monotonic) -> None:
        self.recorder = recorder
        self._now = now
        self._t0 = now()
        self._t = 0.0
        self._lock = threading.RLock()
        #: why the recording stopped, said once
        self.stopped: str | None = None

    def clock(self) -> float:
        return self._t

    def event(
        self,
        record: dict[str, object],
        call: Callable[[], Any],
        keep: Callable[[Any], bool] = lambda _result: True,
    ) -> Any:
        """Make ``call`` alone, at one time read now, and record it if ``keep(result)``."""
        with self._lock:
            self._t = max(self._t, round(self._now() - self._t0, DIGITS))
            result = call()
            if keep(result):
                item = json.dumps({"t": self._t, **record}, separators=(",", ":"))
                note = self.recorder.write_json([item])
                self.stopped = self.stopped or note
            return result


class JournaledSession:
    """A fleet robot's feeder as its link sees it, each call taken and recorded by the journal.

    The link's times are cut to :data:`DIGITS` decimals before the feeder
    sees them, so that the recording holds the very times the run used.
    """

    def __init__(self, feeder: FleetFeeder, journal: FleetJournal, number: int) -> None:
        self.feeder = feeder
        self._journal = journal
        self._number = number

    def receive(self, line: str, t: float) -> list[tuple[str, Event]]:
        t = round(t, DIGITS)
        found: list[tuple[str, Event]] = self._journal.event(
            {"r": self._number, "line": line, "lt": t}, lambda: self.feeder.receive(line, t)
        )
        return found

    def poll(self, t: float) -> list[tuple[str, Event]]:
        t = round(t, DIGITS)
        found: list[tuple[str, Event]] = self._journal.event(
            {"r": self._number, "poll": t}, lambda: self.feeder.poll(t)
        )
        return found

    def connected(self, t: float) -> None:
        t = round(t, DIGITS)
        self._journal.event({"r": self._number, "connected": t}, lambda: self.feeder.connected(t))

    def command(self, name: str, t: float) -> bool:
        t = round(t, DIGITS)
        sent: bool = self._journal.event(
            {"r": self._number, "command": name, "lt": t}, lambda: self.feeder.command(name, t)
        )
        return sent

    def outgoing(self) -> list[str]:
        return self.feeder.outgoing()


# -- reading ---------------------------------------------------------------------


def is_fleet_recording(path: str | Path) -> bool:
    """Whether the file's first line is a fleet recording's header."""
    try:
        with open(path, "rb") as file:
            first = json.loads(file.readline(MAX_RECORD_BYTES + 1))
    except (OSError, ValueError):
        return False
    return isinstance(first, dict) and first.get("format") == FLEET_FORMAT


def read_header(path: str | Path) -> FleetHeader:
    """The header of the fleet recording at ``path``, checking every record after it.

    Raises :class:`~ccpp_tui.robot.recording.BadRecording` at the first problem.
    """
    records = _records(Path(path))
    header = next(records)
    assert isinstance(header, FleetHeader)
    for _record in records:
        pass
    return header


def _records(source: Path) -> Generator[FleetHeader | dict[str, Any], None, None]:
    """The header, then each record (a dict), checked as they are read."""
    try:
        file = open(source, "rb")  # noqa: SIM115 (closed below, also when abandoned)
    except OSError as error:
        raise BadRecording(source, None, (error.strerror or str(error)).lower(), EXPECTED) from None
    with file:
        last_t = 0.0
        for number, raw in enumerate(file, start=1):
            if len(raw) > MAX_RECORD_BYTES:
                raise BadRecording(source, number, "a line too long", EXPECTED)
            try:
                item = json.loads(raw)
            except (ValueError, RecursionError):
                raise BadRecording(source, number, "a line that is not JSON", EXPECTED) from None
            if not isinstance(item, dict):
                raise BadRecording(source, number, "a line that is not a JSON object", EXPECTED)
            if number == 1:
                yield _header(item, source)
                continue
            t = item.get("t")
            if not isinstance(t, float | int) or isinstance(t, bool) or not math.isfinite(t):
                raise BadRecording(source, number, "a record without its time", EXPECTED)
            if t < last_t:
                raise BadRecording(source, number, f"time {t} going back from {last_t}", EXPECTED)
            last_t = t
            yield item


def _header(item: dict[str, Any], source: Path) -> FleetHeader:
    if item.get("format") != FLEET_FORMAT or item.get("version") != VERSION:
        raise BadRecording(source, 1, "no fleet recording's header", EXPECTED)
    try:
        robots = item["robots"]
        return FleetHeader(
            starts=tuple((int(each["start"][0]), int(each["start"][1])) for each in robots),
            links=tuple(str(each["link"]) for each in robots),
            planner=str(item["planner"]),
            order=str(item["order"]),
            robot_timeout=float(item["robot_timeout"]),
            map_digest=str(item["map"]),
        )
    except (KeyError, TypeError, ValueError, IndexError):
        raise BadRecording(source, 1, "a fleet header that lacks a field", EXPECTED) from None


# -- replaying -------------------------------------------------------------------


class ReplayClock:
    """The fleet's clock in a replay: the recorded time of the call being made."""

    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


class FleetReplay:
    """Make a fleet recording's calls again, ``speed`` times as fast as they were made.

    The fleet must be made with :attr:`clock` as its clock, from the
    recording's header.  Each robot's lines (and the host's answers, sent
    nowhere) go to its inbox, as its link's would, and its link's statuses;
    when the recording ends, each robot's link ends.
    """

    def __init__(self, path: str | Path, speed: float = 1.0) -> None:
        self.path = Path(path)
        self.speed = speed
        self.clock = ReplayClock()
        self._stop = threading.Event()

    def start(self, fleet: FleetRun, inboxes: Sequence[LineInbox]) -> threading.Thread:
        thread = threading.Thread(
            target=self._run, args=(fleet, inboxes), name="fleet-replay", daemon=True
        )
        thread.start()
        return thread

    def stop(self) -> None:
        self._stop.set()

    def _run(self, fleet: FleetRun, inboxes: Sequence[LineInbox]) -> None:
        began = time.monotonic()
        ended = [False] * len(inboxes)
        records = _records(self.path)
        next(records)
        try:
            for record in records:
                if isinstance(record, FleetHeader):
                    continue  # (the first, read above)
                t = float(record["t"])
                wait = began + t / self.speed - time.monotonic()
                if wait > 0 and self._stop.wait(wait):
                    break
                if self._stop.is_set():
                    break
                self.clock.t = t
                self._make(fleet, inboxes, record, ended)
        except BadRecording as error:
            for index, inbox in enumerate(inboxes):
                if not ended[index]:
                    inbox.put(LinkStatus(LinkState.FAILED, str(error)))
                    ended[index] = True
        for index, inbox in enumerate(inboxes):
            if not ended[index]:
                inbox.put(LinkStatus(LinkState.ENDED, f"end of {self.path.name}"))

    def _make(
        self,
        fleet: FleetRun,
        inboxes: Sequence[LineInbox],
        record: dict[str, Any],
        ended: list[bool],
    ) -> None:
        """Make one recorded call, and hand its robot what its link would have."""
        if "check" in record:
            fleet.check()
            return
        if "stop" in record:
            fleet.stop()
            return
        number = record.get("r")
        if not isinstance(number, int) or not 1 <= number <= len(inboxes):
            raise BadRecording(self.path, None, f"a record of robot {number!r}", EXPECTED)
        feeder = fleet.robot(number).feeder
        inbox = inboxes[number - 1]
        if "status" in record:
            status = LinkStatus(LinkState(record["status"]), str(record.get("message", "")))
            fleet.link_status(number, status)
            inbox.put(status)
            ended[number - 1] = status.state.final
            return
        lt = float(record.get("lt", record.get("poll", record.get("connected", 0.0))))
        found: list[tuple[str, Event]] = []
        if "line" in record:
            found = feeder.receive(str(record["line"]), lt)
        elif "poll" in record:
            found = feeder.poll(lt)
        elif "connected" in record:
            feeder.connected(lt)
        elif "command" in record:
            feeder.command(str(record["command"]), lt)
        batch = [FeedLine(lt, text, event) for text, event in found]
        batch += [FeedLine(lt, line, Sent()) for line in feeder.outgoing()]
        if batch:
            inbox.put(batch)


def check_replay(path: str, grid: Grid) -> FleetHeader:
    """The header of the fleet recording ``path``, refused if made on another map.

    Raises :class:`~ccpp_tui.robot.recording.RecordingError` (a
    :class:`BadRecording`) saying why.
    """
    header = read_header(path)
    if header.map_digest != map_digest(grid):
        raise BadRecording(Path(path), 1, "a run on another map", "a fleet recording of this map")
    return header
