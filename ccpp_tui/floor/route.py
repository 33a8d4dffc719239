"""The metric path: a plan's cells with edge passes spliced in, as the metric exports write it.

A :class:`Route` is the plan's path of cell centres, in the grid's
:class:`~ccpp_tui.maps.grid.MapFrame`, with :class:`Excursion` s: at a position
of the path the robot leaves its cell, follows a link and an edge pass,
comes back to the same cell centre and goes on with the plan.  A route
without excursions is the plan's path exactly as before.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from ccpp_tui.floor.sweep import floor_covered
from ccpp_tui.maps.grid import MapFrame
from ccpp_tui.planner import Plan

#: Pose kinds of an excursion (a cell pose keeps its move's kind).
LINK = "link"
EDGE = "edge"
POCKET = "pocket"
#: The pose kinds of :attr:`Excursion.kinds`, by code: joining, along an edge, and the cells
#: of a pocket no cell move reaches (:mod:`ccpp_tui.floor.pockets`).
EXCURSION_KINDS = (LINK, EDGE, POCKET)


@dataclass(frozen=True, eq=False)
class Excursion:
    """Poses the robot drives after cell ``after`` of the path, before it takes that cell again.

    ``xy`` is ``(m, 2)`` map-frame metres, ``kinds`` an ``(m,)`` index into
    :data:`EXCURSION_KINDS`.  The last pose is the cell's centre again, or, for a shortcut
    (``rejoin`` set), the centre of the cell at position ``rejoin``: the positions between
    are not driven, and the path goes on after ``rejoin``.
    """

    after: int
    xy: np.ndarray
    kinds: np.ndarray
    rejoin: int | None = None

    @property
    def resumes(self) -> int:
        """The path position whose cell centre the excursion ends on."""
        return self.after if self.rejoin is None else self.rejoin


@dataclass(frozen=True)
class CellPiece:
    """Positions ``start..stop-1`` of the plan's path."""

    start: int
    stop: int


@dataclass(frozen=True, eq=False)
class Route:
    """The plan's path in ``frame``, with ``excursions`` ordered by the position they leave
    (none leaving from a position a shortcut skips)."""

    plan: Plan
    frame: MapFrame
    excursions: list[Excursion] = field(default_factory=list)

    @property
    def poses(self) -> int:
        skipped = sum(excursion.resumes - excursion.after for excursion in self.excursions)
        return len(self.plan.xy) - skipped + sum(len(excursion.xy) for excursion in self.excursions)

    def pieces(self) -> Iterator[CellPiece | Excursion]:
        """The route in order: runs of cells and the excursions between them."""
        start = 0
        for excursion in self.excursions:
            yield CellPiece(start, excursion.after + 1)
            yield excursion
            start = excursion.resumes + 1
        yield CellPiece(start, len(self.plan.xy))

    def cell_centre(self, position: int) -> np.ndarray:
        """Map-frame metres of the centre of the path's cell at ``position``."""
        centre: np.ndarray = self.frame.centres(self.plan.xy[position : position + 1])[0]
        return centre

    def floor_covered(self) -> float | None:
        """The share of the floor the whole path sweeps a cell wide; ``None`` without a floor."""
        floor = self.frame.floor
        if floor is None:
            return None
        return floor_covered(floor, floor.from_map(self.points()), self.frame.cell_size)

    def points(self) -> np.ndarray:
        """Every pose's map-frame position, ``(poses, 2)``, built whole (for checks, pictures)."""
        parts: list[np.ndarray] = []
        for piece in self.pieces():
            if isinstance(piece, CellPiece):
                parts.append(self.frame.centres(self.plan.xy[piece.start : piece.stop]))
            else:
                parts.append(piece.xy)
        return np.concatenate(parts) if parts else np.zeros((0, 2))

    def length(self) -> float:
        """The metres driven along the route."""
        points = self.points()
        return float(np.hypot(*np.diff(points, axis=0).T).sum()) if len(points) > 1 else 0.0


def excursion_yaws(excursion: Excursion, before: np.ndarray) -> np.ndarray:
    """Map-frame yaw of each excursion pose: the heading of the move into it from the pose before.

    ``before`` is the position the excursion leaves from (its cell's centre).
    """
    points = np.concatenate((before.reshape(1, 2), excursion.xy))
    steps = np.diff(points, axis=0)
    yaw = np.arctan2(steps[:, 1], steps[:, 0])
    # A pose reached without moving (a pass that starts on its link's end) keeps the last heading.
    still = np.hypot(steps[:, 0], steps[:, 1]) < 1e-12
    for index in np.flatnonzero(still):
        yaw[index] = yaw[index - 1] if index else 0.0
    return yaw


def densified(
    points: np.ndarray, kinds: np.ndarray, spacing: float
) -> tuple[np.ndarray, np.ndarray]:
    """Points put in along the straight stretches longer than ``spacing`` (links, mostly), each
    of the kind of the stretch's end, so that no two poses are more than ``spacing`` apart."""
    steps = np.diff(points, axis=0)
    counts = np.maximum(1, np.ceil(np.hypot(*steps.T) / spacing - 1e-9)).astype(np.intp)
    which = np.repeat(np.arange(len(steps)), counts)
    part = np.arange(len(which)) - np.repeat(np.cumsum(counts) - counts, counts) + 1
    fraction = (part / counts[which])[:, None]
    inserted = points[which] + steps[which] * fraction
    return np.concatenate((points[:1], inserted)), np.concatenate((kinds[:1], kinds[which + 1]))
