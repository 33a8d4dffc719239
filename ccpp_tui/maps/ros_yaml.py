"""A ROS map_server YAML file, read and checked as Nav2's ``map_io.cpp`` (``loadMapYaml``) reads it.

The rules are listed in :mod:`ccpp_tui.maps.occupancy`; PyYAML is imported on first use, so
text maps never load it.
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ccpp_tui.errors import MapError, quoted

TRINARY = "trinary"


SCALE = "scale"


RAW = "raw"


MODES = (TRINARY, SCALE, RAW)


#: A YAML line with a key only a ROS map YAML has (text maps never hold a colon).
_MAP_YAML_KEY = re.compile(
    r"^\s*(image|resolution|origin|occupied_thresh|free_thresh|negate|mode)\s*:", re.MULTILINE
)


YAML_SUFFIXES = (".yaml", ".yml")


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
    loader = _unique_key_loader()(text)
    try:
        document = loader.get_single_node()
        values = None if document is None else loader.construct_document(document)
    except _DuplicateKey as duplicate:
        raise MapError(source, duplicate.found, "each key once", *duplicate.second) from None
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
        raise fail("image", repr(image), "the image file's name")
    resolution = _number(values["resolution"])
    if resolution is None or resolution <= 0:
        raise fail("resolution", repr(values["resolution"]), "a positive number of metres a pixel")
    origin = values["origin"]
    numbers = [_number(v) for v in origin] if isinstance(origin, list) else []
    if len(numbers) != 3 or any(v is None for v in numbers):
        raise fail("origin", repr(origin), "[x, y, yaw], three numbers")
    thresholds = {}
    for key in ("occupied_thresh", "free_thresh"):
        value = _number(values[key])
        if value is None or not 0 <= value <= 1:
            raise fail(key, repr(values[key]), "a number from 0 to 1")
        thresholds[key] = value
    negate = values.get("negate", 0)
    if not isinstance(negate, (bool, int)) or negate not in (0, 1):
        raise fail("negate", repr(negate), "0, 1, true or false")
    mode = values.get("mode", TRINARY)
    if not isinstance(mode, str) or mode.lower() not in MODES:
        raise fail("mode", repr(mode), "trinary, scale or raw")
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


def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise MapError(str(path), "no such file", "an existing map file") from None
    except UnicodeDecodeError:
        raise MapError(str(path), "bytes that are not UTF-8", _YAML_EXPECTED) from None
    except OSError as error:
        found = (error.strerror or str(error)).lower()
        raise MapError(str(path), found, "a readable file") from None
