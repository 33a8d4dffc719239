"""Reading and saving a map file of any kind, told by its content, and checking a start cell."""

from __future__ import annotations

import os
from pathlib import Path

from ccpp_tui.errors import InputError, MapError
from ccpp_tui.files import STDOUT_NAMES, write_atomic
from ccpp_tui.maps import occupancy, ros_yaml
from ccpp_tui.maps.grid import MAX_SIDE, Cell, Grid
from ccpp_tui.maps.image import image_stream, looks_like_image
from ccpp_tui.maps.ros_yaml import looks_like_map_yaml
from ccpp_tui.maps.text import format_movingai, format_text, parse_map_bytes

#: The largest map file read: a MAX_SIDE x MAX_SIDE grid with CRLF line ends,
#: plus 4 MiB for comments, a header, blank lines and trailing spaces.  A
#: bigger file (or an endless one: /dev/zero) is refused after reading this
#: much, so no input can take more memory than a map of the size limit.
MAX_MAP_BYTES = MAX_SIDE * (MAX_SIDE + 2) + 4 * 1024 * 1024


#: Names that promise an image; such a file whose content is not one is refused as such.
IMAGE_SUFFIXES = frozenset(
    (".png", ".pgm", ".ppm", ".pbm", ".pnm", ".bmp", ".gif", ".jpg", ".jpeg", ".tif", ".tiff")
)


def check_map_name(name: str) -> None:
    """Refuse an empty map name: ``Path("")`` is the current folder, "found a directory"."""
    if not name:
        raise MapError("MAP", "an empty file name", "a map file")


def load_map(
    path: str | os.PathLike[str],
    settings: occupancy.ImportSettings | None = None,
    warn: occupancy.Warn | None = None,
) -> Grid:
    """Read a map file: text, MovingAI, a ROS map YAML or an image (told by content).

    A text file is read up to :data:`MAX_MAP_BYTES`; a longer one (or an
    endless one, such as ``/dev/zero``) is a :class:`MapError`.

    ``settings`` say how an occupancy map becomes cells (the defaults when
    ``None``); ``warn`` receives the import's warnings (default: stderr).
    """
    source = str(path)
    check_map_name(source)
    p = Path(path)
    settings = settings or occupancy.ImportSettings()
    warn = warn or occupancy.warn_on_stderr
    # A map YAML is read only up to its own, smaller limit (an endless one stops there).
    is_yaml = p.suffix.lower() in ros_yaml.YAML_SUFFIXES
    limit = ros_yaml.MAX_MAP_YAML_BYTES if is_yaml else MAX_MAP_BYTES
    try:
        handle = p.open("rb")
    except OSError as error:
        raise _read_error(source, error) from None
    with handle:  # read once: a pipe (``plan <(make-map)``) cannot be opened again
        try:
            head = handle.read(16)
            is_image = looks_like_image(head)
            image = image_stream(handle, head, source) if is_image else None
            data = b"" if is_image else head + handle.read(limit + 1 - len(head))
        except OSError as error:
            raise _read_error(source, error) from None
        if image is not None:
            return occupancy.import_image(p, settings, warn, image).grid
    if is_yaml and len(data) > limit:
        raise ros_yaml.yaml_too_large(source)
    if len(data) > MAX_MAP_BYTES:
        raise MapError(
            source,
            f"more than {MAX_MAP_BYTES:,} bytes",
            f"a map file of at most {MAX_SIDE}x{MAX_SIDE} cells (the size limit)",
        )
    if p.suffix.lower() in IMAGE_SUFFIXES:
        raise MapError(source, "a file that is not an image", "a PNG, PGM or BMP image")
    if b"\0" not in data:
        try:
            text = data.decode("utf-8").removeprefix("\ufeff")
        except UnicodeDecodeError:
            text = ""
        # An empty file is a text map, unless its name says it is a map YAML.
        if (text or not data) and looks_like_map_yaml(p, text):
            return occupancy.import_ros_map(p, settings, warn, text).grid
    grid = parse_map_bytes(data, source)
    # Said only for a map that is read: a refused one is its one line of error alone.
    occupancy.ignored_for_cells(source, settings, warn)
    return grid


def _read_error(source: str, error: OSError) -> MapError:
    """What went wrong opening or reading a map file, as its :class:`MapError`."""
    if isinstance(error, FileNotFoundError):
        return MapError(source, "no such file", "an existing map file")
    if isinstance(error, IsADirectoryError):
        return MapError(source, "a directory", "a map file")
    if isinstance(error, PermissionError):
        return MapError(source, "no permission to read it", "a readable map file")
    return MapError(source, f"a read error ({error.strerror or error})", "a readable map file")


def save_map(grid: Grid, path: str | os.PathLike[str]) -> None:
    """Write ``grid`` atomically: a temporary file in the same folder, then a rename.

    A ``.map`` path gets the MovingAI format, anything else the text format.
    If anything fails the old file is left exactly as it was.  A map is a
    file: ``-`` and ``/dev/stdout`` (which an export may stream to) are refused.
    """
    if os.fspath(path) in STDOUT_NAMES:
        raise InputError(os.fspath(path), "standard output", "a map file to save to")
    suffix = Path(path).suffix.lower()
    text = format_movingai(grid) if suffix == ".map" else format_text(grid)
    write_atomic(path, text.encode("utf-8"))  # comments may be any text the loader read


def parse_cell(text: str) -> Cell:
    """Parse ``"X,Y"`` (as given to ``--start``); raises ``ValueError``."""
    parts = text.replace(" ", "").split(",")
    if len(parts) != 2:
        raise ValueError(f"expected X,Y, got {text!r}")
    return int(parts[0]), int(parts[1])


def check_start(grid: Grid, cell: Cell, source: str) -> Cell:
    """Validate a start cell for ``grid``; raises :class:`MapError` if it is not free."""
    x, y = cell
    if not grid.in_bounds(x, y):
        raise MapError(
            source,
            f"start ({x}, {y}) outside the map",
            f"0 <= x < {grid.width} and 0 <= y < {grid.height}",
        )
    if grid.blocked[y, x]:
        raise MapError(source, f"start ({x}, {y}) on an obstacle", "a free cell")
    return cell
