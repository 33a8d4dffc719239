"""A simulated robot: it drives the plan and talks the line protocol, with no hardware.

:class:`SimulatedRobot` is the robot's behaviour: it plans the known map with
the same planner the host uses, reports ``READY``, its start cell and then a
``POS`` for every move, and ``DONE`` at the end.  The world may hold hidden
obstacles that the map lacks: when the next cell of the path is one, the
robot reports ``OBS,x,y`` for it, replans from where it stands over the
cells it has not yet visited (exactly as the host does when it sees the
``OBS``) and carries on along the new path.  It keeps going rather than
stopping so a demo shows the replanned remainder being driven; the Arduino
sketch, which cannot replan, stops instead.

:class:`LineNoise` is the wire: it drops and garbles ``POS`` lines with given
probabilities.  A garbled line is always malformed (a missing field, a
letter or an undecodable byte in a number), never a valid message for a
wrong cell, so a test can count them exactly.

:class:`PtyPort` is the serial port: a pseudo-terminal pair whose slave side
(``/dev/pts/N``) the monitor opens like a USB serial device.  The robot only
talks while someone has the port open (the master sees a hang-up
otherwise), and pauses, then carries on, if the monitor goes away.
"""

from __future__ import annotations

import contextlib
import os
import random
import select
import time
import tty
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import DEFAULT_ORDER
from ccpp_tui.planner.registry import DEFAULT_PLANNER, create
from ccpp_tui.robot.protocol import LineBuffer

#: Line ending the simulator sends: an Arduino's ``Serial.println``.
EOL = b"\r\n"
#: Seconds between seeing the port opened and talking on it.
OPEN_SETTLE = 0.02


@dataclass(frozen=True, slots=True)
class Message:
    """One protocol line the robot sends; ``position`` is True for ``POS`` lines."""

    line: str
    position: bool = False


class SimulatedRobot:
    """The robot's run over ``grid`` from ``start``, with ``hidden`` obstacles in the world."""

    def __init__(
        self,
        grid: Grid,
        start: Cell,
        order: str = DEFAULT_ORDER,
        hidden: frozenset[Cell] = frozenset(),
        planner: str = DEFAULT_PLANNER,
    ) -> None:
        for cell in hidden:
            if not grid.is_free(*cell):
                raise ValueError(f"hidden obstacle {cell} is not a free cell of the map")
            if cell == start:
                raise ValueError(f"hidden obstacle {cell} is the start cell")
        self.grid = grid
        self.start = start
        self.order = order
        self.hidden = hidden
        #: the registry name of the planner that plans (and replans) the route
        self.planner = planner
        #: obstacles found so far, in order
        self.found: list[Cell] = []

    def messages(self) -> Iterator[Message]:
        """The run, one line at a time: READY, POS for each cell, OBS on a hidden obstacle, DONE."""
        known = self.grid.copy()
        visited = np.zeros(known.blocked.shape, dtype=bool)
        here = self.start
        yield Message("READY")
        visited[here[1], here[0]] = True
        yield Message(f"POS,{here[0]},{here[1]}", position=True)
        path = create(self.planner, known, here, self.order).run().path
        while True:
            for cell in path[1:]:
                if cell in self.hidden and cell not in self.found:
                    self.found.append(cell)
                    yield Message(f"OBS,{cell[0]},{cell[1]}")
                    known.blocked[cell[1], cell[0]] = True
                    replanner = create(self.planner, known, here, self.order, covered=visited)
                    path = replanner.run().path
                    break
                here = cell
                visited[here[1], here[0]] = True
                yield Message(f"POS,{here[0]},{here[1]}", position=True)
            else:
                break
        yield Message("DONE")


class LineNoise:
    """Drop or garble ``POS`` lines with the given probabilities; count what it did."""

    def __init__(self, drop: float = 0.0, garble: float = 0.0, seed: int | None = None) -> None:
        for name, p in (("drop", drop), ("garble", garble)):
            if not 0.0 <= p <= 1.0:
                raise ValueError(f"{name} probability must be from 0 to 1, got {p}")
        self.drop = drop
        self.garble = garble
        self._random = random.Random(seed)
        self.sent = 0
        self.dropped = 0
        self.garbled = 0

    def wire(self, message: Message) -> bytes | None:
        """The bytes that reach the host for ``message``, or ``None`` if it is lost."""
        if message.position:
            roll = self._random.random()
            if roll < self.drop:
                self.dropped += 1
                return None
            if roll < self.drop + self.garble:
                self.garbled += 1
                self.sent += 1
                return self._garbled(message.line) + EOL
        self.sent += 1
        return message.line.encode("ascii") + EOL

    def _garbled(self, line: str) -> bytes:
        head, x, y = line.split(",")
        how = self._random.randrange(3)
        if how == 0:
            return f"{head},{x}".encode("ascii")  # the last field lost
        if how == 1:
            letter = self._random.choice("abcdefghijklmnopqrstuvwxyz")
            return f"{head},{x},{y}{letter}".encode("ascii")  # noise in a number
        return f"{head},{x},".encode("ascii") + b"\xff" + y.encode("ascii")  # a bad byte


class PtyPort:
    """A pseudo-terminal pair standing in for the robot's USB serial port."""

    def __init__(self) -> None:
        self._master, slave = os.openpty()
        # Raw, so a terminal program reading it sees the bytes as sent.
        tty.setraw(slave)
        self.name = os.ttyname(slave)
        # Only the monitor holds the slave open, so a hang-up on the master
        # says whether anyone is listening.
        os.close(slave)
        self._poll = select.poll()
        self._poll.register(self._master, select.POLLIN | select.POLLHUP)
        self._commands = LineBuffer()

    def _events(self, timeout_ms: int) -> int:
        mask = 0
        for _fd, events in self._poll.poll(timeout_ms):
            mask |= events
        return mask

    @property
    def connected(self) -> bool:
        return not self._events(0) & select.POLLHUP

    def wait_connected(self, timeout: float) -> bool:
        """Wait up to ``timeout`` s for a monitor to open the port."""
        steps = max(1, int(timeout / 0.05))
        for _ in range(steps):
            if not self._events(0) & select.POLLHUP:
                # pyserial empties its input just after opening: talk after that.
                time.sleep(OPEN_SETTLE)
                return True
            select.select([], [], [], 0.05)
        return False

    def wait_closed(self, timeout: float) -> bool:
        """Wait up to ``timeout`` s for the monitor to close the port."""
        steps = max(1, int(timeout / 0.05))
        for _ in range(steps):
            if self._events(0) & select.POLLHUP:
                return True
            select.select([], [], [], 0.05)
        return False

    def write(self, data: bytes) -> bool:
        """Send ``data``; False (nothing sent) if no monitor has the port open."""
        if not self.connected:
            return False
        view = memoryview(data)
        try:
            while view:
                view = view[os.write(self._master, view) :]
        except OSError:
            return False
        return True

    def commands(self) -> list[str]:
        """Command lines the host has sent since the last call (upper case)."""
        lines: list[str] = []
        while self._events(0) & select.POLLIN and self.connected:
            try:
                data = os.read(self._master, 4096)
            except OSError:
                break
            if not data:
                break
            lines.extend(text.strip().upper() for text, _cut in self._commands.feed(data))
        return lines

    def close(self) -> None:
        with contextlib.suppress(OSError):
            os.close(self._master)


class StreamPort:
    """Standard output as the robot's port, for ``--exec`` feeds; commands come on stdin."""

    name = "standard output"
    connected = True

    def __init__(self, out_fd: int = 1, in_fd: int | None = 0) -> None:
        self._out = out_fd
        self._in = in_fd
        self._commands = LineBuffer()

    def wait_connected(self, timeout: float) -> bool:
        return True

    def write(self, data: bytes) -> bool:
        view = memoryview(data)
        try:
            while view:
                view = view[os.write(self._out, view) :]
        except OSError:  # the reader went away (a broken pipe)
            self.connected = False
            return False
        return True

    def commands(self) -> list[str]:
        if self._in is None:
            return []
        lines: list[str] = []
        while select.select([self._in], [], [], 0)[0]:
            data = os.read(self._in, 4096)
            if not data:
                self._in = None
                break
            lines.extend(text.strip().upper() for text, _cut in self._commands.feed(data))
        return lines


class Port(Protocol):
    name: str

    @property
    def connected(self) -> bool: ...

    def wait_connected(self, timeout: float) -> bool: ...

    def write(self, data: bytes) -> bool: ...

    def commands(self) -> list[str]: ...


def drive(
    robot: SimulatedRobot,
    noise: LineNoise,
    port: Port,
    rate: float,
    boot: float = 0.1,
    say: Callable[[str], None] = lambda text: None,
) -> str:
    """Send the robot's run to ``port`` at ``rate`` lines a second (0: as fast as it takes).

    Waits for a monitor to open the port, then ``boot`` seconds (a board
    booting after the DTR reset), then talks.  ``PAUSE`` holds the run,
    ``RESUME`` continues it, ``STOP`` ends it with a ``STOPPED`` line.  If
    the monitor goes away the run waits for it and continues where it was.
    Returns ``"done"``, ``"stopped"`` or ``"lost"`` (the reader went away for good).
    """
    interval = 1.0 / rate if rate > 0 else 0.0
    _wait_for_monitor(port, say)
    time.sleep(boot)
    due = time.monotonic()
    for message in robot.messages():
        data = noise.wire(message)
        while data is not None and not port.write(data):
            if isinstance(port, StreamPort):
                return "lost"
            say("the monitor closed the port; waiting for it to come back")
            _wait_for_monitor(port, say)
        for command in port.commands():
            if command == "STOP":
                port.write(b"STOPPED" + EOL)
                return "stopped"
            if command == "PAUSE":
                if _paused(port) == "STOP":
                    port.write(b"STOPPED" + EOL)
                    return "stopped"
                due = time.monotonic()
        if interval:
            due += interval
            ahead = due - time.monotonic()
            if ahead > 0:
                time.sleep(ahead)
            elif ahead < -1.0:
                due = time.monotonic()  # far behind (a blocked port): do not burst
    return "done"


def _wait_for_monitor(port: Port, say: Callable[[str], None]) -> None:
    if not port.wait_connected(0):
        say(f"waiting for a monitor to open {port.name}")
        while not port.wait_connected(3600):
            pass


def _paused(port: Port) -> str:
    """Hold until RESUME or STOP arrives; return which."""
    while True:
        for command in port.commands():
            if command in ("RESUME", "STOP"):
                return command
        time.sleep(0.02)
