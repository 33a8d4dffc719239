"""Protocol version 2: checked lines, and the host feeding the path to the robot in windows.

Version 1 (:mod:`ccpp_tui.robot.protocol`) has the path compiled into the
sketch and plain, unchecked lines.  In version 2 the sketch holds no path:
the host streams it, a window of moves at a time, and answers the robot's
``OBS`` with a replanned route it drives on at once.  docs/closed-loop.md
has the wire format as a table and what happens on each fault.

**Checked lines** (:mod:`ccpp_tui.robot.checked`): every line, both ways,
is ``$BODY*HH`` with a CRC-8 of ``BODY``.  A line whose check fails is
counted as corrupt and changes nothing.

**Robot lines** carry the robot's line number (``seq``, from 0 at boot),
so the host counts lost lines exactly: a gap in the numbers, less the
corrupt lines seen in it.  **Steps** count the moves the robot has driven
in the run; they survive a reset when the robot kept its cell (its memory
outlives a reset, not a power cycle).  A **route** is a numbered list of
moves, one heading letter (``NESW``) each, that starts at a given step; the
host starts a new route after an obstacle, a reset or a hand move, and the
robot throws away the rest of its old one.

:class:`StreamFeeder` is the host's side: a state machine with no threads
and no clock of its own.  The robot link's reader thread hands it every line
(:meth:`StreamFeeder.receive`) and calls :meth:`StreamFeeder.poll` between
reads, with the link's time; both return what to log and queue the lines to
send (:meth:`StreamFeeder.outgoing`), so tests drive it line by line.  Until
a checked line arrives it is a version-1 parser and sends nothing, so a
version-1 sketch works as before.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from enum import Enum

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import Plan
from ccpp_tui.planner.plan import step_indices, step_table
from ccpp_tui.planner.registry import DEFAULT_PLANNER
from ccpp_tui.robot.checked import frame, looks_checked, unframe
from ccpp_tui.robot.coverage import replan_rest
from ccpp_tui.robot.protocol import (
    Control,
    Corrupt,
    Done,
    Drove,
    Event,
    Malformed,
    Position,
    Rerouted,
    SensorFault,
    parse_line,
)

#: The protocol version a checked ``READY`` announces.
VERSION = 2
#: Most moves the host puts in one ``MOVES`` line: with its header the line
#: stays under the 64-byte receive buffer of the Arduino core.
WINDOW_MOVES = 24
#: Seconds the host waits for an ``ACK`` (or a ``HERE``) before sending a line again.
RESEND_SECONDS = 0.5
#: The heading letters of a move, and the step each one takes.
HEADINGS = "NESW"
STEP_OF = {"N": (0, 1), "E": (1, 0), "S": (0, -1), "W": (-1, 0)}


_LETTER_OF_STEP = step_table({step: ord(letter) for letter, step in STEP_OF.items()}, 0)

# -- robot messages ------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class RobotLine:
    """A checked robot line: its kind (``POS``, ``ACK``, ...), number and other fields."""

    kind: str
    seq: int
    fields: tuple[str, ...]


class FieldError(ValueError):
    """A checked line whose fields do not fit its kind."""


#: Robot line kinds and how many fields follow ``seq`` (``HERE`` has 0 or 4).
ROBOT_FIELDS = {
    "READY": (2,),
    "HERE": (1, 6),
    "ACK": (4,),
    "POS": (3,),
    "OBS": (3,),
    "WAIT": (2,),
    "DONE": (1,),
    "PAUSED": (0,),
    "RESUMED": (0,),
    "STOPPED": (0,),
}


def parse_robot(body: str) -> RobotLine:
    """Split a checked robot line's body; raises :class:`FieldError` if it does not fit."""
    fields = body.split(",")
    kind = fields[0]
    counts = ROBOT_FIELDS.get(kind)
    if counts is None:
        raise FieldError(f"unknown line kind {kind!r}")
    if len(fields) < 2:
        raise FieldError(f"{kind} has no line number")
    seq = whole(fields[1])
    rest = tuple(fields[2:])
    if len(rest) not in counts:
        expected = " or ".join(str(n) for n in counts)
        raise FieldError(f"{kind} takes {expected} fields after its number, got {len(rest)}")
    return RobotLine(kind, seq, rest)


def whole(field: str) -> int:
    """A field of ASCII digits as a number; raises :class:`FieldError` otherwise."""
    if not field.isascii() or not field.isdigit() or len(field) > 10:
        raise FieldError(f"{field!r} is not a whole number")
    return int(field)


def headings(path: Iterable[Cell] | np.ndarray) -> str:
    """The moves along ``path`` as heading letters; raises ``ValueError`` on a non-unit step.

    ``path`` is cells or an ``(n, 2)`` array of them (a plan's ``xy``).  Done in
    whole-array steps: a 4096x4096 map's path has 16 million cells.
    """
    xy = path if isinstance(path, np.ndarray) else np.array(list(path), dtype=np.int64)
    xy = xy.reshape(-1, 2)
    index, unit = step_indices(xy)
    jumps = np.flatnonzero(~unit)
    if len(jumps):
        first = int(jumps[0])
        previous, cell = tuple(xy[first].tolist()), tuple(xy[first + 1].tolist())
        raise ValueError(f"{previous} to {cell} is not a move to a 4-neighbour")
    letters: bytes = _LETTER_OF_STEP[index].tobytes()
    return letters.decode("ascii")


# -- the host's side -----------------------------------------------------------------


class Phase(str, Enum):
    LISTENING = "listening"  # version 1, or no checked line yet
    LOCATING = "locating"  # asked the robot where it is
    FEEDING = "feeding"  # streaming the route
    FINISHED = "finished"  # the robot said DONE
    STOPPED = "stopped"  # the robot said STOPPED


@dataclass(frozen=True, slots=True)
class StreamStatus:
    """What the monitor shows of the stream: an immutable snapshot, safe to read from any thread."""

    version: int
    phase: Phase
    capacity: int
    route: int
    robot_step: int
    #: the step the robot holds moves up to (its last ACK), and where the route ends
    acked_end: int
    route_end: int
    #: the lines sent and not acknowledged yet, as ``"MOVES #12 x2"`` (sent twice)
    in_flight: tuple[str, ...]
    #: the furthest step the host has sent moves for: no robot step can be beyond it
    sent_end: int
    corrupt: int
    lost: int
    #: robot lines heard twice in a row (counted once, applied once)
    duplicates: int
    resent: int
    replans: int
    #: seconds the longest replan took, in the link's thread
    longest_replan: float
    #: times the robot reported obstacles on every side it could leave by, and was paused
    sensor_faults: int

    def summary(self) -> dict[str, object]:
        return {
            "protocol": self.version,
            "route": self.route,
            "step": self.robot_step,
            "acked": self.acked_end,
            "route_end": self.route_end,
            "corrupt": self.corrupt,
            "lost": self.lost,
            "duplicates": self.duplicates,
            "resent": self.resent,
            "replans": self.replans,
            "longest_replan_s": round(self.longest_replan, 3),
            "sensor_faults": self.sensor_faults,
        }


@dataclass
class _InFlight:
    kind: str
    fields: tuple[str, ...]
    sent_at: float
    tries: int = 1

    def line(self, hseq: int) -> str:
        return frame(",".join((self.kind, str(hseq), *self.fields)))


#: What :meth:`StreamFeeder._handle` returns: events, the one for the robot's line itself with
#: ``None`` as its text, the host's own findings (a replan) with theirs.
_Found = list[tuple[str | None, Event]]
_COMMANDS = ("PAUSE", "RESUME", "STOP")


class StreamFeeder:
    """The host's side of version 2 for one run over ``grid`` following ``plan``.

    It keeps the map with the obstacles the robot found, the cells the
    robot's step count proves it drove over, and the route it is feeding;
    it replans with the monitor's replan (:func:`ccpp_tui.robot.coverage.replan_rest`).
    ``grid.size`` bounds the cells a line may name.  Not thread-safe: the
    link's reader thread alone calls it; :attr:`status` may be read from anywhere.
    """

    def __init__(
        self,
        grid: Grid,
        plan: Plan,
        order: str,
        *,
        window: int = WINDOW_MOVES,
        resend_after: float = RESEND_SECONDS,
        planner: str = DEFAULT_PLANNER,
    ) -> None:
        if window < 1:
            raise ValueError("window must be at least 1 move")
        self._known = grid.copy()
        self._size = grid.size
        self._order = order
        #: the registry name of the planner that replans the rest of the route
        self._planner = planner
        self._plan = plan
        self._window = window
        self._resend_after = resend_after
        self._visited = np.zeros(grid.blocked.shape, dtype=bool)
        self.version = 1
        self.phase = Phase.LISTENING
        self.capacity = 0
        # The route being fed: its cells as (x, y) rows (no Python object per cell of a
        # large map), route[0] being where the robot was at step route_base.
        self.route_id = 0
        self._route: np.ndarray = plan.xy
        self._moves = headings(plan.xy)
        self._route_base = 0
        self._route_closed = False  # the robot has the route's last window
        self._started = False  # the first route has been given
        self.robot_step = 0
        self._robot_cell = plan.start
        self._heading: str | None = None  # of the last move driven; None: as put down
        self._acked_end = 0
        self._sent_end = 0
        #: a replan asked for by the lines of this read, done once they are all taken:
        #: where from, why, and the obstacle that asked for it
        self._due: tuple[Cell, str, Cell | None] | None = None
        #: the step and cell of the last obstacle taken as a sensor fault
        self._fault: tuple[int, Cell] | None = None
        #: obstacles reported in a row from one cell at one step, without a move between
        self._bumped_at: tuple[int, Cell] | None = None
        self._bumps = 0
        self._hseq = 0
        self._locating_since = 0.0
        self._in_flight: dict[int, _InFlight] = {}
        self._out: list[str] = []
        self._expect_seq: int | None = None
        self._last_body: str | None = None
        self._corrupt_since = 0
        self.corrupt = 0
        self.lost = 0
        self.duplicates = 0
        self.resent = 0
        self.replans = 0
        self.longest_replan = 0.0
        self.sensor_faults = 0
        self.status = self._snapshot()

    # -- what the link calls -----------------------------------------------------

    def outgoing(self) -> list[str]:
        """The checked lines to send now (without line ends), oldest first."""
        out, self._out = self._out, []
        return out

    def receive(self, line: str, t: float) -> list[tuple[str, Event]]:
        """One line from the robot: what to log for it, as ``(text, event)`` pairs."""
        body = unframe(line)
        if body is None:
            if self.version == 1 and not looks_checked(line):
                return [(line, parse_line(line, self._size))]
            self.corrupt += 1
            self._corrupt_since += 1
            self._changed()
            reason = "check failed" if looks_checked(line) else "not a checked line"
            return [(line, Corrupt(reason))]
        try:
            message = parse_robot(body)
            if body == self._last_body:
                # Every robot line has a number of its own: the same line again was sent twice.
                self.duplicates += 1
                self._changed()
                return [(f"{line} (a duplicate, taken once)", Control(message.kind))]
            self._last_body = body
            # The replan this line's predecessors asked for, if this line is to be read
            # against the new route: the robot can only speak of a route it was sent.
            rerouted = [] if self._waits_for_replan(message) else self._replan_due(t)
        except FieldError as error:
            self._changed()
            return [(line, Malformed(str(error)))]
        try:
            found = self._handle(message, t)
        except FieldError as error:
            found = [(None, Malformed(str(error)))]
        self._changed()
        if not any(text is None for text, _event in found):
            found.insert(0, (None, Control(message.kind)))
        return [*rerouted, *((line if text is None else text, event) for text, event in found)]

    def _waits_for_replan(self, message: RobotLine) -> bool:
        """True for a line that leaves a replan due for later: one that coalesces with it.

        An ``OBS`` said again and a ``HERE`` from a robot that is somewhere
        else again change nothing the replan needs, so a burst of them costs
        one replan (from the last place the robot said it was), not one each.
        """
        if message.kind == "HERE":
            return len(message.fields) == 6
        if message.kind == "OBS":
            x, y = self._cell(message.fields[1], message.fields[2])
            return bool(self._known.blocked[y, x])
        return False

    def poll(self, t: float) -> list[tuple[str, Event]]:
        """Between reads: replan once for what the lines read asked, and send again what is due.

        The lines of one read may report many obstacles; the route is
        replanned once, for every obstacle known by then, so a burst of
        ``OBS`` lines costs one replan and one plan held, not one each.
        """
        if self.version != VERSION:
            return []
        found = self._replan_due(t)
        self._resend(t)
        return found

    def _resend(self, t: float) -> None:
        """Send again what has waited too long for an answer."""
        for hseq, waiting in self._in_flight.items():
            if t - waiting.sent_at >= self._resend_after:
                waiting.sent_at = t
                waiting.tries += 1
                self.resent += 1
                self._out.append(waiting.line(hseq))
        located = self.phase is not Phase.LOCATING or self._in_flight
        if not located and t - self._locating_since >= self._resend_after:
            self._locating_since = t
            self._send("WHERE", (), t)
        self._changed()

    def connected(self, t: float) -> None:
        """The link (re)opened: send at once what is waiting rather than after the timeout."""
        for waiting in self._in_flight.values():
            waiting.sent_at = t - self._resend_after
        if self.version == VERSION:
            self._resend(t)

    def command(self, name: str, t: float) -> bool:
        """Send ``PAUSE``, ``RESUME`` or ``STOP`` checked; False before version 2 is seen."""
        if self.version != VERSION:
            return False
        if name not in _COMMANDS:
            raise ValueError(f"unknown robot command {name!r}; expected one of {_COMMANDS}")
        self._send(name, (), t)
        self._changed()
        return True

    # -- robot lines -------------------------------------------------------------

    def _handle(self, message: RobotLine, t: float) -> _Found:
        kind, fields = message.kind, message.fields
        # Any line that passes the check is version 2, even if its READY was lost.
        self.version = VERSION
        self._count(message.seq)
        if kind == "READY":
            return self._ready(fields, t)
        if kind == "HERE":
            return self._here(fields, t)
        if kind == "ACK":
            hseq, route, step, end = (whole(field) for field in fields)
            return self._ack(hseq, route, step, end, t)
        if kind in ("POS", "OBS"):
            step, cell = whole(fields[0]), self._cell(fields[1], fields[2])
            if kind == "POS":
                return self._position(step, cell, t)
            return self._obstacle(step, cell, t)
        if kind == "WAIT":
            return self._wait(whole(fields[0]), whole(fields[1]), t)
        if kind == "DONE":
            step = whole(fields[0])
            self._check_step(step)
            if step != self._route_end or self._sent_end < self._route_end:
                raise FieldError(
                    f"DONE at step {step}; the route ends at step {self._route_end}"
                    + ("" if self._sent_end >= self._route_end else ", not all of it sent yet")
                )
            found = self._drove(step)
            # The robot says DONE until it hears this back.
            self._hseq += 1
            self._out.append(frame(f"DONE,{self._hseq}"))
            self._finish(Phase.FINISHED)
            return [*found, (None, Done())]
        if kind == "STOPPED":
            self._finish(Phase.STOPPED)
        return []

    def _finish(self, phase: Phase) -> None:
        self.phase = phase
        self._in_flight.clear()
        self._due = None

    def _count(self, seq: int) -> None:
        """Count the lines lost before line ``seq``: the gap, less the corrupt lines in it."""
        if self._expect_seq is not None:
            # Numbering that starts again is a reboot, its first lines lost.
            gap = seq - self._expect_seq if seq >= self._expect_seq else seq
            self.lost += max(0, gap - self._corrupt_since)
        self._expect_seq = seq + 1
        self._corrupt_since = 0

    def _ready(self, fields: tuple[str, ...], t: float) -> _Found:
        version = whole(fields[0])
        if version != VERSION:
            raise FieldError(f"READY for protocol {version}; this host speaks {VERSION}")
        self.capacity = self._capacity(fields[1])
        if self.phase in (Phase.FINISHED, Phase.STOPPED):
            return []
        # What was in flight went to a robot that no longer remembers it.  A
        # command is sent again after WHERE, which restarts the robot's count
        # of the host's lines.
        commands = [w.kind for w in self._in_flight.values() if w.kind in _COMMANDS]
        self._in_flight.clear()
        # The robot says HERE after READY; WHERE follows if that is lost.
        self._locate(t)
        for name in commands:
            self._send(name, (), t)
        return []

    def _here(self, fields: tuple[str, ...], t: float) -> _Found:
        self._forget("WHERE")
        self.capacity = self._capacity(fields[0])
        fields = fields[1:]
        if not fields:
            # A cold boot: the robot does not know where it is, so the host tells it.
            if "AT" not in self._kinds_in_flight():
                self._tell_position(t)
            return []
        route, step = whole(fields[0]), whole(fields[1])
        cell, heading = self._cell(fields[2], fields[3]), fields[4]
        if heading not in STEP_OF:
            raise FieldError(f"heading {heading!r} is not one of {HEADINGS}")
        if not self._started:
            # A new run starts on the plan's start cell, whatever the robot
            # remembers of the route it drove last.
            self._tell_position(t)
            return []
        self._check_step(step)
        on_route = self._route_cell(step) == cell
        if on_route and (route == self.route_id or self.phase is Phase.FEEDING):
            # Where the route says it is: on it, or waiting for the route's first window.
            found = self._drove(step) if route == self.route_id else []
            self.phase = Phase.FEEDING
            self._feed(t)
            return found
        return self._resume(step, cell, heading, t)

    def _locate(self, t: float) -> None:
        """Wait for the robot to say where it is, asking again if it does not."""
        self.phase = Phase.LOCATING
        self._locating_since = t

    def _tell_position(self, t: float) -> None:
        step = self.robot_step if self._started else 0
        cell = self._robot_cell if self._started else self._plan.start
        heading = (self._heading or "-") if self._started else "-"
        self.phase = Phase.LOCATING
        self._send("AT", (str(step), str(cell[0]), str(cell[1]), heading), t)

    def _resume(self, step: int, cell: Cell, heading: str, t: float) -> _Found:
        """The robot says it is on ``cell`` after ``step`` moves: carry on from there."""
        found: _Found = []
        on_route = self._route_cell(step) == cell
        if self._route_cell(step) is not None:
            found.extend(self._drove(step))
        self.robot_step = max(self.robot_step, step)
        self._robot_cell = cell
        self._heading = heading
        if on_route:
            offset = step - self._route_base
            resumed = f"resumed at step {step} on {cell}"
            found.append(
                self._new_route(self._route[offset:], self._moves[offset:], resumed, None, t)
            )
            return found
        # Moved by hand, or a count the host cannot place: replan from the robot's cell.
        if not self._known.is_free(*cell):
            self.phase = Phase.LOCATING
            found.append((f"the robot says it is on {cell}, not a free cell", Control("HERE")))
            return found
        self._plan_later(cell, f"robot on {cell}, off its route", None)
        return found

    def _ack(self, hseq: int, route: int, step: int, end: int, t: float) -> _Found:
        self._check_step(step)
        self._check_step(end)
        answered = self._in_flight.get(hseq)
        if answered is not None and answered.kind == "AT" and step != int(answered.fields[0]):
            raise FieldError(f"ACK of AT at step {answered.fields[0]} says step {step}")
        found = self._drove(step) if route == self.route_id else []
        self._in_flight.pop(hseq, None)
        if answered is not None and answered.kind == "AT":
            found.extend(self._located(t))
        elif route == self.route_id and route != 0:
            # Lines arrive in order, so the newest acknowledgement is the truth: after an
            # obstacle the robot holds fewer moves than it once did.
            self._acked_end = max(end, self.robot_step)
            if answered is not None and answered.kind == "MOVES" and answered.fields[2] == "1":
                self._route_closed = True
        elif answered is not None and answered.kind == "MOVES" and self.phase is Phase.FEEDING:
            # The robot did not take the new route: ask where it is and start from there.
            self._forget("MOVES")
            self._locate(t - self._resend_after)
        self._feed(t)
        return found

    def _located(self, t: float) -> _Found:
        """The robot took the cell the host told it: start the run, or carry it on."""
        if not self._started:
            self._started = True
            self._start_route(self._route, self._moves, 0, t)
            start = self._robot_cell
            return [(f"placed on {start}", Drove((start,)))]
        if self._route_cell(self.robot_step) is None:
            self._plan_later(self._robot_cell, "resumed after a cold boot", None)
            return []
        offset = self.robot_step - self._route_base
        rest = self._route[offset:]
        return [self._new_route(rest, self._moves[offset:], "resumed after a cold boot", None, t)]

    def _position(self, step: int, cell: Cell, t: float) -> _Found:
        self._check_step(step)
        if self._route_cell(step) != cell:
            raise FieldError(
                f"step {step} of route {self.route_id} leads to "
                f"{self._route_cell(step)}, not {cell}"
            )
        found: _Found = []
        for _text, drove in self._drove(step):
            assert isinstance(drove, Drove)
            # This line's cell is its own event; the ones before it went unreported.
            if len(drove.cells) > 1:
                earlier = drove.cells[:-1]
                found.append((f"drove {len(earlier)} cells unreported", Drove(earlier)))
        found.append((None, Position(cell)))
        self._feed(t)
        return found

    def _obstacle(self, step: int, cell: Cell, t: float) -> _Found:
        self._check_step(step)
        x, y = cell
        repeated_fault = self._fault == (step, cell) and "MOVES" in self._kinds_in_flight()
        if self._known.blocked[y, x] or repeated_fault:
            # Said again while the new route is on its way.
            return self._drove(step)
        if step + 1 > self._sent_end or self._route_cell(step + 1) != cell:
            raise FieldError(
                f"after step {step} route {self.route_id} leads into "
                f"{self._route_cell(step + 1)}, not {cell}"
            )
        found = self._drove(step)
        here = self._route_cell(step)
        assert here is not None  # step + 1 is on the route, so step is
        self._robot_cell = here
        found.insert(0, (None, Control("OBS")))
        if self._bumped_at != (step, here):
            self._bumped_at, self._bumps = (step, here), 0
        self._bumps += 1
        if self._bumps > 1 and self._open_sides(here) == [cell]:
            found.extend(self._sensor_fault(step, here, cell, t))
            return found
        self._known.blocked[y, x] = True
        self._plan_later(here, f"obstacle at {cell}", cell)
        return found

    def _open_sides(self, cell: Cell) -> list[Cell]:
        """The 4-neighbours of ``cell`` free on the map with the obstacles found so far."""
        x, y = cell
        sides = ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1))
        return [side for side in sides if self._known.is_free(*side)]

    def _sensor_fault(self, step: int, here: Cell, cell: Cell, t: float) -> _Found:
        """Obstacles in a row on every side the robot could leave by: pause it, not wall it in.

        A bumper stuck closed reports every cell the robot tries; taking the
        last one too would leave the robot no way out and end the run with
        everything beyond it cut off.  The robot is paused and given its route
        again from where it stands, so once the sensor is seen to, ``RESUME``
        drives it on.
        """
        self.sensor_faults += 1
        self._fault = (step, cell)
        if "PAUSE" not in self._kinds_in_flight():
            self._send("PAUSE", (), t)
        offset = step - self._route_base
        said = (
            f"sensor fault: obstacles reported on every side of {here}; robot paused, "
            f"{cell} kept free: check the bumper, then resume"
        )
        rest = self._route[offset:], self._moves[offset:]
        return [(said, SensorFault(here, cell)), self._new_route(*rest, "sensor fault", None, t)]

    def _wait(self, route: int, step: int, t: float) -> _Found:
        moves_in_flight = "MOVES" in self._kinds_in_flight()
        if route != self.route_id and not moves_in_flight:
            if route == 0 and self._started and self.phase is Phase.FEEDING:
                # A robot with no route and none on its way: its READY and HERE were lost.
                self._locate(t - self._resend_after)
            return []
        self._check_step(step)
        found = self._drove(step) if route == self.route_id else []
        if route == self.route_id:
            self._acked_end = step  # it holds no moves
        for waiting in self._in_flight.values():
            if waiting.kind == "MOVES":
                waiting.sent_at = t - self._resend_after  # it is waiting on it: send it now
        self._resend(t)
        self._feed(t)
        return found

    # -- routes ------------------------------------------------------------------

    def _route_cell(self, step: int) -> Cell | None:
        offset = step - self._route_base
        return self._route_at(offset) if 0 <= offset < len(self._route) else None

    def _route_at(self, offset: int) -> Cell:
        x, y = self._route[offset].tolist()
        return (x, y)

    def _route_cells(self, start: int, stop: int | None = None) -> tuple[Cell, ...]:
        """The route's cells ``start`` to ``stop`` (a slice's bounds), as tuples."""
        return tuple((x, y) for x, y in self._route[start:stop].tolist())

    def _drove(self, step: int) -> _Found:
        """The robot has driven ``step`` moves: the route's cells up to there are covered."""
        if step <= self.robot_step:
            return []
        if self._due is not None:
            raise FieldError(f"step {step} before the new route from step {self.robot_step}")
        first = self.robot_step - self._route_base + 1
        last = min(step - self._route_base, len(self._route) - 1)
        cells = self._route_cells(max(first, 1), last + 1)
        for x, y in cells:
            self._visited[y, x] = True
        if cells:
            self._robot_cell = cells[-1]
            self._heading = self._moves[last - 1]
            self._fault = None
        self.robot_step = step
        # The moves it drove were in hand, whatever acknowledgement was lost.
        self._acked_end = max(self._acked_end, step)
        return [(f"drove {len(cells)} cells", Drove(cells))] if cells else []

    def _plan_later(self, start: Cell, reason: str, obstacle: Cell | None) -> None:
        """Replan from ``start`` once this read's lines are taken; the latest call wins.

        Until then no window is sent: the robot waits for its new route.
        """
        if self._due is not None and obstacle is None:
            obstacle = self._due[2]  # the rerouting still reports the obstacle it is for
        self._due = (start, reason, obstacle)
        self.phase = Phase.FEEDING

    def _replan_due(self, t: float) -> list[tuple[str, Event]]:
        if self._due is None:
            return []
        start, reason, obstacle = self._due
        self._due = None
        return [self._replan(start, reason, obstacle, t)]

    def _replan(
        self, start: Cell, reason: str, obstacle: Cell | None, t: float
    ) -> tuple[str, Event]:
        began = time.perf_counter()
        self._visited[start[1], start[0]] = True
        plan = replan_rest(self._known, start, self._order, self._visited, self._planner)
        self.longest_replan = max(self.longest_replan, time.perf_counter() - began)
        self.replans += 1
        return self._new_route(plan.xy, headings(plan.xy), reason, obstacle, t, plan)

    def _new_route(
        self,
        cells: np.ndarray,
        moves: str,
        reason: str,
        obstacle: Cell | None,
        t: float,
        plan: Plan | None = None,
    ) -> tuple[str, Event]:
        base = self.robot_step
        self._start_route(cells, moves, base, t)
        text = (
            f"route {self.route_id}: {len(cells) - 1} moves from {self._robot_cell} at step {base}"
        )
        return (f"{text} ({reason})", Rerouted(self.route_id, base, reason, obstacle, plan))

    def _start_route(self, cells: np.ndarray, moves: str, base: int, t: float) -> None:
        """Feed the route ``cells`` (``(x, y)`` rows; ``moves``, their headings) from ``base``."""
        self.route_id += 1
        self._route = cells
        self._moves = moves
        self._route_base = base
        self.robot_step = base
        self._robot_cell = self._route_at(0)
        self._visited[self._robot_cell[1], self._robot_cell[0]] = True
        self._acked_end = base
        self._route_closed = False
        self._forget("MOVES")
        self._forget("AT")
        self.phase = Phase.FEEDING
        self._feed(t)

    @property
    def _route_end(self) -> int:
        return self._route_base + len(self._moves)

    def _feed(self, t: float) -> None:
        """Send the next window when the robot has room for a whole one and none is on its way."""
        if self.phase is not Phase.FEEDING or self._due is not None:
            return
        if "MOVES" in self._kinds_in_flight():
            return
        start = self._acked_end
        left = self._route_end - start
        if left <= 0 and self._route_closed:
            return
        room = self.capacity - (start - self.robot_step)
        # A robot with room for fewer moves than a window gets windows its size.
        count = min(self._window, self.capacity, left)
        if count > room:
            return
        if count:
            count = self._releasable(start, count)
            if not count:
                return
        last = count == left
        offset = start - self._route_base
        letters = self._moves[offset : offset + count]
        self._sent_end = max(self._sent_end, start + count)
        self._send("MOVES", (str(self.route_id), str(start), str(int(last)), letters), t)

    def _releasable(self, start: int, count: int) -> int:
        """How many of the ``count`` moves from step ``start`` may go now: all, for one robot.

        A fleet's feeder (:mod:`ccpp_tui.robot.fleet_run`) holds back moves into
        cells another robot stands on or is about to enter.
        """
        return count

    # -- sending -----------------------------------------------------------------

    def _send(self, kind: str, fields: tuple[str, ...], t: float) -> None:
        self._hseq += 1
        waiting = _InFlight(kind, fields, t)
        self._in_flight[self._hseq] = waiting
        self._out.append(waiting.line(self._hseq))

    def _kinds_in_flight(self) -> set[str]:
        return {waiting.kind for waiting in self._in_flight.values()}

    def _forget(self, kind: str) -> None:
        for hseq in [h for h, w in self._in_flight.items() if w.kind == kind]:
            del self._in_flight[hseq]

    def _check_step(self, step: int) -> None:
        """A step the robot cannot have driven, the host having sent no move up to it."""
        if step > self._sent_end:
            raise FieldError(f"step {step} is beyond the {self._sent_end} moves sent")

    @staticmethod
    def _capacity(field: str) -> int:
        capacity = whole(field)
        if capacity < 1:
            raise FieldError("a robot with room for no moves")
        return capacity

    def _cell(self, x_field: str, y_field: str) -> Cell:
        x, y = whole(x_field), whole(y_field)
        width, height = self._size
        if not (x < width and y < height):
            raise FieldError(f"({x}, {y}) is outside the {width}x{height} map")
        return (x, y)

    def _changed(self) -> None:
        self.status = self._snapshot()

    def _snapshot(self) -> StreamStatus:
        return StreamStatus(
            version=self.version,
            phase=self.phase,
            capacity=self.capacity,
            route=self.route_id,
            robot_step=self.robot_step,
            acked_end=self._acked_end,
            route_end=self._route_end,
            in_flight=tuple(
                f"{w.kind} #{h}" + (f" x{w.tries}" if w.tries > 1 else "")
                for h, w in self._in_flight.items()
            ),
            sent_end=self._sent_end,
            corrupt=self.corrupt,
            lost=self.lost,
            duplicates=self.duplicates,
            resent=self.resent,
            replans=self.replans,
            longest_replan=self.longest_replan,
            sensor_faults=self.sensor_faults,
        )
