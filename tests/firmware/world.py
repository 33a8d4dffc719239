"""The world around an emulated streaming robot: obstacles the map lacks, and a reset button.

    python world.py HARNESS FIRMWARE.elf [--obstacle X,Y ...] [--reset-after STEP] [--pin E4]

Runs ``uart_harness FIRMWARE.elf --control`` and passes the host's bytes
(standard input) to the robot's UART and the robot's lines to standard
output, so ``ccpp-tui monitor MAP --exec "python world.py ..."`` drives it.
It reads both directions the way the robot's surroundings would know them:
the moves the host streams and the robot's own reports say which cell the
robot drives into next, and when that cell is one of the obstacles the
bump pin is pressed before the robot gets there (and let go once it reports
``OBS``).  ``--reset-after STEP`` resets the AVR once, right after the robot
reports that step.  The harness stops after each line the robot sends until
told to go on, so none of this races the emulation.
"""

from __future__ import annotations

import argparse
import os
import select
import subprocess
import sys

from ccpp_tui.robot.checked import unframe
from ccpp_tui.robot.feeder import STEP_OF
from ccpp_tui.robot.protocol import LineBuffer


def cell_argument(text: str) -> tuple[int, int]:
    x, y = text.split(",")
    return int(x), int(y)


class Surroundings:
    """What the world knows of the robot: its cell, route and step, and the moves it was sent."""

    def __init__(self, obstacles: set[tuple[int, int]], reset_after: int | None) -> None:
        self.obstacles = obstacles
        self.reset_after = reset_after
        self.moves: dict[tuple[int, int], str] = {}  # (route, step before the move) -> heading
        self.route = 0
        self.step = 0
        self.cell: tuple[int, int] | None = None
        self.pressed = False
        self.backed_off_route: int | None = None  # after OBS: the route it gave up

    def host_line(self, line: str) -> None:
        body = unframe(line)
        if body is None or not body.startswith("MOVES,"):
            return
        _kind, _hseq, route, start, _last, letters = body.split(",")
        for index, letter in enumerate(letters):
            self.moves[(int(route), int(start) + index)] = letter

    def robot_line(self, line: str) -> list[str]:
        """The controls to give the harness after the robot sent ``line``."""
        body = unframe(line)
        controls: list[str] = []
        if body is None:
            return controls
        fields = body.split(",")
        kind = fields[0]
        if kind == "ACK":
            self.route, self.step = int(fields[3]), int(fields[4])
        elif kind == "HERE" and len(fields) == 8:
            self.route, self.step = int(fields[3]), int(fields[4])
            self.cell = (int(fields[5]), int(fields[6]))
        elif kind == "POS":
            self.step, self.cell = int(fields[2]), (int(fields[3]), int(fields[4]))
            if self.step == self.reset_after:
                self.reset_after = None
                controls.append("reset")
        elif kind == "OBS":
            # The robot backed up off the obstacle: the bumper is free until it drives on.
            self.step = int(fields[2])
            self.backed_off_route = self.route
        elif kind == "READY":
            self.route = 0
        return controls

    def bumper(self) -> bool:
        """True if the robot's next move drives into an obstacle."""
        letter = self.moves.get((self.route, self.step))
        if self.route == self.backed_off_route or letter is None or self.cell is None:
            return False
        dx, dy = STEP_OF[letter]
        return (self.cell[0] + dx, self.cell[1] + dy) in self.obstacles


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("harness")
    parser.add_argument("firmware")
    parser.add_argument("--obstacle", type=cell_argument, action="append", default=[])
    parser.add_argument("--reset-after", type=int, default=None)
    parser.add_argument("--pin", default="E4", help="the bump pin (E4 is the Mega's pin 2)")
    args = parser.parse_args()
    world = Surroundings(set(args.obstacle), args.reset_after)
    control_read, control_write = os.pipe()
    harness = subprocess.Popen(
        [args.harness, args.firmware, "--control"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        pass_fds=(3,),
        preexec_fn=lambda: os.dup2(control_read, 3),
    )
    os.close(control_read)
    assert harness.stdin is not None and harness.stdout is not None
    robot_out = harness.stdout.fileno()
    host_in: int | None = sys.stdin.fileno()
    host_lines, robot_lines = LineBuffer(), LineBuffer()
    while True:
        readable = [fd for fd in (robot_out, host_in) if fd is not None]
        ready, _, _ = select.select(readable, [], [])
        if host_in in ready:
            data = os.read(host_in, 4096)
            if not data:
                host_in = None
                harness.stdin.close()
            else:
                for text, _cut in host_lines.feed(data):
                    world.host_line(text)
                harness.stdin.write(data)
                harness.stdin.flush()
        if robot_out in ready:
            data = os.read(robot_out, 4096)
            if not data:
                break
            os.write(sys.stdout.fileno(), data)
            for text, _cut in robot_lines.feed(data):
                controls = world.robot_line(text)
                if world.bumper() != world.pressed:
                    world.pressed = not world.pressed
                    controls.append(f"{'press' if world.pressed else 'release'} {args.pin}")
                try:
                    os.write(control_write, "".join(c + "\n" for c in [*controls, "go"]).encode())
                except BrokenPipeError:
                    break
    return harness.wait()


if __name__ == "__main__":
    sys.exit(main())
