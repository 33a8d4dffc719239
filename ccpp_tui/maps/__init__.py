"""The map: its model, its file formats, occupancy import with the robot's footprint, the editor.

Data flows one way, file -> :class:`Grid` -> planner: :func:`load_map` reads any map file
(told by its content), :func:`save_map` writes one atomically.

* :mod:`.grid`: :class:`Grid` (free and blocked cells, the start) and its :class:`MapFrame`.
* :mod:`.text`: the text and MovingAI formats; :mod:`.load`: reading and saving any map file.
* :mod:`.ros_yaml` and :mod:`.image`: a ROS map YAML and an image, read as Nav2 reads them;
  :mod:`.occupancy`: their pixels to cells by the robot's footprint (:class:`ImportSettings`).
* :mod:`.document`: the edited map with undo (:class:`MapDocument`); :mod:`.shapes`: its tools.

Every bad map is a :class:`~ccpp_tui.errors.MapError` naming the file, line and column.
"""

from ccpp_tui.errors import MapError
from ccpp_tui.maps.document import MapDocument
from ccpp_tui.maps.grid import MAX_SIDE, Cell, Grid, MapFrame
from ccpp_tui.maps.load import check_start, load_map, parse_cell, save_map
from ccpp_tui.maps.occupancy import ImportedMap, ImportSettings
from ccpp_tui.maps.text import format_movingai, format_text, parse_map

__all__ = [
    "MAX_SIDE",
    "Cell",
    "Grid",
    "ImportSettings",
    "ImportedMap",
    "MapDocument",
    "MapError",
    "MapFrame",
    "check_start",
    "format_movingai",
    "format_text",
    "load_map",
    "parse_cell",
    "parse_map",
    "save_map",
]
