"""A ROS map_server YAML file, read and checked as Nav2's ``map_io.cpp`` (``loadMapYaml``) reads it.

The rules are listed in :mod:`ccpp_tui.maps.occupancy`; PyYAML is imported on first use, so
text maps never load it.
"""

from __future__ import annotations

import functools
import math
import re
import reprlib
import stat
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ccpp_tui.errors import InputError, MapError, quoted

TRINARY = "trinary"


SCALE = "scale"


RAW = "raw"


MODES = (TRINARY, SCALE, RAW)


#: A YAML line with a key only a ROS map YAML has (text maps never hold a colon).
_MAP_YAML_KEY = re.compile(
    r"^\s*(image|resolution|origin|occupied_thresh|free_thresh|negate|mode)\s*:", re.MULTILINE
)


YAML_SUFFIXES = (".yaml", ".yml")


#: The largest map YAML read, in bytes.  A real one is under 1 KB; PyYAML, in
#: pure Python, takes about a second for 64 KB of values.
MAX_MAP_YAML_BYTES = 16 * 1024

#: The most values (scalars, lists and mappings, each alias counted as all it
#: stands for) a map YAML may hold: a real one holds about 20.  This bounds
#: "billion laughs" aliases, which make a 1 KB file stand for a billion values.
MAX_YAML_VALUES = 1000

#: The deepest a map YAML's values may nest (a real one: 2, the origin's list).
MAX_YAML_DEPTH = 20


REQUIRED_KEYS = ("image", "resolution", "origin", "occupied_thresh", "free_thresh")


_YAML_EXPECTED = "a ROS map YAML with " + ", ".join(REQUIRED_KEYS)


@dataclass(frozen=True)
class MapYaml:
    """The fields of a ROS map_server YAML file that the import uses."""

    image: Path
    resolution: float
    origin: tuple[float, float, float]
    occupied_thresh: float
    free_thresh: float
    negate: bool = False
    mode: str = TRINARY


def looks_like_map_yaml(path: Path, text: str) -> bool:
    """True for a ``.yaml``/``.yml`` file or text with a ROS map YAML key."""
    return path.suffix.lower() in YAML_SUFFIXES or _MAP_YAML_KEY.search(text) is not None


def read_map_yaml(path: Path, text: str | None = None) -> MapYaml:
    """Read and check a ROS map_server YAML file; raises :class:`MapError`."""
    import yaml

    source = str(path)
    if text is None:
        text = _read_text(path)
    if len(text) > MAX_MAP_YAML_BYTES or len(text.encode("utf-8")) > MAX_MAP_YAML_BYTES:
        raise yaml_too_large(source)
    loader = _unique_key_loader()(text)
    try:
        document = loader.get_single_node()
        values = None if document is None else loader.construct_document(document)
    except _DuplicateKey as duplicate:
        raise MapError(source, duplicate.found, "each key once", *duplicate.second) from None
    except _TooMuchYaml as too_much:
        raise MapError(source, too_much.found, too_much.expected, *too_much.place) from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        problem = getattr(error, "problem", None) or "malformed YAML"
        line, column = (mark.line + 1, mark.column + 1) if mark is not None else (None, None)
        raise MapError(source, f"invalid YAML ({problem})", _YAML_EXPECTED, line, column) from None
    finally:
        loader.dispose()
    if not isinstance(values, dict) or not isinstance(document, yaml.MappingNode):
        raise MapError(source, "no YAML mapping", _YAML_EXPECTED, 1, 1)
    marks = {
        key.value: (value.start_mark.line + 1, value.start_mark.column + 1)
        for key, value in document.value
        if isinstance(key, yaml.ScalarNode)
    }
    for key in REQUIRED_KEYS:
        if key not in values:
            raise MapError(source, f"no '{key}' key", _YAML_EXPECTED)

    def fail(key: str, found: str, expected: str) -> MapError:
        line, column = marks.get(key, (None, None))
        return MapError(source, f"{key} {found}", expected, line, column)

    image = values["image"]
    if not isinstance(image, str) or not image:
        raise fail("image", _shown(image), "the image file's name")
    resolution = _number(values["resolution"])
    if resolution is None or resolution <= 0:
        raise fail(
            "resolution", _shown(values["resolution"]), "a positive number of metres a pixel"
        )
    origin = values["origin"]
    numbers = [_number(v) for v in origin] if isinstance(origin, list) else []
    if len(numbers) != 3 or any(v is None for v in numbers):
        raise fail("origin", _shown(origin), "[x, y, yaw], three numbers")
    thresholds = {}
    for key in ("occupied_thresh", "free_thresh"):
        value = _number(values[key])
        if value is None or not 0 <= value <= 1:
            raise fail(key, _shown(values[key]), "a number from 0 to 1")
        thresholds[key] = value
    negate = values.get("negate", 0)
    if not isinstance(negate, (bool, int)) or negate not in (0, 1):
        raise fail("negate", _shown(negate), "0, 1, true or false")
    mode = values.get("mode", TRINARY)
    if not isinstance(mode, str) or mode.lower() not in MODES:
        raise fail("mode", _shown(mode), "trinary, scale or raw")
    mode = mode.lower()  # as map_mode_from_string reads it
    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = path.parent / image_path
    x, y, yaw = (float(v) for v in numbers)  # type: ignore[arg-type]
    return MapYaml(
        image_path,
        resolution,
        (x, y, yaw),
        thresholds["occupied_thresh"],
        thresholds["free_thresh"],
        bool(negate),
        mode,
    )


def image_named_by(path: Path) -> Path | None:
    """The image a ROS map YAML names, or ``None`` for any other file (or an unreadable one).

    Only a regular ``.yaml``/``.yml`` file is read: a FIFO's content would be
    eaten by this look and a device may never end; the map's own read, which
    reads every map once, finds out what they hold.
    """
    if path.suffix.lower() not in YAML_SUFFIXES:
        return None
    try:
        if not stat.S_ISREG(path.stat().st_mode):
            return None
        return read_map_yaml(path).image
    except (OSError, InputError):
        return None


class _DuplicateKey(Exception):
    """A mapping gives a key twice: first at ``first``, again at ``second`` (line, column).

    ``written`` is the second key as the file spells it.
    """

    def __init__(self, written: str, first: tuple[int, int], second: tuple[int, int]) -> None:
        line, column = first
        self.found = (
            f"a second {quoted(written)} key (the first is on line {line}, column {column})"
        )
        self.second = second
        super().__init__(self.found)


class _TooMuchYaml(Exception):
    """A map YAML past :data:`MAX_YAML_VALUES` or :data:`MAX_YAML_DEPTH`, found at ``place``."""

    def __init__(self, found: str, expected: str, place: tuple[int, int]) -> None:
        self.found, self.expected, self.place = found, expected, place
        super().__init__(found)


def _shown(value: Any) -> str:
    """A YAML value as an error quotes it: short, however large or deep the value."""
    short = reprlib.Repr()
    short.maxlevel, short.maxlist, short.maxdict = 3, 6, 6
    short.maxstring = short.maxother = 60
    return short.repr(value)


@functools.cache
def _unique_key_loader() -> type[Any]:
    """PyYAML's safe loader, but a key given twice in one mapping raises :class:`_DuplicateKey`.

    PyYAML keeps the last of two equal keys without a word, so ``resolution:``
    written twice would silently take the second.  A key that a merge
    (``<<: *base``) brings in may be given again: overriding it is what the
    merge is for.  Defined on first use: text maps never import PyYAML.
    """
    import yaml

    class UniqueKeyLoader(yaml.SafeLoader):
        def __init__(self, stream: str) -> None:
            super().__init__(stream)
            self.values = 0  # composed so far, each alias counted as all it stands for
            self.depth = 0
            self.sizes: dict[int, int] = {}  # id(node) -> the values it stands for

        def compose_node(self, parent: Any, index: Any) -> Any:
            # PyYAML shares an aliased node, so composing a bomb is cheap; anything
            # that walks the values (constructing, quoting one in an error) is not.
            # Count what each alias stands for, and refuse past the limits.
            event = self.peek_event()  # type: ignore[no-untyped-call]
            mark = event.start_mark
            place = (mark.line + 1, mark.column + 1)
            if isinstance(event, yaml.AliasEvent):
                node = super().compose_node(parent, index)
                size = self.sizes.get(id(node))
                if size is None:
                    raise _TooMuchYaml(
                        f"an alias *{event.anchor} inside the value it names",
                        "values without recursive aliases",
                        place,
                    )
                self._count(size, place)
                return node
            self.depth += 1
            if self.depth > MAX_YAML_DEPTH:
                raise _TooMuchYaml(
                    f"values nested more than {MAX_YAML_DEPTH} deep",
                    "a ROS map YAML (its values nest 2 deep)",
                    place,
                )
            before = self.values
            node = super().compose_node(parent, index)
            self.depth -= 1
            self._count(1, place)
            self.sizes[id(node)] = self.values - before
            return node

        def _count(self, size: int, place: tuple[int, int]) -> None:
            self.values += size
            if self.values > MAX_YAML_VALUES:
                raise _TooMuchYaml(
                    f"more than {MAX_YAML_VALUES:,} values (aliases counted as what they name)",
                    "a ROS map YAML (it holds about 20)",
                    place,
                )

        def construct_mapping(self, node: Any, deep: bool = False) -> dict[Any, Any]:
            if isinstance(node, yaml.MappingNode):
                seen: dict[Any, tuple[int, int]] = {}
                for key_node, _ in node.value:
                    if key_node.tag == "tag:yaml.org,2002:merge":
                        continue
                    key = self.construct_object(key_node, deep=True)
                    place = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
                    try:
                        if key in seen:
                            written = (
                                key_node.value
                                if isinstance(key_node, yaml.ScalarNode)
                                else repr(key)
                            )
                            raise _DuplicateKey(written, seen[key], place)
                        seen[key] = place
                    except TypeError:  # an unhashable key: the base class refuses it
                        continue
            return super().construct_mapping(node, deep)

    return UniqueKeyLoader


def _number(value: Any) -> float | None:
    """A finite number from a YAML value; strings such as ``5e-2`` count, as yaml-cpp reads them."""
    if isinstance(value, bool):
        return None
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            return None
    if isinstance(value, (int, float)) and math.isfinite(value):
        return float(value)
    return None


def yaml_too_large(source: str) -> MapError:
    """The error of a map YAML over :data:`MAX_MAP_YAML_BYTES`."""
    return MapError(
        source,
        f"a map YAML of more than {MAX_MAP_YAML_BYTES:,} bytes",
        "a ROS map YAML (a real one is under 1 KB)",
    )


def _read_text(path: Path) -> str:
    """The file's text, read up to :data:`MAX_MAP_YAML_BYTES` (a longer file is refused)."""
    try:
        with path.open("rb") as handle:
            data = handle.read(MAX_MAP_YAML_BYTES + 1)
        if len(data) > MAX_MAP_YAML_BYTES:
            raise yaml_too_large(str(path))
        return data.decode("utf-8")
    except FileNotFoundError:
        raise MapError(str(path), "no such file", "an existing map file") from None
    except UnicodeDecodeError:
        raise MapError(str(path), "bytes that are not UTF-8", _YAML_EXPECTED) from None
    except OSError as error:
        found = (error.strerror or str(error)).lower()
        raise MapError(str(path), found, "a readable file") from None
