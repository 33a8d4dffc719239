"""Metrics of a coverage path and the robot model that turns them into drive time.

All metrics are computed from the path with numpy, so they cost O(moves)
vectorised work once, not bookkeeping inside the planner's hot loop.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

from ccpp_tui.planner.kernels import kernel

#: The range of each robot model number, as ``--cell-size``, ``--speed`` and
#: ``--turn-time`` take them: finite, so the drive time, the JSON and the
#: sketch's millisecond constants are finite numbers too.  A cell from 1 mm
#: to 100 m and a speed from 1 mm/s to 100 m/s keep one cell's drive time
#: within 100,000 s, which fits the sketch's 32-bit milliseconds.
ROBOT_LIMITS: dict[str, tuple[float, float]] = {
    "cell_size": (0.001, 100.0),
    "speed": (0.001, 100.0),
    "turn_seconds": (0.0, 3600.0),
}


@dataclass(frozen=True)
class RobotModel:
    """How long the robot takes to drive and to turn.

    The paper optimises for coverage time; its robot drives one footprint per
    move and stops to turn.  The defaults describe a small differential-drive
    cleaning robot: a 0.25 m footprint, 0.2 m/s, 1 s per 90 degree turn.
    """

    cell_size: float = 0.25
    speed: float = 0.2
    turn_seconds: float = 1.0

    def __post_init__(self) -> None:
        for field in fields(self):
            value = getattr(self, field.name)
            low, high = ROBOT_LIMITS[field.name]
            if not (math.isfinite(value) and low <= value <= high):
                raise ValueError(f"{field.name} must be from {low:g} to {high:g}, got {value!r}")

    def drive_seconds(self, moves: int, turns: int) -> float:
        return moves * self.cell_size / self.speed + turns * self.turn_seconds


@dataclass(frozen=True)
class PlanStats:
    """The numbers ``ccpp-tui plan`` reports (the JSON ``stats`` object)."""

    moves: int
    covered: int
    reachable: int
    unreachable: int
    coverage: float
    revisits: int
    turns: int
    backtracks: int
    seconds: float
    drive_seconds: float

    def to_dict(self) -> dict[str, int | float]:
        return asdict(self)


def count_turns(xy: np.ndarray) -> int:
    """Heading changes along a path of ``(x, y)`` rows: 90 degrees is 1, 180 degrees is 2.

    The first move sets the heading and is not a turn.
    """
    if len(xy) < 3:
        return 0
    # One layout and type, so that one compiled version serves every caller.
    return int(_turns(np.ascontiguousarray(xy, dtype=np.int64)))


@kernel
def _turns(xy: np.ndarray) -> int:
    """:func:`count_turns` in one pass over the path."""
    turns = 0
    previous = -1
    for i in range(1, xy.shape[0]):
        dx = xy[i, 0] - xy[i - 1, 0]
        dy = xy[i, 1] - xy[i - 1, 1]
        # Headings clockwise: N=0, E=1, S=2, W=3, from the unit steps (dx, dy).
        heading = 0 if dy == 1 else 1 if dx == 1 else 2 if dy == -1 else 3
        if previous >= 0:
            change = (heading - previous) % 4
            turns += 2 if change == 2 else 1 if change else 0
        previous = heading
    return turns
