"""Shared test fixtures."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
MAPS = REPO / "maps"


def movingai_dir() -> Path | None:
    """The MovingAI maps: ``$CCPP_MOVINGAI_DIR``, else ``../shared/bench-maps/movingai``."""
    default = REPO.parent / "shared" / "bench-maps" / "movingai"
    candidate = Path(os.environ.get("CCPP_MOVINGAI_DIR", default))
    return candidate if candidate.is_dir() else None


@pytest.fixture
def movingai() -> Path:
    """The MovingAI maps folder; skips the test when it is not present."""
    folder = movingai_dir()
    if folder is None:
        pytest.skip("MovingAI maps not found: set CCPP_MOVINGAI_DIR or keep ../shared by the repo")
    return folder
