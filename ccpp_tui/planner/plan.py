"""What a planner hands over: the :class:`Plan`, its :class:`Move` s and their :class:`MoveKind`.

Every planner returns the same :class:`Plan`, so every export, the firmware,
the monitor and the app work with each.  A plan keeps its path packed (an
``(moves + 1, 2)`` int array and a byte of move code per position); the
lists of tuples that most callers read, :attr:`Plan.path` and
:attr:`Plan.kinds`, are built on first read and kept, since for a million
moves they cost about a tenth of the planning, which callers that only want
the metrics, or go straight to a file, need not pay.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from enum import Enum
from functools import cached_property
from typing import Any, NamedTuple

import numpy as np

from ccpp_tui.maps.grid import Cell
from ccpp_tui.planner.metrics import PlanStats, RobotModel, count_turns

# Move codes (:attr:`Plan.codes`).  A backtracking episode is a run of
# BACK_REVISIT moves over covered cells ending in one BACK_ARRIVE move onto the
# uncovered target, so the codes also say which moves were first visits.
START = 0
GREEDY = 1
BACK_REVISIT = 2
BACK_ARRIVE = 3


class MoveKind(str, Enum):
    """How the robot reached a cell of the path."""

    START = "start"
    GREEDY = "greedy"
    BACKTRACK = "backtrack"


#: The kind of each move code.
_KIND_OF_CODE = (MoveKind.START, MoveKind.GREEDY, MoveKind.BACKTRACK, MoveKind.BACKTRACK)
_KIND_ARRAY = np.array(_KIND_OF_CODE, dtype=object)
#: The JSON text of each move code's kind.
_KIND_JSON = tuple(json.dumps(kind.value) for kind in _KIND_OF_CODE)
#: positions (or move codes) :meth:`Plan.json_text` formats at once, 16 bytes of
#: scratch each, so the scratch stays a few megabytes on any map
JSON_ROWS = 1 << 18
#: ``json.dumps(..., separators=(",", ":"))``'s encoder.
_COMPACT_JSON = json.JSONEncoder(separators=(",", ":"))
_NO_FIELDS: Mapping[str, object] = {}


class PlannerState(str, Enum):
    """Where a planner's state machine is."""

    COVERING = "covering"  # the next move is a greedy one (or a search)
    BACKTRACKING = "backtracking"  # part-way along a backtrack path
    DONE = "done"  # no uncovered free cell is reachable


class Move(NamedTuple):
    """One move: the robot arrived on ``cell`` as move number ``step``.

    A named tuple rather than a frozen dataclass: a planner's ``step()``
    makes one per move, and a tuple is built in a third of the time.
    """

    step: int
    cell: Cell
    kind: MoveKind
    revisit: bool


@dataclass(frozen=True, eq=False)
class Plan:
    """A finished (or partial) coverage plan.

    ``xy`` is the path as an ``(moves + 1, 2)`` int array of ``(x, y)``, the
    start first; ``codes`` holds one move code per position (``START``,
    ``GREEDY``, ``BACK_REVISIT``, ``BACK_ARRIVE``).  ``searched`` counts the
    cells the planner's backtracking searches expanded.
    """

    width: int
    height: int
    start: Cell
    order: str
    xy: np.ndarray
    codes: bytes
    unreachable: list[Cell]
    stats: PlanStats
    searched: int = 0

    @cached_property
    def path(self) -> list[Cell]:
        """The path as ``(x, y)`` tuples, built on first read."""
        return cells_along(self.xy, max(self.width, self.height))

    @cached_property
    def kinds(self) -> list[MoveKind]:
        """How the robot reached each cell of :attr:`path`, built on first read."""
        return kinds_of(self.codes)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Plan):
            return NotImplemented
        return (
            (self.width, self.height, self.start, self.order, self.codes)
            == (other.width, other.height, other.start, other.order, other.codes)
            and np.array_equal(self.xy, other.xy)
            and (self.unreachable, self.stats, self.searched)
            == (other.unreachable, other.stats, other.searched)
        )

    __hash__ = None  # type: ignore[assignment]  # mutable contents: not hashable

    def to_json(self) -> dict[str, Any]:
        """The JSON object ``ccpp-tui plan --json`` prints (as :meth:`json_text` writes it)."""
        return {
            "map": {"width": self.width, "height": self.height},
            "start": list(self.start),
            "order": self.order,
            "path": self.xy.tolist(),
            "kinds": [kind.value for kind in self.kinds],
            "unreachable": [list(cell) for cell in self.unreachable],
            "stats": self.stats.to_dict(),
        }

    def json_text(
        self, extra: Mapping[str, object] = _NO_FIELDS, rows: int = JSON_ROWS
    ) -> Iterator[str]:
        """``json.dumps(self.to_json() | extra, separators=(",", ":"))``, in pieces to write.

        The path and its kinds go from the packed arrays, ``rows`` positions
        at a time, into text built by whole-array numpy operations (a list
        of every position, as ``to_json`` builds, costs ten times the packed
        arrays, and ``json.dump`` encodes in Python).  Same text, key order
        included.
        """
        encode = _COMPACT_JSON.encode
        size = {"width": self.width, "height": self.height}
        yield encode({"map": size, "start": list(self.start), "order": self.order})[:-1]
        yield ',"path":'
        yield from path_json(self.xy, rows)
        yield ',"kinds":'
        yield from kinds_json(self.codes, rows)
        yield ',"unreachable":' + encode([list(cell) for cell in self.unreachable])
        yield ',"stats":' + encode(self.stats.to_dict())
        for key, value in extra.items():
            yield "," + encode(key) + ":" + encode(value)
        yield "}"


def path_json(xy: np.ndarray, rows: int = JSON_ROWS) -> Iterator[str]:
    """The JSON list of ``[x, y]`` lists of path ``xy``, in pieces of ``rows`` positions.

    The text of each position is looked up in two tables, ``[x,`` by ``x``
    and ``y],`` by ``y`` (each entry NUL-padded words, so that a lookup is a
    gather of machine words), and the padding is deleted from a piece's
    bytes in one C loop: some twenty times as fast as printf-style
    formatting of each position, and the same digits as ``json.dumps``.
    """
    yield "["
    if len(xy):
        numbers = range(int(xy.min()), int(xy.max()) + 1)
        left = _word_rows([f"[{number}," for number in numbers])
        right = _word_rows([f"{number}]," for number in numbers])
        words = left.shape[1]
        for first in range(0, len(xy), rows):
            part = xy[first : first + rows] - numbers.start
            text = np.empty((len(part), 2 * words), dtype=np.uint64)
            text[:, :words] = left[part[:, 0]]
            text[:, words:] = right[part[:, 1]]
            yield _unpadded(text, first)
    yield "]"


def kinds_json(codes: bytes, rows: int = JSON_ROWS) -> Iterator[str]:
    """The JSON list of the kind of each move code, in pieces of ``rows`` codes."""
    yield "["
    table = _word_rows([kind + "," for kind in _KIND_JSON])
    packed = np.frombuffer(codes, dtype=np.uint8)
    for first in range(0, len(packed), rows):
        yield _unpadded(table[packed[first : first + rows]], first)
    yield "]"


def _word_rows(texts: list[str]) -> np.ndarray:
    """ASCII ``texts`` as rows of 8-byte words, each text NUL-padded to the longest's words."""
    width = -(-max(map(len, texts)) // 8) * 8
    table: np.ndarray = np.array(texts, dtype=f"S{width}").view(np.uint64)
    return table.reshape(len(texts), width // 8)


def _unpadded(text: np.ndarray, first: int) -> str:
    """A piece of a JSON list from rows of ``text`` that each end in a comma; NULs dropped.

    The list's last comma goes, and a piece after the first (its first row
    ``first`` > 0) begins with one.
    """
    piece = text.tobytes().translate(None, b"\0")[:-1].decode("ascii")
    return "," + piece if first else piece


#: moves between two of :class:`PlanPrefixes`' running counts
PREFIX_CHUNK = 1 << 16


class PlanPrefixes:
    """The metrics of every prefix of a plan's path, each in O(:data:`PREFIX_CHUNK`) work.

    A planner's ``stats()`` counts the turns of its path so far move by move,
    which takes a second at 16 million moves: too long for a panel that shows
    them after every step.  This keeps the running turns, revisits and
    backtracks at every :data:`PREFIX_CHUNK`-th move of the whole path
    (worked out once, a chunk at a time) and counts only the rest when asked.
    A planner's path after ``k`` moves is the first ``k`` moves of its plan,
    so these are its ``stats()`` at any move.
    """

    def __init__(self, plan: Plan, chunk: int | None = None) -> None:
        self.plan = plan
        #: moves between two running counts (:data:`PREFIX_CHUNK` unless given)
        self.chunk = chunk or PREFIX_CHUNK
        self._codes = np.frombuffer(plan.codes, dtype=np.uint8)
        #: (turns, revisits, backtracks) of the first ``j * chunk`` moves
        self._counts = [(0, 0, 0)]
        for end in range(self.chunk, len(plan.xy), self.chunk):
            self._counts.append(self._counted(end - self.chunk, end))

    def _counted(self, begin: int, moves: int) -> tuple[int, int, int]:
        """The counts of the first ``moves`` moves, from those of the first ``begin``."""
        turns, revisits, backtracks = self._counts[begin // self.chunk]
        # Moves begin - 1 .. moves - 1: the turns between each two of them from move begin on.
        turns += count_turns(self.plan.xy[max(begin - 1, 0) : moves + 1])
        codes = self._codes[begin + 1 : moves + 1]
        revisits += int(np.count_nonzero(codes == BACK_REVISIT))
        backtracks += int(np.count_nonzero(codes == BACK_ARRIVE))
        return turns, revisits, backtracks

    def stats(self, moves: int, covered: int, robot: RobotModel) -> PlanStats:
        """The metrics after ``moves`` moves, ``covered`` cells covered then."""
        whole = self.plan.stats
        turns, revisits, backtracks = self._counted(moves - moves % self.chunk, moves)
        return PlanStats(
            moves=moves,
            covered=covered,
            reachable=whole.reachable,
            unreachable=whole.unreachable,
            coverage=covered / whole.reachable,
            revisits=revisits,
            turns=turns,
            backtracks=backtracks,
            seconds=whole.seconds,
            drive_seconds=robot.drive_seconds(moves, turns),
        )


def path_arrays(path: list[Cell], kinds: list[MoveKind]) -> tuple[np.ndarray, bytes]:
    """``(xy, codes)`` for a :class:`Plan` from a path and its kinds.

    For planners and tests that build the path as a list; a backtracking move
    onto a cell not visited before is coded ``BACK_ARRIVE``.
    """
    xy = np.asarray(path, dtype=np.intp).reshape(-1, 2)
    code_of = {MoveKind.START: START, MoveKind.GREEDY: GREEDY, MoveKind.BACKTRACK: BACK_REVISIT}
    codes = bytearray(code_of[kind] for kind in kinds)
    seen: set[Cell] = set()
    for index, cell in enumerate(path):
        if codes[index] == BACK_REVISIT and cell not in seen:
            codes[index] = BACK_ARRIVE
        seen.add(cell)
    return xy, bytes(codes)


#: cells :func:`cells_along` makes in one C loop (some milliseconds): other threads run between
CELLS_AT_ONCE = 1 << 16


def cells_along(xy: np.ndarray, side: int) -> list[Cell]:
    """``xy`` as a list of ``(x, y)`` tuples, built in C loops.

    The coordinates come from one shared int object per value (an object
    array of ``0 .. side - 1``), not two fresh ints per cell: a third faster,
    and 64 MB less for a million moves.  The loops take :data:`CELLS_AT_ONCE`
    cells at a time: one C loop over a 4096x4096 map's 16.5 million holds the
    interpreter for seconds, and a thread that builds the list would freeze
    the app's screen that long.
    """
    numbers = np.arange(side).astype(object)
    cells: list[Cell] = []
    for begin in range(0, len(xy), CELLS_AT_ONCE):
        part = xy[begin : begin + CELLS_AT_ONCE]
        cells += zip(numbers[part[:, 0]].tolist(), numbers[part[:, 1]].tolist(), strict=True)
    return cells


def step_table(values: dict[tuple[int, int], int], other: int) -> np.ndarray:
    """``values`` by step ``(dx, dy)``, indexed as :func:`step_indices` numbers steps.

    The steps not in ``values``, and every step :func:`step_indices` does not
    number, look up ``other``.
    """
    table = np.full(9, other, dtype=np.uint8)
    for (dx, dy), value in values.items():
        table[3 * (dx + 1) + (dy + 1)] = value
    return table


def step_indices(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each move of path ``xy`` as ``3 * (dx + 1) + (dy + 1)``, and which are one orthogonal step.

    A move that is not (a jump, a stay) gets 0, the index of the step
    (-1, -1), which no 4-connected path takes: with :func:`step_table` every
    move, as whole arrays, looks up a value.
    """
    dx, dy = np.diff(xy[:, 0]), np.diff(xy[:, 1])
    unit = np.abs(dx) + np.abs(dy) == 1
    index = 3 * dx + dy + 4
    index[~unit] = 0
    return index, unit


def kinds_of(codes: bytes) -> list[MoveKind]:
    """The :class:`MoveKind` of each move code."""
    kinds: list[MoveKind] = _KIND_ARRAY[np.frombuffer(codes, dtype=np.uint8)].tolist()
    return kinds
