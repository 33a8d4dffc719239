"""Property tests of the metric path: poses inside free cells, headings along the moves."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ccpp_tui.errors import MapError
from ccpp_tui.export.metres import poses
from ccpp_tui.maps.load import load_map
from ccpp_tui.maps.occupancy import ImportSettings
from ccpp_tui.planner.ccost import plan_coverage
from tests.maps.helpers import write_map_yaml, write_pgm


@st.composite
def imported_maps(draw: st.DrawFn) -> tuple[np.ndarray, dict[str, object], ImportSettings]:
    """A random occupancy image, YAML fields (origin with any yaw) and import settings."""
    height = draw(st.integers(2, 30))
    width = draw(st.integers(2, 30))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    grey = rng.choice(
        np.array([0, 205, 254, 128], dtype=np.uint8), size=(height, width), p=[0.1, 0.05, 0.8, 0.05]
    )
    resolution = draw(st.sampled_from([0.05, 0.1, 0.025]))
    fields = {
        "resolution": resolution,
        "origin": [
            draw(st.floats(-50, 50)),
            draw(st.floats(-50, 50)),
            draw(st.floats(-math.pi, math.pi)),
        ],
    }
    cell_size = resolution * draw(st.floats(1.0, 4.0))
    radius = cell_size * draw(st.floats(0.2, 0.8))
    options = ImportSettings(cell_size, radius, unknown_free=draw(st.booleans()))
    return grey, fields, options


@settings(deadline=None)
@given(imported_maps())
def test_waypoints_lie_in_free_cells_and_face_their_moves(
    case: tuple[np.ndarray, dict[str, object], ImportSettings],
) -> None:
    grey, fields, options = case
    with tempfile.TemporaryDirectory() as folder:
        write_pgm(Path(folder) / "map.pgm", grey)
        try:
            grid = load_map(
                write_map_yaml(Path(folder), "map.pgm", **fields), options, lambda _: None
            )
        except MapError as error:
            # smaller than one cell, or no cell the robot fits in
            assert "cell each way" in error.expected or "fits" in error.found
            return
    assert grid.frame is not None
    frame = grid.frame
    plan = plan_coverage(grid, grid.effective_start)
    xy, yaw = poses(plan, frame)
    # Back into the grid's own axes: every pose is strictly inside a free cell's square.
    cos, sin = math.cos(frame.yaw), math.sin(frame.yaw)
    dx, dy = xy[:, 0] - frame.origin_x, xy[:, 1] - frame.origin_y
    u = (dx * cos + dy * sin) / frame.cell_size
    v = (-dx * sin + dy * cos) / frame.cell_size
    column, row = np.floor(u).astype(int), np.floor(v).astype(int)
    assert ((u - column > 1e-6) & (column + 1 - u > 1e-6)).all()
    assert ((v - row > 1e-6) & (row + 1 - v > 1e-6)).all()
    assert not grid.blocked[row, column].any()
    assert np.array_equal(np.column_stack((column, row)), np.asarray(plan.path))
    # Pose i > 0 faces the move from pose i - 1; the start faces the first move.
    assert ((yaw > -math.pi - 1e-12) & (yaw <= math.pi + 1e-12)).all()
    heading = np.column_stack((np.cos(yaw), np.sin(yaw)))
    if len(xy) > 1:
        moves = np.diff(xy, axis=0) / frame.cell_size
        assert np.allclose(heading[1:], moves, atol=1e-9)
        assert np.allclose(heading[0], moves[0], atol=1e-9)
    else:
        assert np.allclose(heading[0], (cos, sin))
