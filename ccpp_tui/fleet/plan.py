"""What the fleet planner hands over: a :class:`FleetPlan` of one :class:`RobotPlan` per robot.

Each robot's path is an ordinary :class:`~ccpp_tui.planner.Plan` in the
map's coordinates (so every export takes it as it takes one robot's), plus
its waits on the fleet's clock (:mod:`ccpp_tui.fleet.schedule`).  A
one-robot fleet keeps the plan exactly as ``ccpp-tui plan`` made it before
there were fleets, and writes exactly its JSON.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from ccpp_tui.maps.grid import Cell
from ccpp_tui.planner.metrics import RobotModel
from ccpp_tui.planner.plan import Plan, kinds_json, path_json

_COMPACT_JSON = json.JSONEncoder(separators=(",", ":"))
_NO_FIELDS: Mapping[str, object] = {}


@dataclass(frozen=True, eq=False)
class RobotPlan:
    """One robot of a fleet: its number (from 1), its path, and its waits.

    ``waits`` are ``(position, seconds)``: a planned stop of that long on the
    path's cell at ``position`` before the next move, in exact seconds (the
    fleet's clock is exact, :mod:`ccpp_tui.fleet.schedule`; the JSON rounds).
    ``plan.stats`` are the path's own (``drive_seconds`` without the waits); ``covered`` counts the
    cells of the robot's territory the path covers.
    """

    number: int
    plan: Plan
    waits: tuple[tuple[int, Fraction], ...]
    territory_cells: int

    @property
    def start(self) -> Cell:
        return self.plan.start

    @property
    def wait_seconds(self) -> float:
        return float(sum(seconds for _, seconds in self.waits))

    @property
    def drive_seconds(self) -> float:
        """The path's drive time with the waits: when this robot is done."""
        return self.plan.stats.drive_seconds + self.wait_seconds

    def stats_json(self) -> dict[str, int | float]:
        stats = self.plan.stats
        return {
            "moves": stats.moves,
            "covered": stats.covered,
            "territory": self.territory_cells,
            "revisits": stats.revisits,
            "turns": stats.turns,
            "backtracks": stats.backtracks,
            "wait_seconds": self.wait_seconds,
            "drive_seconds": self.drive_seconds,
        }


@dataclass(frozen=True, eq=False)
class FleetPlan:
    """K robots' plans over one map, their territories and the fleet's numbers.

    ``territories`` is the ``(height, width)`` array of each cell's robot
    number from 1, 0 for cells in no territory (obstacles, other
    components).  ``reachable`` counts the cells of the starts' component,
    ``covered`` those of them some path covers; ``seconds`` is the planning
    time.
    """

    width: int
    height: int
    order: str
    planner: str
    robot: RobotModel
    robots: tuple[RobotPlan, ...]
    territories: np.ndarray
    unreachable: list[Cell]
    reachable: int
    covered: int
    seconds: float

    @property
    def makespan_seconds(self) -> float:
        """When the last robot is done: the fleet's drive time."""
        return max(robot.drive_seconds for robot in self.robots)

    @property
    def sum_seconds(self) -> float:
        return math.fsum(robot.drive_seconds for robot in self.robots)

    @property
    def lower_bound_seconds(self) -> float:
        """No makespan is shorter: each robot steps onto its share of the cells, turning never.

        Every reachable cell but the K starts needs a move onto it, so some
        robot makes at least ``ceil((reachable - K) / K)`` moves.
        """
        count = len(self.robots)
        moves = -(-(self.reachable - count) // count)
        return self.robot.drive_seconds(moves, 0)

    @property
    def coverage(self) -> float:
        return self.covered / self.reachable

    def territories_json(self) -> list[list[list[int]]]:
        """Each row's territories from the bottom row up, as ``[robot, run length]`` pairs."""
        rows = []
        for row in self.territories:
            change = np.flatnonzero(np.diff(row)) + 1
            begins = np.concatenate([[0], change])
            lengths = np.diff(np.concatenate([begins, [len(row)]]))
            rows.append(np.stack([row[begins], lengths], axis=1).tolist())
        return rows

    def fleet_json(self) -> dict[str, Any]:
        return {
            "robots": len(self.robots),
            "planner": self.planner,
            "reachable": self.reachable,
            "covered": self.covered,
            "coverage": self.coverage,
            "makespan_seconds": self.makespan_seconds,
            "sum_seconds": self.sum_seconds,
            "lower_bound_seconds": self.lower_bound_seconds,
            "seconds": self.seconds,
            "territories": self.territories_json(),
        }

    def to_json(self) -> dict[str, Any]:
        """The JSON object ``ccpp-tui plan --robots K --json`` prints (see :meth:`json_text`)."""
        data: dict[str, Any] = json.loads("".join(self.json_text()))
        return data

    def json_text(
        self, extra: Mapping[str, object] = _NO_FIELDS, rows: int = 1 << 16
    ) -> Iterator[str]:
        """The plan's JSON text in pieces to write; one robot's is its plan's, as it always was.

        For a fleet: ``map``, ``order``, ``robots`` (each with ``robot``,
        ``start``, ``path``, ``kinds``, ``waits`` and ``stats``),
        ``unreachable``, ``fleet``, then ``extra``.
        """
        if len(self.robots) == 1:
            yield from self.robots[0].plan.json_text(extra, rows)
            return
        encode = _COMPACT_JSON.encode
        size = {"width": self.width, "height": self.height}
        yield encode({"map": size, "order": self.order})[:-1] + ',"robots":['
        for index, robot in enumerate(self.robots):
            yield ("," if index else "") + encode({"robot": robot.number})[:-1]
            yield ',"start":' + encode(list(robot.start)) + ',"path":'
            yield from path_json(robot.plan.xy, rows)
            yield ',"kinds":'
            yield from kinds_json(robot.plan.codes, rows)
            yield ',"waits":' + encode([[at, float(seconds)] for at, seconds in robot.waits])
            yield ',"stats":' + encode(robot.stats_json()) + "}"
        yield '],"unreachable":' + encode([list(cell) for cell in self.unreachable])
        yield ',"fleet":' + encode(self.fleet_json())
        for key, value in extra.items():
            yield "," + encode(key) + ":" + encode(value)
        yield "}"
