"""The picture of a fleet plan: each territory in its robot's tint, each path in its colour."""

from __future__ import annotations

import numpy as np

from ccpp_tui.export.picture import _tinted, render_fleet, robot_colour
from ccpp_tui.fleet import choose_starts, plan_fleet
from ccpp_tui.maps.load import load_map
from tests.helpers import MAPS_DIR


def test_each_territory_is_tinted_in_its_robot_s_colour() -> None:
    grid = load_map(MAPS_DIR / "room.txt")
    assert grid.effective_start is not None
    fleet = plan_fleet(grid, choose_starts(grid, grid.effective_start, 3), "ccost")
    scale = 12
    image = np.asarray(render_fleet(fleet, grid, px_per_cell=scale))
    margin = max(10, max(13, min(64, round(max(grid.width * scale, 480) / 42))))
    seen = set()
    for robot in fleet.robots:
        # A cell of the territory off every path's line: its corner pixel shows the tint.
        ys, xs = np.nonzero(fleet.territories == robot.number)
        x, y = int(xs[0]), int(ys[0])
        pixel = image[margin + (grid.height - 1 - y) * scale + 1, margin + x * scale + 1]
        assert tuple(pixel.tolist()) == _tinted(robot_colour(robot.number))
        seen.add(robot_colour(robot.number))
    assert len(seen) == 3
