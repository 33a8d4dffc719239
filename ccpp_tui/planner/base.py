"""What every planner shares: the :class:`Planner` interface and the paper's vocabulary.

Every planner of :mod:`ccpp_tui.planner.registry` has the stepping interface of
:class:`Planner`, so the app steps it, the CLI runs it to the end and the tests
assert on each move, whichever algorithm it is.  The vocabulary is Gajjar et al.'s:
the direction order (section IV's tie-break), the initial C-cost of section II and
Figure 1, and the packed cell entries (``cost + 16 * state``) that every stepping
planner keeps, read here as whole-map and per-row views for the map view.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner.metrics import PlanStats, RobotModel
from ccpp_tui.planner.plan import (
    Move,
    MoveKind,
    Plan,
    PlannerState,
    cells_along,
    kinds_of,
)

DEFAULT_ORDER = "NSEW"


# Cell states, as :meth:`GridViews.row_covered` reports them.
FREE = 0


COVERED = 1


BLOCKED = 2


# A flat ``_cells`` entry is ``cost + 16 * state``: free cells are below 16,
# covered ones from 16 to 31, blocked ones from 32 to 47.  Covering a cell
# adds COVER_TAG; its neighbours' costs rise by adding 1.
COST_MASK = 15


COVER_TAG = 16


# bytes.translate table: a flat cell entry (no search marks) -> its state.
STATE_OF_ENTRY = bytes(min(entry >> 4, 255) for entry in range(256))


def count_neighbours(padded: np.ndarray) -> np.ndarray:
    """For each inner cell of a padded bool mask, how many of its 8 neighbours are set."""
    height, width = padded.shape[0] - 2, padded.shape[1] - 2
    counts = np.zeros((height, width), dtype=np.intp)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dx or dy:
                counts += padded[1 + dy : height + 1 + dy, 1 + dx : width + 1 + dx]
    return counts


def initial_costs(blocked: np.ndarray) -> np.ndarray:
    """Section II's C-cost of every cell of a map before anything is covered.

    The number of each cell's 8 neighbours that are obstacles or outside the
    map, as an (height, width) int array; the planner starts from the same.
    """
    height, width = blocked.shape
    padded = np.ones((height + 2, width + 2), dtype=bool)
    padded[1:-1, 1:-1] = blocked
    return count_neighbours(padded)


def check_order(order: str) -> str:
    """Normalise a direction order; it must be a permutation of ``NSEW``."""
    normal = order.upper()
    if sorted(normal) != sorted(DEFAULT_ORDER):
        raise ValueError(f"direction order must be a permutation of NSEW, got {order!r}")
    return normal


class GridViews:
    """The views of a planner's flat cell entries that the map view, the panel and the stats read.

    A subclass keeps ``grid`` and ``_pw`` (the padded width) and provides
    ``_cell_entries()`` (its padded ``cost + 16 * state`` entries, row by row
    from the bottom) and ``path_xy()`` and ``path_codes()``.
    """

    grid: Grid
    _pw: int

    def _cell_entries(self) -> Sequence[int]:
        raise NotImplementedError

    def path_xy(self) -> np.ndarray:
        raise NotImplementedError

    def path_codes(self) -> bytes:
        raise NotImplementedError

    def cost(self, x: int, y: int) -> int | None:
        """The C-cost of cell (x, y) now; ``None`` (infinite) for an obstacle."""
        entry = self._cell_entries()[(y + 1) * self._pw + x + 1]
        return None if entry >> 4 == BLOCKED else entry & COST_MASK

    def is_covered(self, x: int, y: int) -> bool:
        return self._cell_entries()[(y + 1) * self._pw + x + 1] >> 4 == COVERED

    def row_costs(self, y: int, x0: int = 0, x1: int | None = None) -> list[int]:
        """C-costs of row ``y``, columns ``x0`` to ``x1`` (exclusive); ignore obstacle entries."""
        base = (y + 1) * self._pw + 1
        row = self._cell_entries()[base + x0 : base + (self.grid.width if x1 is None else x1)]
        return [entry & COST_MASK for entry in row]

    def row_covered(self, y: int, x0: int = 0, x1: int | None = None) -> bytes:
        """Covered flags (1) of row ``y`` from ``x0`` to ``x1``; 0 free, 2 obstacle."""
        base = (y + 1) * self._pw + 1
        row = self._cell_entries()[base + x0 : base + (self.grid.width if x1 is None else x1)]
        return bytes(row).translate(STATE_OF_ENTRY)

    def path_kinds(self) -> list[MoveKind]:
        return kinds_of(self.path_codes())

    def _entries(self) -> np.ndarray:
        """The inner (height, width) block of the flat cell entries, as an array."""
        height, width = self.grid.height, self.grid.width
        entries = np.array(self._cell_entries(), dtype=np.intp)
        return entries.reshape(height + 2, width + 2)[1:-1, 1:-1]

    def cost_grid(self) -> np.ndarray:
        """All C-costs as an (height, width) int array, ``-1`` for obstacles (infinite)."""
        cost = self._entries() & COST_MASK
        return np.where(self.grid.blocked, -1, cost.astype(np.int64))

    def covered_grid(self) -> np.ndarray:
        """The covered mask as an (height, width) bool array."""
        covered: np.ndarray = self._entries() >> 4 == COVERED
        return covered

    def path_cells(self) -> list[Cell]:
        return cells_along(self.path_xy(), max(self.grid.size))


class Planner(Protocol):
    """What the app, the exports and the commands use of a planner."""

    grid: Grid
    start: Cell
    order: str

    @property
    def searched(self) -> int: ...

    @property
    def state(self) -> PlannerState: ...
    @property
    def done(self) -> bool: ...
    @property
    def steps(self) -> int: ...
    @property
    def position(self) -> Cell: ...
    @property
    def last_move(self) -> Move: ...
    @property
    def covered_count(self) -> int: ...

    def reset(self) -> None: ...
    def step(self) -> Move | None: ...
    def step_back(self) -> Move | None: ...
    def advance(self, moves: int) -> int: ...
    def run(self, max_moves: int | None = None) -> Plan: ...
    def move_at(self, step: int) -> Move: ...
    def cost(self, x: int, y: int) -> int | None: ...
    def is_covered(self, x: int, y: int) -> bool: ...
    def row_costs(self, y: int, x0: int = 0, x1: int | None = None) -> list[int]: ...
    def row_covered(self, y: int, x0: int = 0, x1: int | None = None) -> bytes: ...
    def cost_grid(self) -> np.ndarray: ...
    def covered_grid(self) -> np.ndarray: ...
    def reachable_count(self) -> int: ...
    def backtrack_starts(self) -> list[int]: ...
    def path_xy(self) -> np.ndarray: ...
    def path_codes(self) -> bytes: ...
    def path_kinds(self) -> list[MoveKind]: ...
    def stats(self, seconds: float | None = None, robot: RobotModel | None = None) -> PlanStats: ...
    def plan(self, seconds: float | None = None, robot: RobotModel | None = None) -> Plan: ...
