"""The shape tools of the map editor, rasterised as the paper places obstacles on the grid.

A cell is blocked when the shape covers the cell's *centre*.  Two picked cells span a shape
whose box runs from the outer edge of one to the outer edge of the other, so a rectangle fills
every cell of its box and an ellipse is inscribed in it.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from enum import Enum
from typing import TYPE_CHECKING

import numpy as np

from ccpp_tui.maps.grid import Cell

if TYPE_CHECKING:
    pass


class Tool(str, Enum):
    """How the pointer and the space key edit the map."""

    BRUSH = "brush"
    RECTANGLE = "rectangle"
    ELLIPSE = "ellipse"
    CIRCLE = "circle"

    @property
    def is_shape(self) -> bool:
        return self is not Tool.BRUSH


def box_of(a: Cell, b: Cell) -> tuple[int, int, int, int]:
    """``(x0, y0, x1, y1)``, inclusive, of the cells between corners ``a`` and ``b``."""
    return min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]), max(a[1], b[1])


def square_corner(a: Cell, b: Cell) -> Cell:
    """The corner opposite ``a`` of the largest square box from ``a`` toward ``b``.

    The circle tool draws the ellipse of this square, so a drag that is not
    square still gives a circle, growing from the first corner.
    """
    side = max(abs(b[0] - a[0]), abs(b[1] - a[1]))
    return (
        a[0] + (side if b[0] >= a[0] else -side),
        a[1] + (side if b[1] >= a[1] else -side),
    )


def rectangle_cells(a: Cell, b: Cell) -> tuple[np.ndarray, np.ndarray]:
    """``(xs, ys)`` of a filled rectangle with corner cells ``a`` and ``b``."""
    x0, y0, x1, y1 = box_of(a, b)
    ys, xs = np.mgrid[y0 : y1 + 1, x0 : x1 + 1]
    return xs.ravel(), ys.ravel()


def ellipse_cells(a: Cell, b: Cell) -> tuple[np.ndarray, np.ndarray]:
    """``(xs, ys)`` of the cells whose centres a filled ellipse covers.

    The ellipse is inscribed in the box from the outer edges of corner cells
    ``a`` and ``b``: centre at the box's middle, semi-axes half its sides.
    """
    x0, y0, x1, y1 = box_of(a, b)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    rx, ry = (x1 - x0 + 1) / 2, (y1 - y0 + 1) / 2
    ys, xs = np.mgrid[y0 : y1 + 1, x0 : x1 + 1]
    # A cell's centre is at (x, y) itself; "<= 1" puts a centre on the rim inside.
    inside = ((xs - cx) / rx) ** 2 + ((ys - cy) / ry) ** 2 <= 1.0
    return xs[inside], ys[inside]


def shape_cells(tool: Tool, a: Cell, b: Cell) -> tuple[np.ndarray, np.ndarray]:
    """``(xs, ys)`` of shape ``tool`` between corners ``a`` and ``b`` (not clipped)."""
    if tool is Tool.RECTANGLE:
        return rectangle_cells(a, b)
    if tool is Tool.ELLIPSE:
        return ellipse_cells(a, b)
    if tool is Tool.CIRCLE:
        return ellipse_cells(a, square_corner(a, b))
    raise ValueError(f"{tool.value} is not a shape tool")


def line_cells(a: Cell, b: Cell) -> Iterator[Cell]:
    """The 4-connected cells from ``a`` to ``b``, both included.

    A fast drag reports cells far apart; the brush paints the line between
    them.  It is 4-connected so that a painted wall has no diagonal gap for
    the planner's 4-connected robot to slip through.  Each step goes along
    the axis whose next cell boundary the straight line crosses first.
    """
    x, y = a
    nx, ny = abs(b[0] - x), abs(b[1] - y)
    sx, sy = (1 if b[0] >= x else -1), (1 if b[1] >= y else -1)
    ix = iy = 0
    yield x, y
    while ix < nx or iy < ny:
        if (1 + 2 * ix) * ny < (1 + 2 * iy) * nx:
            x += sx
            ix += 1
        else:
            y += sy
            iy += 1
        yield x, y


def clip_cells(
    xs: Sequence[int] | np.ndarray, ys: Sequence[int] | np.ndarray, width: int, height: int
) -> tuple[np.ndarray, np.ndarray]:
    """The cells of ``(xs, ys)`` that lie on a ``width`` x ``height`` map."""
    xs = np.asarray(xs, dtype=np.int64).reshape(-1)
    ys = np.asarray(ys, dtype=np.int64).reshape(-1)
    inside = (xs >= 0) & (xs < width) & (ys >= 0) & (ys < height)
    return xs[inside], ys[inside]
