"""What the map view draws over the map, as data (no widget): layers, robots, owners.

:class:`Overlays` keeps one :class:`~ccpp_tui.ui.drawing.look.Layer` bit
mask per cell, the one robot's marker, and a fleet's owners and markers.
Each setter returns the map rows it changed, so the view repaints only those
(``None``: every row).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ccpp_tui.maps.grid import Cell
from ccpp_tui.ui.drawing.look import HEADINGS, Layer
from ccpp_tui.ui.drawing.trail import NONE

#: a marker: its cell and heading code (see :mod:`~ccpp_tui.ui.drawing.trail`)
Marker = tuple[Cell, int]


def marker(cell: Cell, heading: str | None) -> Marker:
    """A marker on ``cell`` facing ``heading`` (N, S, E, W, any case, or None)."""
    return cell, HEADINGS.get((heading or "").upper(), NONE)


@dataclass
class Overlays:
    """The overlays of a ``width x height`` map (see the module docstring)."""

    width: int
    height: int
    #: one uint8 of Layer bits per cell, indexed [y, x]
    layers: np.ndarray = field(init=False)
    #: the one robot's reported marker (it wins over the planner's position)
    robot: Marker | None = None
    #: a fleet: each cell's robot number (1-based; 0 for nobody's), or None
    owners: np.ndarray | None = None
    #: a fleet's markers: robot ``i + 1`` at index ``i``
    robots: tuple[Marker, ...] = ()

    def __post_init__(self) -> None:
        self.layers = np.zeros((self.height, self.width), dtype=np.uint8)

    def set_layer(self, layer: Layer, cells: Iterable[Cell] | np.ndarray) -> list[int]:
        """Make ``layer`` exactly ``cells`` (cells, or a (height, width) bool mask)."""
        mask = self.mask_of(cells)
        old = (self.layers & layer) != 0
        rows: list[int] = np.flatnonzero((old != mask).any(axis=1)).tolist()
        self.layers &= ~np.uint8(layer)
        self.layers[mask] |= np.uint8(layer)
        return rows

    def mask_of(self, cells: Iterable[Cell] | np.ndarray) -> np.ndarray:
        """A (height, width) bool mask of ``cells`` (or ``cells`` itself, if it is one)."""
        if isinstance(cells, np.ndarray) and cells.dtype == bool:
            if cells.shape != (self.height, self.width):
                raise ValueError(f"mask shape {cells.shape} is not the map's")
            return cells
        mask = np.zeros((self.height, self.width), dtype=bool)
        for x, y in cells:
            if 0 <= x < self.width and 0 <= y < self.height:
                mask[y, x] = True
        return mask

    def add_to_layer(self, layer: Layer, xy: np.ndarray) -> list[int]:
        """Add the cells of an (n, 2) array of x, y to ``layer``; those off the map are left."""
        xs, ys = xy[:, 0], xy[:, 1]
        inside = (xs >= 0) & (xs < self.width) & (ys >= 0) & (ys < self.height)
        xs, ys = xs[inside], ys[inside]
        self.layers[ys, xs] |= np.uint8(layer)
        rows: list[int] = np.unique(ys).tolist()
        return rows

    def set_robot(self, robot: Marker | None) -> set[int]:
        rows = _rows_of([self.robot] if self.robot else [])
        self.robot = robot
        return rows | _rows_of([robot] if robot else [])

    def set_owners(self, owners: np.ndarray | None) -> list[int] | None:
        """Set (a copy of) each cell's robot; ``None`` clears them."""
        old = self.owners
        if owners is not None:
            owners = np.array(owners, copy=True)
            if owners.shape != (self.height, self.width):
                raise ValueError(f"owners of shape {owners.shape}, map {self.height}x{self.width}")
        self.owners = owners
        if old is None or owners is None:
            return None if old is not owners else []
        rows: list[int] = np.flatnonzero((old != owners).any(axis=1)).tolist()
        return rows

    def set_robots(self, robots: Sequence[Marker]) -> set[int]:
        rows = _rows_of(self.robots)
        self.robots = tuple(robots)
        return rows | _rows_of(self.robots)


def _rows_of(markers: Iterable[Marker]) -> set[int]:
    return {cell[1] for cell, _ in markers}
