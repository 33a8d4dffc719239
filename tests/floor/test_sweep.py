"""The swept floor and the clearance checks, against shapely's exact distances."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.sweep import floor_covered, swept_pixels, touched_pixels
from tests.floor.helpers import blocked_shape, path_line

RESOLUTION = 0.05


@st.composite
def floors_and_paths(draw: st.DrawFn) -> tuple[Floor, np.ndarray, float]:
    height, width = draw(st.integers(1, 30)), draw(st.integers(1, 30))
    passable = draw(arrays(bool, (height, width)))
    floor = Floor(passable, RESOLUTION, (0.0, 0.0, 0.0), 0.1)
    count = draw(st.integers(1, 8))
    coordinate = st.floats(-0.2, max(width, height) * RESOLUTION + 0.2)
    points = np.array([[draw(coordinate), draw(coordinate)] for _ in range(count)])
    return floor, points, draw(st.floats(0.01, 0.4))


@given(floors_and_paths())
def test_the_swept_pixels_are_those_within_half_the_tool_of_the_path(
    case: tuple[Floor, np.ndarray, float],
) -> None:
    floor, points, width = case
    height, columns = floor.shape
    ys, xs = np.mgrid[0:height, 0:columns]
    centres = shapely.points((xs + 0.5) * RESOLUTION, (ys + 0.5) * RESOLUTION)
    distance = shapely.distance(path_line(points), centres)
    swept = swept_pixels(floor, points, width / 2)
    # Equal but for centres a rounding error from the tool's edge.
    differ = swept != (distance <= width / 2)
    assert np.all(np.abs(distance[differ] - width / 2) < 1e-9)
    if not differ.any():
        expected = np.count_nonzero((distance <= width / 2) & floor.passable)
        assert floor_covered(floor, points, width) == (
            expected / floor.free_pixels if floor.free_pixels else 1.0
        )


@given(floors_and_paths())
def test_the_touched_pixels_are_the_blocking_squares_nearer_than_the_radius(
    case: tuple[Floor, np.ndarray, float],
) -> None:
    floor, points, radius = case
    ys, xs = np.nonzero(~floor.passable)
    squares = shapely.box(
        xs * RESOLUTION, ys * RESOLUTION, (xs + 1) * RESOLUTION, (ys + 1) * RESOLUTION
    )
    distance = shapely.distance(path_line(points), squares)
    touched = touched_pixels(floor, points, radius)[ys, xs]
    differ = touched != (distance < radius)
    assert np.all(np.abs(distance[differ] - radius) < 1e-9)
    assert not touched_pixels(floor, points, radius)[floor.passable].any()


def test_a_path_along_a_wall_sweeps_its_strip_and_touches_nothing() -> None:
    passable = np.ones((20, 40), dtype=bool)
    passable[:2] = False  # a wall two pixels thick along the bottom
    floor = Floor(passable, RESOLUTION, (0.0, 0.0, 0.0), 0.15)
    along = np.array([[0.15, 0.25], [1.85, 0.25]])  # the robot radius above the wall
    swept = swept_pixels(floor, along, 0.15)
    assert swept[2:8, 3:37].all() and not swept[8:].any()
    assert not touched_pixels(floor, along, 0.15).any()
    assert touched_pixels(floor, along, 0.16)[1, 3:37].all()
    assert blocked_shape(floor).distance(path_line(along)) >= 0.15 - 1e-12
