"""Paths the tests share (imported as ``from tests.helpers import MAPS_DIR``)."""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
#: The bundled maps folder; tests that take it as a fixture use ``maps_dir``.
MAPS_DIR = REPO / "maps"
