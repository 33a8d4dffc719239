"""Exports of a plan: the paper's CSV (:mod:`.plan_csv`) and the Arduino sketch (:mod:`.arduino`).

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

__all__ = [
    "HEADER_NAME",
    "HOOKS_HEADER_NAME",
    "MEGA2560_SKETCH_FLASH",
    "PATH_FLASH_LIMIT",
    "SERIAL_HEADER_NAME",
    "SHARED_HEADER_NAMES",
    "SKETCH_NAME",
    "SKETCH_RESERVE",
    "STREAM_SKETCH_NAME",
    "ExportedPlan",
    "PathTooLarge",
    "check_path_fits",
    "format_arduino_header",
    "format_plan_csv",
    "parse_plan_csv",
    "path_flash_bytes",
    "read_plan_csv",
    "shipped_header",
    "shipped_sketch",
    "write_arduino_header",
    "write_plan_csv",
    "write_sketch_folder",
    "write_stream_sketch_folder",
]
