"""Exports of a plan, one module per format and one table that dispatches them.

* :mod:`.targets`: every export in one table (:data:`FORMATS`): its option, its file-name
  ending, its writer, and the one check of a target (:func:`check_targets`).
* :mod:`.plan_csv`: the paper's CSV; :mod:`.arduino`: the ``path.h`` header and the sketch
  folders; :mod:`.metres`: waypoints, a ROS path and GeoJSON in metres; :mod:`.picture`: PNG.

Every export is written atomically (:func:`ccpp_tui.files.write_atomic`).
"""

from ccpp_tui.export.arduino import (
    HEADER_NAME,
    HOOKS_HEADER_NAME,
    MEGA2560_SKETCH_FLASH,
    PATH_FLASH_LIMIT,
    SERIAL_HEADER_NAME,
    SHARED_HEADER_NAMES,
    SKETCH_NAME,
    SKETCH_RESERVE,
    STREAM_SKETCH_NAME,
    PathTooLarge,
    check_path_fits,
    format_arduino_header,
    path_flash_bytes,
    shipped_header,
    shipped_sketch,
    write_arduino_header,
    write_sketch_folder,
    write_stream_sketch_folder,
)
from ccpp_tui.export.plan_csv import (
    ExportedPlan,
    format_plan_csv,
    parse_plan_csv,
    read_plan_csv,
    write_plan_csv,
)
from ccpp_tui.export.targets import (
    FORMATS,
    ExportFormat,
    PlanExport,
    check_target,
    check_targets,
    format_for_name,
    write_export,
)

__all__ = [
    "FORMATS",
    "HEADER_NAME",
    "HOOKS_HEADER_NAME",
    "MEGA2560_SKETCH_FLASH",
    "PATH_FLASH_LIMIT",
    "SERIAL_HEADER_NAME",
    "SHARED_HEADER_NAMES",
    "SKETCH_NAME",
    "SKETCH_RESERVE",
    "STREAM_SKETCH_NAME",
    "ExportFormat",
    "ExportedPlan",
    "PathTooLarge",
    "PlanExport",
    "check_path_fits",
    "check_target",
    "check_targets",
    "format_arduino_header",
    "format_for_name",
    "format_plan_csv",
    "parse_plan_csv",
    "path_flash_bytes",
    "read_plan_csv",
    "shipped_header",
    "shipped_sketch",
    "write_arduino_header",
    "write_export",
    "write_plan_csv",
    "write_sketch_folder",
    "write_stream_sketch_folder",
]
