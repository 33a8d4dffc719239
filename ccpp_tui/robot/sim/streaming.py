"""A simulated version-2 robot: it holds no path and drives the moves the host streams to it.

:class:`StreamRobot` behaves as the streaming sketch
(``ccpp_tui/firmware/ccpp_stream/ccpp_stream.ino``) does, line for line: it
boots with ``READY`` and ``HERE``, takes ``MOVES`` windows into a buffer of
``capacity`` moves and acknowledges every host line, drives one move per
:meth:`StreamRobot.tick`, bumps into the world's hidden obstacles (``OBS``,
then it waits for a new route), says ``WAIT`` once a second when it has
no moves, and ``DONE`` once a second after the route's end until the host
answers.  ``reset_at`` reboots it after that many steps, keeping its cell
and step as the sketch's memory does through a reset; ``moved_at`` carries
it to another cell after a step, as the sketch's ``movedByHand()`` hook
reports one, and it says ``HERE`` until a new route comes.  ``stuck_at`` is a
bumper stuck closed from a step on: every move bumps.

:class:`BitNoise` is a noisy wire for checked lines: it drops lines and
flips bits in them, both ways.  It flips an odd number of bits (1 or 3),
which the CRC-8 always catches, and never makes a byte into a line end, so
each corrupted line arrives as exactly one corrupt line and a test can count
them.

:func:`drive_stream` runs a robot on a port (a pty or standard output) in
real time.
"""

from __future__ import annotations

import random
import time
from collections import deque
from collections.abc import Callable

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.robot.checked import frame, unframe
from ccpp_tui.robot.feeder import STEP_OF, VERSION, whole
from ccpp_tui.robot.sim.follower import EOL, Port, StreamPort

#: Moves the simulated robot holds, as the sketch does by default.
CAPACITY = 256
#: Seconds between the robot's ``WAIT``, ``OBS`` and ``DONE`` repeats while it waits.
HEARTBEAT = 1.0
#: Host commands that the robot also takes unchecked, typed at a terminal.
PLAIN_COMMANDS = ("PAUSE", "RESUME", "STOP")


class StreamRobot:
    """A version-2 robot in a world of ``grid`` plus ``hidden`` obstacles the map lacks."""

    def __init__(
        self,
        grid: Grid,
        hidden: frozenset[Cell] = frozenset(),
        *,
        capacity: int = CAPACITY,
        reset_at: int | None = None,
        moved_at: tuple[int, Cell] | None = None,
        stuck_at: int | None = None,
    ) -> None:
        for cell in hidden:
            if not grid.is_free(*cell):
                raise ValueError(f"hidden obstacle {cell} is not a free cell of the map")
        self.grid = grid
        self.hidden = hidden
        self.capacity = capacity
        self.reset_at = reset_at
        #: (step, cell): after that step, someone carries the robot to the cell
        self.moved_at = moved_at
        #: from this step on the bumper is stuck closed: every move bumps (``None``: it works)
        self.stuck_at = stuck_at
        #: obstacles bumped into, in order; reboots done
        self.found: list[Cell] = []
        self.resets = 0
        #: every cell the robot stood on, in order (the start once AT placed it)
        self.trail: list[Cell] = []
        self._seq = 0
        self.cell: Cell | None = None
        self.heading = "N"
        self.step = 0
        self._boot(remember=False)

    # -- state -------------------------------------------------------------------

    def _boot(self, remember: bool) -> None:
        """Power on (``remember`` False) or reset: RAM is lost, the kept cell is not."""
        if not remember:
            self.cell = None
            self.step = 0
        self._seq = 0
        self.route = 0
        self._moves: deque[str] = deque()
        self._end = self.step
        self._last = False
        self._last_control = 0
        self._blocked: Cell | None = None
        self._carried = False
        self.paused = False
        self._pause_asked = False
        self.stopped = False
        self.finished = False  # DONE said and heard back
        self._done = False
        self._heard_at = -HEARTBEAT
        self._out: list[str] = [self._line("READY", VERSION, self.capacity), self._here()]

    def _line(self, kind: str, *fields: object) -> str:
        body = ",".join((kind, str(self._seq), *(str(field) for field in fields)))
        self._seq += 1
        return frame(body)

    def _here(self) -> str:
        if self.cell is None:
            return self._line("HERE", self.capacity)
        x, y = self.cell
        return self._line("HERE", self.capacity, self.route, self.step, x, y, self.heading)

    def _ack(self, hseq: int) -> str:
        return self._line("ACK", hseq, self.route, self.step, self._end)

    @property
    def drove_all(self) -> bool:
        """True once it has driven the route's last move (it says DONE until the host answers)."""
        return self._done

    def outgoing(self) -> list[str]:
        """Lines the robot has to send, oldest first."""
        out, self._out = self._out, []
        return out

    # -- host lines --------------------------------------------------------------

    def receive(self, line: str) -> None:
        """One line from the host; a line that fails its check is ignored."""
        plain = line.strip().upper()
        if plain in PLAIN_COMMANDS:
            self._command(plain)
            return
        body = unframe(line)
        if body is None:
            return
        fields = body.split(",")
        try:
            kind, hseq = fields[0], whole(fields[1])
            self._host(kind, hseq, fields[2:])
        except (ValueError, IndexError):
            return  # a host line this robot does not know: like the sketch, ignore it

    def _host(self, kind: str, hseq: int, fields: list[str]) -> None:
        if kind == "WHERE":
            self._last_control = hseq  # a host starting over numbers its lines anew
            self._out.append(self._here())
        elif kind == "DONE":
            if self._done:
                self.finished = True
        elif kind == "MOVES":
            route, start, last = whole(fields[0]), whole(fields[1]), fields[2] == "1"
            self._take_moves(route, start, last, fields[3])
            self._out.append(self._ack(hseq))
        elif hseq > self._last_control:
            self._last_control = hseq
            if kind == "AT":
                step, x, y = whole(fields[0]), whole(fields[1]), whole(fields[2])
                self.step, self.cell = step, (x, y)
                if fields[3] in STEP_OF:
                    self.heading = fields[3]
                self.route, self._end, self._last, self._blocked = 0, step, False, None
                self._carried = False
                self._moves.clear()
                self._done = False
            elif kind in PLAIN_COMMANDS:
                self._command(kind)
            self._out.append(self._ack(hseq))
        else:
            self._out.append(self._ack(hseq))  # a duplicate: acknowledged, ignored

    def _take_moves(self, route: int, start: int, last: bool, letters: str) -> None:
        if any(letter not in STEP_OF for letter in letters) or self.cell is None:
            return
        if route == self.route and self._carried:
            return  # the old route's moves, meant for another cell
        if route != self.route:
            if start != self.step:
                return  # a new route must start where the robot is
            self.route, self._end, self._last, self._blocked = route, self.step, False, None
            self._carried = False
            self._moves.clear()
            self._done = False
        if start > self._end:
            return  # a gap: the window before it was lost
        new = letters[self._end - start :]
        room = self.capacity - (self._end - self.step)
        taken = new[:room]
        self._moves.extend(taken)
        self._end += len(taken)
        if last and start + len(letters) == self._end:
            self._last = True

    def carry(self, cell: Cell) -> None:
        """Put the robot down on ``cell`` by hand: it drops its moves and says HERE."""
        self.cell = cell
        self.trail.append(cell)
        self._carried = True
        self._moves.clear()
        self._end, self._last, self._blocked, self._done = self.step, False, None, False
        self._out.append(self._here())

    def _command(self, command: str) -> None:
        if command == "PAUSE":
            self._pause_asked = True
        elif command == "RESUME":
            self._pause_asked = False
            if self.paused:
                self.paused = False
                self._out.append(self._line("RESUMED"))
        elif command == "STOP" and not self.stopped:
            self.stopped = True
            self._out.append(self._line("STOPPED"))

    # -- driving -----------------------------------------------------------------

    def tick(self, t: float) -> None:
        """A cell's worth of time: drive a move if there is one, else say why not (each second)."""
        if self.stopped or self.finished:
            return
        if self._pause_asked and not self.paused:
            self.paused = True
            self._out.append(self._line("PAUSED"))
        if self.paused:
            return
        if self._moves and self.cell is not None:
            if self._drive():
                self._heard_at = t  # it has just said why it stopped: repeat it from now on
            return
        if t - self._heard_at < HEARTBEAT:
            return
        self._heard_at = t
        if self.cell is None or self._carried:
            self._out.append(self._here())
        elif self._blocked is not None:
            self._out.append(self._line("OBS", self.step, *self._blocked))
        elif self._last and self.step == self._end:
            self._done = True
            self._out.append(self._line("DONE", self.step))
        else:
            self._out.append(self._line("WAIT", self.route, self.step))

    def _drive(self) -> bool:
        """Drive the next move; True if the robot stopped (an obstacle, or the route's end)."""
        assert self.cell is not None
        letter = self._moves.popleft()
        dx, dy = STEP_OF[letter]
        target = (self.cell[0] + dx, self.cell[1] + dy)
        self.heading = letter
        inside = 0 <= target[0] < self.grid.width and 0 <= target[1] < self.grid.height
        stuck = self.stuck_at is not None and self.step >= self.stuck_at
        if not inside or not self.grid.is_free(*target) or target in self.hidden or stuck:
            if target in self.hidden and target not in self.found:
                self.found.append(target)
            self._blocked = target
            self._moves.clear()
            self._end = self.step
            self._out.append(self._line("OBS", self.step, *target))
            return True
        self.cell = target
        self.step += 1
        self.trail.append(target)
        self._out.append(self._line("POS", self.step, *target))
        if self.moved_at is not None and self.step == self.moved_at[0]:
            self.carry(self.moved_at[1])
            self.moved_at = None
            return True
        if self.reset_at is not None and self.step == self.reset_at and not self.resets:
            self.resets += 1
            self._boot(remember=True)
            return False
        if self._last and not self._moves:
            self._done = True
            self._out.append(self._line("DONE", self.step))
            return True
        return False


class BitNoise:
    """A noisy wire: drop lines, or flip an odd number of bits in them, with given chances."""

    def __init__(self, drop: float = 0.0, corrupt: float = 0.0, seed: int | None = None) -> None:
        for name, p in (("drop", drop), ("corrupt", corrupt)):
            if not 0.0 <= p <= 1.0:
                raise ValueError(f"{name} probability must be from 0 to 1, got {p}")
        self.drop = drop
        self.corrupt = corrupt
        self._random = random.Random(seed)
        self.passed = 0
        self.dropped = 0
        self.corrupted = 0

    def carry(self, line: str) -> str | None:
        """What arrives of ``line``: itself, a corrupted copy, or ``None`` (lost)."""
        roll = self._random.random()
        if roll < self.drop:
            self.dropped += 1
            return None
        self.passed += 1
        if roll >= self.drop + self.corrupt:
            return line
        self.corrupted += 1
        data = bytearray(line.encode("ascii"))
        flips = self._random.choice((1, 3))
        done = 0
        while done < flips:
            index = self._random.randrange(len(data))
            flipped = data[index] ^ (1 << self._random.randrange(7))
            if flipped in (0x0A, 0x0D):
                continue  # never a line end: one corrupted line stays one line
            data[index] = flipped
            done += 1
        return data.decode("latin-1")


def drive_stream(
    robot: StreamRobot,
    port: Port,
    rate: float,
    noise_out: BitNoise,
    noise_in: BitNoise,
    boot: float = 0.1,
    say: Callable[[str], None] = lambda text: None,
) -> str:
    """Run ``robot`` on ``port`` at ``rate`` moves a second until it is done or stopped.

    Host lines are read between moves, so the robot answers at once.  While
    no monitor has the port open the robot drives on and what it says is
    lost, as on a serial line nobody listens to; once it has driven the whole
    route and the monitor has gone, it ends, heard back or not.  Returns ``"done"``,
    ``"stopped"`` or ``"lost"`` (standard output was closed).
    """
    interval = 1.0 / rate if rate > 0 else 0.0
    if not port.wait_connected(0):
        say(f"waiting for a monitor to open {port.name}")
        while not port.wait_connected(3600):
            pass
    time.sleep(boot)
    began = time.monotonic()
    due = began
    while not (robot.finished or robot.stopped):
        if robot.drove_all and not port.connected:
            break  # the host went with its answer to DONE lost: nobody is left to hear it
        now = time.monotonic()
        for line in port.commands():
            arrived = noise_in.carry(line)
            if arrived is not None:
                robot.receive(arrived)
        if now >= due:
            robot.tick(now - began)
            due = max(due + interval, now - 1.0)
        for line in robot.outgoing():
            arrived = noise_out.carry(line)
            sent = arrived is None or port.write(arrived.encode("latin-1") + EOL)
            if not sent and isinstance(port, StreamPort):
                return "lost"
        time.sleep(min(0.002, max(0.0, due - time.monotonic())))
    for line in robot.outgoing():
        port.write(line.encode("ascii") + EOL)
    return "stopped" if robot.stopped else "done"
