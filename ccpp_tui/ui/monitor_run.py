"""A Monitor run's starting state, made in any thread: the heavy part of starting a run.

On a 4096x4096 map the coverage state, the feeder and the planned path's
arrows take seconds to build (a list of every planned cell, masks of the
map), so the map screen builds them in a background job and the panel only
draws them (:meth:`~ccpp_tui.ui.modes.monitor.MonitorPanel.begin_run`).  The job
looks at whether it was cancelled between the pieces.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import Plan
from ccpp_tui.planner.registry import DEFAULT_PLANNER
from ccpp_tui.robot.run import MonitorRun
from ccpp_tui.ui.drawing.trail import Trail
from ccpp_tui.ui.long_lived import freeze_long_lived


@dataclass
class PreparedRun:
    """A run (its state and feeder) and the planned path's arrows, made off the UI thread."""

    run: MonitorRun
    planned: Trail


def prepare_run(
    grid: Grid,
    plan: Plan,
    order: str,
    planner: str = DEFAULT_PLANNER,
    cancelled: Callable[[], bool] = lambda: False,
) -> PreparedRun | None:
    """What a run over ``grid`` following ``plan`` starts from (seconds on a 4096x4096 map).

    ``None`` if ``cancelled()`` says so between its pieces (each some seconds there).
    """
    cells = grid.width * grid.height
    # Each piece's list of every planned cell is walked by no more collections.
    run = MonitorRun.prepare(
        grid, plan, order, planner, cancelled, settle=lambda: freeze_long_lived(cells)
    )
    if run is None:
        return None
    return PreparedRun(run, Trail.from_path(grid.width, grid.height, plan.xy))
