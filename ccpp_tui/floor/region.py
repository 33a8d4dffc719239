"""Where the robot's centre may go: the passable floor eroded by the robot radius (shapely 2).

The passable pixels are joined into polygons (one box per horizontal run of
pixels, united), and a negative buffer of the robot radius leaves the
points whose distance from every blocking pixel square (and from the
image's border, when the space around it blocks) is at least the radius:
the region a robot centre may take.  Its boundary is the contour the
robot's centre follows along walls and round furniture.

GEOS draws the buffer's round corners as chords, which lie inside the true
arcs, up to ``radius * (1 - cos(pi / (4 * QUAD_SEGMENTS)))`` closer to the
corner they turn round; :func:`centre_region` buffers that much further,
plus :data:`CLEARANCE_MARGIN`, so that every point of the region is clear.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from ccpp_tui.floor.model import Floor

#: Segments a quarter circle of a buffer's round corners is drawn with.
QUAD_SEGMENTS = 8
#: Metres kept beyond the robot radius, for the rounding of the buffer's coordinates.
CLEARANCE_MARGIN = 1e-4


def passable_polygons(floor: Floor) -> shapely.Geometry:
    """The passable pixels as a (multi)polygon in floor metres.

    Without ``outside_blocks`` the space around the image is free too, so the
    region reaches half a metre beyond it (more than any robot radius it is
    buffered by leaves of it).
    """
    mask = floor.passable
    res = floor.resolution
    edges = np.diff(np.pad(mask.astype(np.int8), ((0, 0), (1, 1))), axis=1)
    rows, starts = np.nonzero(edges == 1)
    ends = np.nonzero(edges == -1)[1]
    boxes = shapely.box(starts * res, rows * res, ends * res, (rows + 1) * res)
    region = shapely.union_all(boxes)
    if not floor.outside_blocks:
        width, height = floor.size
        reach = floor.robot_radius + 1.0
        around = shapely.box(-reach, -reach, width + reach, height + reach).difference(
            shapely.box(0, 0, width, height)
        )
        region = shapely.union(region, around)
    return region


def beyond_radius(radius: float, slack: float = 0.0) -> float:
    """Metres :func:`centre_region` erodes beyond ``radius``: the chords' error, the margin and
    the ``slack``.  Where the region's boundary is straight or a sharp corner, points this much
    outside it still keep the radius; on a round corner only a part of it is spare."""
    chord = radius * (1 - math.cos(math.pi / (4 * QUAD_SEGMENTS)))
    return chord + CLEARANCE_MARGIN + slack


def centre_region(
    floor: Floor, radius: float | None = None, slack: float = 0.0
) -> shapely.Geometry:
    """The points a robot of ``radius`` (default the floor's) may have its centre on.

    ``slack`` metres more are kept clear, so that a line within ``slack`` of
    the region's boundary (the region simplified by that much) is clear too.
    """
    radius = floor.robot_radius if radius is None else radius
    region = shapely.buffer(
        passable_polygons(floor),
        -(radius + beyond_radius(radius, slack)),
        quad_segs=QUAD_SEGMENTS,
    )
    shapely.prepare(region)
    return region
