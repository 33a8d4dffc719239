"""Small occupancy maps written for the tests, and the real ones beside the repository."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from tests.helpers import REPO


def ros_maps_dir() -> Path:
    """``../shared/bench-maps/ros`` (or ``$CCPP_ROS_MAPS_DIR``); skips the test when absent."""
    default = REPO.parent / "shared" / "bench-maps" / "ros"
    folder = Path(os.environ.get("CCPP_ROS_MAPS_DIR", default))
    if not (folder / "depot.yaml").is_file():
        pytest.skip("ROS maps not found: keep ../shared by the repo or set CCPP_ROS_MAPS_DIR")
    return folder


def write_pgm(path: Path, grey: np.ndarray, comment: str | None = None) -> Path:
    """A binary (P5) PGM of the 8-bit ``grey`` rows, top row first, as map_saver writes it."""
    height, width = grey.shape
    header = b"P5\n"
    if comment is not None:
        header += f"# {comment}\n".encode()
    header += f"{width} {height}\n255\n".encode()
    path.write_bytes(header + np.ascontiguousarray(grey, dtype=np.uint8).tobytes())
    return path


def write_map_yaml(folder: Path, image_name: str, name: str = "map.yaml", **fields: object) -> Path:
    """A ROS map YAML naming ``image_name``; ``fields`` override it and the saver's defaults."""
    values: dict[str, object] = {
        "image": image_name,
        "mode": "trinary",
        "resolution": 0.1,
        "origin": [0.0, 0.0, 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.25,
    }
    values.update(fields)
    lines = [f"{key}: {value}" for key, value in values.items() if value is not None]
    path = folder / name
    path.write_text("\n".join(lines) + "\n")
    return path


def write_room(folder: Path) -> Path:
    """A 2 x 2 m free room at 0.1 m a pixel: ``room.pgm`` and ``room.yaml``; the YAML's path."""
    write_pgm(folder / "room.pgm", np.full((20, 20), 254, dtype=np.uint8))
    return write_map_yaml(folder, "room.pgm", "room.yaml")
