"""The planners as they were before their loops were compiled: the equivalence tests' oracles.

Each module keeps one planner's pure-Python implementation as it was (and
flat.py the pure-Python flat map and searches they share);
:data:`PYTHON_PLANNERS` maps a registry name to the planner class.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import DEFAULT_ORDER, RobotModel
from tests.planner.oracles.boustrophedon import PythonBoustrophedonPlanner
from tests.planner.oracles.ccost import PythonCCostPlanner
from tests.planner.oracles.drive import PythonDrivePlanner
from tests.planner.oracles.spiral_stc import PythonSpiralSTCPlanner
from tests.planner.oracles.wavefront import PythonWavefrontPlanner

#: registry name -> the pure-Python planner class
PYTHON_PLANNERS: dict[str, Any] = {
    "ccost": PythonCCostPlanner,
    "boustrophedon": PythonBoustrophedonPlanner,
    "wavefront": PythonWavefrontPlanner,
    "spiral-stc": PythonSpiralSTCPlanner,
    "drive": PythonDrivePlanner,
}


def python_planner(
    name: str,
    grid: Grid,
    start: Cell | None = None,
    order: str = DEFAULT_ORDER,
    robot: RobotModel | None = None,
    covered: np.ndarray | None = None,
) -> Any:
    """The pure-Python planner ``name``, built as the registry builds the compiled one."""
    if name == "ccost":
        return PythonCCostPlanner(grid, start, order, covered)
    return PYTHON_PLANNERS[name](grid, start, order, robot or RobotModel(), covered)
