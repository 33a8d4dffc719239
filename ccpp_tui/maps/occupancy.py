"""Occupancy maps in: a ROS map_server YAML with its image, or a plain image, to a coverage grid.

The YAML is read in :mod:`.ros_yaml`, the image in :mod:`.image`; this module classifies the
pixels, applies the footprint rule and builds the grid.

Reading follows Nav2's ``nav2_map_server/src/map_io.cpp`` (``loadMapYaml`` and
``loadMapFromFile``):

* The YAML names ``image`` (relative to the YAML's folder unless absolute),
  ``resolution`` (metres per pixel), ``origin: [x, y, yaw]`` (the pose of the
  lower-left corner of the lower-left pixel), ``occupied_thresh`` and
  ``free_thresh``; ``negate`` (0/1 or a boolean) and ``mode``
  (``trinary``, ``scale`` or ``raw``) are optional and default to 0 and
  ``trinary``.  Image row 0 is the top of the map.
* The image is turned to greyscale as GraphicsMagick, which Nav2 links,
  does: Rec. 601 luma ``0.299 R + 0.587 G + 0.114 B`` at 16 bits a sample,
  then back to 8 bits; a grey sample of more than 8 bits is scaled by its
  file's own depth (:func:`sample_depth`).  In ``trinary`` and ``scale``
  mode the grey value ``g`` gives ``occ = negate ? g / 255 : 1 - g / 255`` (in single precision,
  as Nav2 computes it); ``occ >= occupied_thresh`` is occupied,
  ``occ <= free_thresh`` is free, anything between is unknown (``scale``
  mode would scale it; a coverage grid has no use for a probability, so it
  stays unknown), and a pixel whose alpha is below 255 is unknown.  In
  ``raw`` mode the grey value 0..100 is the occupancy in percent and any
  other value is unknown; this module compares ``g / 100`` with the two
  thresholds in the same way.
* One deliberate difference: in ``trinary`` mode a pixel of grey 205, the
  value Nav2's map saver writes for unknown space, is unknown whatever the
  thresholds.  With the saver's own ``free_thresh: 0.25`` Nav2 reads it as
  free (``occ`` is 0.196), which would send the robot into unexplored
  space; the importer warns when the thresholds alone would have done so.

A plain image (PNG, PGM, BMP, anything Pillow reads) is read the same way
in ``trinary`` mode with the map saver's thresholds (0.65 and 0.25),
``negate`` 0 and origin ``(0, 0, 0)``; its resolution must be given.

From pixels to cells (:func:`footprint_free`): cells of ``cell_size`` metres
are laid from the origin, so the grid has ``floor(width_px * resolution /
cell_size)`` columns and as many rows by the same rule; a strip narrower
than a cell at the right and top edges is left out.  A cell is free when no
occupied or unknown pixel, taken as a square, comes closer than the robot
radius to the cell's centre (one that only touches the disc does not
count).  Space outside the image is unknown.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

from ccpp_tui.errors import InputError, MapError
from ccpp_tui.floor.footprint import footprint_free
from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.placement import (
    Placement,
    best_placement,
    covered_share,
    free_cells,
    lay,
    without_touching_moves,
)
from ccpp_tui.maps.grid import MAX_SIDE, Grid, MapFrame
from ccpp_tui.maps.image import GreyImage, read_grey
from ccpp_tui.maps.ros_yaml import RAW, TRINARY, MapYaml, read_map_yaml

#: The grey value Nav2's map saver writes for unknown cells (and 254 free, 0 occupied).
SAVER_UNKNOWN_GREY = 205
#: Nav2's map saver's thresholds, the defaults for plain images.
SAVER_OCCUPIED_THRESH = 0.65
SAVER_FREE_THRESH = 0.25

# Pixel classes, as :func:`classify_pixels` returns them.
FREE = 0
OCCUPIED = 1
UNKNOWN = 2

#: Pixels of the classified image handled at a time by the footprint rule,
#: which bounds its temporary arrays to a few tens of MB.
_PIXELS_PER_CHUNK = 1 << 22


#: How far from (0, 0) a map's cells may lie, in metres: a million kilometres.
#: Doubles there still hold the exports' six decimals (their spacing is 1.2e-7 m);
#: an origin near the largest double made every waypoint ``inf``, which is not JSON.
MAX_FRAME_METRES = 1e9


Warn = Callable[[str], None]


def warn_on_stderr(message: str) -> None:
    print(f"ccpp-tui: warning: {message}", file=sys.stderr)


@dataclass(frozen=True)
class ImportSettings:
    """How an occupancy map becomes a grid (the command-line options of the same names).

    ``robot_radius`` ``None`` is half the cell size.  ``resolution`` is for
    plain images only (a YAML gives its own).  ``occupied_thresh`` and
    ``free_thresh``, when given, override the YAML's or the saver's.
    ``grid_angle`` (degrees) and ``grid_offset`` (metres along the grid's
    axes) place the grid on the image; ``None`` is ``auto``, the placement
    whose cells cover the most free floor.  At ``0`` and ``(0, 0)`` the
    grid is laid from the image's corner along its rows, shifted only when
    ``shift_cut_off`` and most of its cells are cut off from the start's
    (:data:`CUT_OFF_SHARE`).
    """

    cell_size: float = 0.25
    robot_radius: float | None = None
    resolution: float | None = None
    occupied_thresh: float | None = None
    free_thresh: float | None = None
    unknown_free: bool = False
    grid_angle: float | None = 0.0
    grid_offset: tuple[float, float] | None = (0.0, 0.0)
    shift_cut_off: bool = True

    @property
    def placed(self) -> bool:
        """Whether the grid is placed other than from the image's corner along its rows."""
        return self.grid_angle != 0.0 or self.grid_offset != (0.0, 0.0)

    @property
    def radius(self) -> float:
        return self.cell_size / 2 if self.robot_radius is None else self.robot_radius

    def occupancy_only(self) -> list[str]:
        """The options given away from their defaults that only an occupancy map uses.

        As the command line spells them (``--robot-radius 0.3``); ``cell_size``
        is the robot model's too, so it is never among them.
        """
        values = (
            ("--robot-radius", self.robot_radius),
            ("--resolution", self.resolution),
            ("--occupied-thresh", self.occupied_thresh),
            ("--free-thresh", self.free_thresh),
        )
        given = [f"{option} {value:g}" for option, value in values if value is not None]
        if self.grid_angle != 0.0:
            given.append(
                f"--grid-angle {'auto' if self.grid_angle is None else f'{self.grid_angle:g}'}"
            )
        if self.grid_offset != (0.0, 0.0):
            offset = self.grid_offset
            given.append(
                f"--grid-offset {'auto' if offset is None else f'{offset[0]:g},{offset[1]:g}'}"
            )
        return given + (["--unknown free"] if self.unknown_free else [])


def ignored_for_cells(source: str, settings: ImportSettings, warn: Warn) -> None:
    """Say, in one line, which occupancy-only options a map already made of cells ignores.

    A warning, not an error: one command line run over a folder of mixed maps
    keeps going, with the same exit status as without the options.
    """
    given = settings.occupancy_only()
    if not given:
        return
    options = ", ".join(given[:-1]) + " and " + given[-1] if len(given) > 1 else given[0]
    verb = "are" if len(given) > 1 else "is"
    warn(
        f"{source}: {options} {verb} for occupancy maps (a ROS map YAML or an image)"
        f" and {verb} ignored for this text or MovingAI map"
    )


@dataclass(frozen=True)
class ImportedMap:
    """An imported map: the grid (with its :class:`MapFrame`) and what the import saw."""

    grid: Grid
    pixels: tuple[int, int]
    resolution: float
    robot_radius: float
    free_area_covered: float
    saver_unknown_kept: int


# -- pixel classes -----------------------------------------------------------


def threshold_table(
    mode: str, negate: bool, occupied_thresh: float, free_thresh: float
) -> np.ndarray:
    """The class (FREE, OCCUPIED or UNKNOWN) of each grey value 0..255 by the thresholds alone."""
    grey = np.arange(256)
    if mode == RAW:
        occupancy = grey.astype(np.float64) / 100.0
        known = grey <= 100
    else:
        # map_io.cpp computes in float: grey / 255.0f, then 1.0f - that unless negated,
        # and compares the float with the double thresholds.
        shade = grey.astype(np.float32) / np.float32(255.0)
        occupancy = (shade if negate else np.float32(1.0) - shade).astype(np.float64)
        known = np.ones(256, dtype=bool)
    table = np.full(256, UNKNOWN, dtype=np.uint8)
    table[known & (occupancy >= occupied_thresh)] = OCCUPIED
    table[known & (occupancy <= free_thresh)] = FREE  # applied last, as in map_io.cpp
    return table


def classify_pixels(
    grey: np.ndarray,
    alpha: np.ndarray | None,
    mode: str,
    negate: bool,
    occupied_thresh: float,
    free_thresh: float,
) -> tuple[np.ndarray, int]:
    """Each pixel's class, and how many saver-unknown (205) pixels the thresholds called free.

    Those pixels are UNKNOWN in the result (trinary mode only); Nav2 would read them free.
    """
    table = threshold_table(mode, negate, occupied_thresh, free_thresh)
    classes = table[grey]
    kept = 0
    if mode != RAW and alpha is not None:
        classes[alpha < 255] = UNKNOWN
    if mode == TRINARY:
        saver_unknown = grey == SAVER_UNKNOWN_GREY
        if table[SAVER_UNKNOWN_GREY] == FREE:
            opaque = saver_unknown if alpha is None else saver_unknown & (alpha == 255)
            kept = int(np.count_nonzero(opaque))
        classes[saver_unknown] = UNKNOWN
    return classes, kept


# -- the footprint rule ------------------------------------------------------


def grid_shape(pixels: tuple[int, int], cells_per_pixel: float) -> tuple[int, int]:
    """``(columns, rows)`` of whole cells laid from the image's lower-left corner."""
    width, height = pixels
    # A hair of slack so that 100 px of 0.05 m make 20 cells of 0.25 m, not 19.
    columns = math.floor(width * cells_per_pixel + 1e-9)
    rows = math.floor(height * cells_per_pixel + 1e-9)
    return columns, rows


def free_area_covered(passable: np.ndarray, free: np.ndarray, cell_px: float) -> float:
    """The fraction of passable pixels whose centre lies in a free cell (both row 0 at the bottom).

    1.0 when the image has no passable pixel.
    """
    total = int(np.count_nonzero(passable))
    if total == 0:
        return 1.0
    rows, columns = free.shape
    height, width = passable.shape
    # The cell row and column each pixel centre falls in; the strips past the grid fall in none.
    row_of = np.floor((np.arange(height) + 0.5) / cell_px).astype(np.intp)
    column_of = np.floor((np.arange(width) + 0.5) / cell_px).astype(np.intp)
    row_of, column_of = row_of[row_of < rows], column_of[column_of < columns]
    covered = 0
    step = max(1, _PIXELS_PER_CHUNK // max(1, len(column_of)))
    for first in range(0, len(row_of), step):
        band = slice(first, min(len(row_of), first + step))
        in_free_cell = free[row_of[band]][:, column_of]
        covered += int(np.count_nonzero(in_free_cell & passable[band, : len(column_of)]))
    return covered / total


def largest_region_start(free: np.ndarray) -> tuple[int, int]:
    """The lowest, then leftmost cell ``(x, y)`` of the largest 4-connected region of ``free``
    (:func:`largest_region`)."""
    return largest_region(free)[0]


def largest_region(free: np.ndarray) -> tuple[tuple[int, int], int]:
    """The lowest, then leftmost cell ``(x, y)`` of the largest 4-connected region of ``free``,
    and the region's cells.

    ``free`` is ``(rows, columns)``, row 0 at the bottom, with at least one
    free cell.  Ties go to the region whose lowest cell comes first.  The
    regions are found over horizontal runs of free cells (numpy per row),
    joined where runs of neighbouring rows overlap, with a union-find whose
    hooking and pointer jumping are array operations: O(cells) numpy work
    and O(runs log runs) for the joins, no Python loop per cell.
    """
    columns = free.shape[1]
    edges = np.diff(np.pad(free.astype(np.int8), ((0, 0), (1, 1))), axis=1)
    run_row, run_start = np.nonzero(edges == 1)
    run_end = np.nonzero(edges == -1)[1]  # exclusive; the same row-major order as the starts
    stride = columns + 1
    start_key = run_row * stride + run_start
    end_key = run_row * stride + run_end
    # Each run of row r + 1 touches the runs of row r that start before its end and end after
    # its start: a contiguous index range, found by binary search on the row-major keys.
    upper = np.flatnonzero(run_row > 0)
    below = (run_row[upper] - 1) * stride
    first = np.searchsorted(end_key, below + run_start[upper], side="right")
    last = np.searchsorted(start_key, below + run_end[upper], side="left")
    counts = np.maximum(last - first, 0)
    a = np.repeat(upper, counts)
    b = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    b = b + np.repeat(first, counts)
    parent = np.arange(len(run_row))
    while True:
        low = np.minimum(parent[a], parent[b])
        np.minimum.at(parent, parent[a], low)
        np.minimum.at(parent, parent[b], low)
        while True:
            grand = parent[parent]
            if np.array_equal(grand, parent):
                break
            parent = grand
        if np.array_equal(parent[a], parent[b]):
            break
    size = np.bincount(parent, weights=run_end - run_start)
    root = int(np.argmax(size))  # a region's root is its first run: the lowest, leftmost
    return (int(run_start[root]), int(run_row[root])), int(size[root])


# -- the import --------------------------------------------------------------


def import_ros_map(
    path: Path, settings: ImportSettings, warn: Warn = warn_on_stderr, text: str | None = None
) -> ImportedMap:
    """Read a ROS map_server YAML and its image into a grid; raises :class:`MapError`."""
    meta = read_map_yaml(path, text)
    image = read_grey(meta.image, named_by=str(path))
    imported = _to_grid(str(path), image, meta, settings, warn)
    if settings.resolution is not None and settings.resolution != meta.resolution:
        warn(
            f"{path}: --resolution {settings.resolution:g} is for an image without a map YAML;"
            f" the YAML's resolution, {meta.resolution:g} m a pixel, applies"
        )
    return imported


def import_image(
    path: Path,
    settings: ImportSettings,
    warn: Warn = warn_on_stderr,
    opened: BinaryIO | None = None,
) -> ImportedMap:
    """Read a plain image (black obstacle, white free); needs ``settings.resolution``.

    ``opened``: the image already open, as :func:`image_stream` gives it.
    """
    source = str(path)
    image = read_grey(path, opened=opened)
    if settings.resolution is None:
        raise MapError(
            source, "an image without a map YAML", "--resolution M, the metres a pixel spans"
        )
    meta = MapYaml(
        path, settings.resolution, (0.0, 0.0, 0.0), SAVER_OCCUPIED_THRESH, SAVER_FREE_THRESH
    )
    return _to_grid(source, image, meta, settings, warn)


def check_settings(settings: ImportSettings) -> None:
    """Refuse option values no import can use (raises :class:`InputError` naming the option)."""
    checks = (
        ("--cell-size", settings.cell_size, "a positive number"),
        ("--robot-radius", settings.robot_radius, "a positive number"),
        ("--resolution", settings.resolution, "a positive number of metres a pixel"),
    )
    for option, value, expected in checks:
        if value is not None and not (math.isfinite(value) and value > 0):
            raise InputError(option, str(value), expected)
    for option, value in (
        ("--occupied-thresh", settings.occupied_thresh),
        ("--free-thresh", settings.free_thresh),
    ):
        if value is not None and not 0 <= value <= 1:
            raise InputError(option, str(value), "a number from 0 to 1")


def _to_grid(
    source: str,
    image: GreyImage,
    meta: MapYaml,
    settings: ImportSettings,
    warn: Warn,
) -> ImportedMap:
    check_settings(settings)
    occupied_thresh = _pick(settings.occupied_thresh, meta.occupied_thresh)
    free_thresh = _pick(settings.free_thresh, meta.free_thresh)
    if free_thresh > occupied_thresh:
        raise MapError(
            source,
            f"free_thresh {free_thresh:g} above occupied_thresh {occupied_thresh:g}",
            "free_thresh at most occupied_thresh",
        )
    resolution = meta.resolution
    cell_size = settings.cell_size
    if cell_size < resolution * (1 - 1e-9):
        raise MapError(
            source,
            f"a cell size of {cell_size:g} m, smaller than its {resolution:g} m pixels",
            f"--cell-size of at least {resolution:g} m",
        )
    grey, alpha = image.grey, image.alpha
    height, width = grey.shape
    columns, rows = grid_shape((width, height), resolution / cell_size)
    if columns < 1 or rows < 1:
        raise MapError(
            source,
            f"an image of {width * resolution:g} x {height * resolution:g} m",
            f"at least one {cell_size:g} m cell each way: a smaller --cell-size",
        )
    if max(columns, rows) > MAX_SIDE:
        least = max(width, height) * resolution / MAX_SIDE
        raise MapError(
            source,
            f"a grid of {columns}x{rows} cells of {cell_size:g} m",
            f"at most {MAX_SIDE} cells a side (the size limit): --cell-size {least:.4g} or more",
        )
    check_frame_extent(source, meta.origin, (columns * cell_size, rows * cell_size))
    classes, kept = classify_pixels(
        grey, alpha, meta.mode, meta.negate, occupied_thresh, free_thresh
    )
    bottom_up = classes[::-1]
    blocking = bottom_up == OCCUPIED
    if not settings.unknown_free:
        blocking |= bottom_up == UNKNOWN
    cell_px = cell_size / resolution
    radius = settings.radius
    floor = Floor(~blocking, resolution, meta.origin, radius, not settings.unknown_free)
    placement = _placement(floor, settings)
    if placement is None:
        free = footprint_free(
            blocking, cell_px, radius / resolution, not settings.unknown_free, (columns, rows)
        )
        free = _moves_clear(floor, free, cell_size, blocking)
        placement, free = _unless_cut_off(floor, settings, free)
    if placement is not None:
        if max(placement.columns, placement.rows) > MAX_SIDE:
            raise MapError(
                source,
                f"a turned grid of {placement.columns}x{placement.rows} cells of {cell_size:g} m",
                f"at most {MAX_SIDE} cells a side (the size limit): a larger --cell-size",
            )
        free = free_cells(floor, placement)
    if not free.any():
        # --unknown free is a way out only when unknown space was blocking.
        way_out = (
            " or --cell-size" if settings.unknown_free else " or --cell-size, or --unknown free"
        )
        raise MapError(
            source,
            f"no {cell_size:g} m cell where a robot of radius {radius:g} m fits",
            f"free space: a smaller --robot-radius{way_out}",
        )
    # Said only for a map that is read: a refused one is its one line of error alone.
    for note in image.notes:
        warn(f"{source}: {note}")
    if kept:
        warn(
            f"{source}: {kept:,} pixels of grey {SAVER_UNKNOWN_GREY} (the map saver's unknown)"
            f" are taken as unknown, although free_thresh {free_thresh:g} would make them free"
            " (as Nav2 reads them)"
        )
    floor = dataclasses.replace(floor, cells=free)
    x, y, yaw = meta.origin
    if placement is None:
        covered = free_area_covered(~blocking, free, cell_px)
        frame = MapFrame(x, y, yaw, cell_size, covered, floor)
    else:
        covered = covered_share(floor, placement, free)
        ((corner_x, corner_y),) = floor.to_map(np.array([placement.corner]))
        frame = MapFrame(
            float(corner_x), float(corner_y), yaw + placement.angle, cell_size, covered, floor,
            math.degrees(placement.angle),
        )  # fmt: skip
    negated = ", negate" if meta.negate else ""
    comments = [
        f" Imported from {Path(source).name}: {width}x{height} px at {resolution:g} m,"
        f" {meta.mode}{negated}, occupied_thresh {occupied_thresh:g},"
        f" free_thresh {free_thresh:g}, origin ({x:g}, {y:g}, {yaw:g}).",
        f" Cells {cell_size:g} m, robot radius {radius:g} m, unknown space"
        f" {'free' if settings.unknown_free else 'blocked'}; the free cells cover"
        f" {covered:.1%} of the image's free area.",
    ]
    # A stray pocket of free cells must not strand the plan: start in the largest region.
    grid = Grid(~free, largest_region_start(free), comments, frame)
    return ImportedMap(grid, (width, height), resolution, radius, covered, kept)


def check_frame_extent(
    source: str, origin: tuple[float, float, float], size: tuple[float, float]
) -> None:
    """Refuse an origin that puts a corner of the grid (``size`` metres) beyond
    :data:`MAX_FRAME_METRES`: the exports' coordinates would not be finite numbers."""
    x, y, yaw = origin
    cos, sin = math.cos(yaw), math.sin(yaw)
    width, height = size
    for u, v in ((0.0, 0.0), (width, 0.0), (0.0, height), (width, height)):
        corner = (x + u * cos - v * sin, y + u * sin + v * cos)
        if not all(abs(c) <= MAX_FRAME_METRES for c in corner):  # also False for inf, nan
            raise MapError(
                source,
                f"origin [{x:g}, {y:g}, {yaw:g}], which puts a corner of the map at"
                f" ({corner[0]:.6g}, {corner[1]:.6g}) m",
                f"an origin whose cells lie within {MAX_FRAME_METRES:g} m of (0, 0)",
            )


def _placement(floor: Floor, settings: ImportSettings) -> Placement | None:
    """The grid's placement the settings ask for; ``None`` for today's, from the image's corner."""
    if not settings.placed:
        return None
    angles = None if settings.grid_angle is None else (settings.grid_angle,)
    if angles is not None and settings.grid_offset is not None:
        return lay(floor, settings.cell_size, math.radians(angles[0]), settings.grid_offset)
    return best_placement(floor, settings.cell_size, angles, settings.grid_offset)


#: The default grid is shifted when the start's region holds less than this share of its free
#: cells: the rest is cut off by passages the robot fits through but the grid's moves miss.
CUT_OFF_SHARE = 0.5


def _unless_cut_off(
    floor: Floor, settings: ImportSettings, free: np.ndarray
) -> tuple[Placement | None, np.ndarray]:
    """Today's placement and its ``free`` cells, or, when the start's region holds less than
    :data:`CUT_OFF_SHARE` of them, the shift of the grid's lines (``--grid-offset auto``)
    whose cells cover the most floor, if its start's region holds more cells."""
    total = int(np.count_nonzero(free))
    if total == 0 or settings.placed or not settings.shift_cut_off:
        return None, free
    _, held = largest_region(free)
    if held >= CUT_OFF_SHARE * total:
        return None, free
    shifted = best_placement(floor, settings.cell_size, (0.0,), None)
    shifted_free = free_cells(floor, shifted)
    if not shifted_free.any() or largest_region(shifted_free)[1] <= held:
        return None, free
    return shifted, shifted_free


def _moves_clear(
    floor: Floor, free: np.ndarray, cell_size: float, blocking: np.ndarray
) -> np.ndarray:
    """``free`` without the cells a move out of which would come within the robot radius.

    Only cells with a blocking pixel within the radius plus half a cell of
    their centre can fail (:func:`~ccpp_tui.floor.placement.without_touching_moves`),
    so the footprint rule at that reach picks the few to test.
    """
    cell_px = cell_size / floor.resolution
    reach = (floor.robot_radius + cell_size / 2) / floor.resolution
    rows, columns = free.shape
    suspects = free & ~footprint_free(
        blocking, cell_px, reach, floor.outside_blocks, (columns, rows)
    )
    if not suspects.any():
        return free

    def centre_of(xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        centres: np.ndarray = np.column_stack((xs + 0.5, ys + 0.5)) * cell_size
        return centres

    return without_touching_moves(floor, free, centre_of, suspects)


def _pick(override: float | None, value: float) -> float:
    return value if override is None else override
