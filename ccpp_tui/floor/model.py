"""The floor under an imported grid: its pixels and where they lie."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class Floor:
    """The pixels of an occupancy image that a grid was cut from.

    ``passable`` is the ``(height, width)`` mask of pixels the robot may
    touch (free, and unknown with ``--unknown free``), row 0 at the
    *bottom*; its complement, and the space around the image, blocks the
    robot.  ``resolution`` is metres a pixel; ``origin`` is the map-frame
    pose ``(x, y, yaw)`` of the image's lower-left corner, as a ROS map
    YAML gives it.  ``outside_blocks``: the space around the image blocks
    the robot too (unknown space, unless ``--unknown free``).  *Floor
    metres* are metres from that corner along the image's rows and columns,
    the coordinates this package computes in.  ``cells`` is the mask of
    free cells the import laid on it, which tells a grid edited since (whose
    blocked cells the floor does not know) from the one imported.
    """

    passable: np.ndarray
    resolution: float
    origin: tuple[float, float, float]
    robot_radius: float
    outside_blocks: bool = True
    cells: np.ndarray | None = field(default=None, compare=False)

    @property
    def shape(self) -> tuple[int, int]:
        """``(height, width)`` in pixels."""
        height, width = self.passable.shape
        return int(height), int(width)

    @property
    def size(self) -> tuple[float, float]:
        """``(width, height)`` in metres."""
        height, width = self.shape
        return width * self.resolution, height * self.resolution

    @property
    def free_pixels(self) -> int:
        return int(np.count_nonzero(self.passable))

    def to_map(self, points: np.ndarray) -> np.ndarray:
        """Map-frame metres of ``(n, 2)`` floor-metre points."""
        x, y, yaw = self.origin
        cos, sin = math.cos(yaw), math.sin(yaw)
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        return np.column_stack(
            (
                x + points[:, 0] * cos - points[:, 1] * sin,
                y + points[:, 0] * sin + points[:, 1] * cos,
            )
        )

    def from_map(self, points: np.ndarray) -> np.ndarray:
        """Floor metres of ``(n, 2)`` map-frame points (the inverse of :meth:`to_map`)."""
        x, y, yaw = self.origin
        cos, sin = math.cos(yaw), math.sin(yaw)
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        dx, dy = points[:, 0] - x, points[:, 1] - y
        return np.column_stack((dx * cos + dy * sin, -dx * sin + dy * cos))
