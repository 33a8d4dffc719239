"""Shared fixtures, and the hypothesis profiles (``HYPOTHESIS_PROFILE=dev`` for a quick run)."""

from __future__ import annotations

import gc
import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner import Plan
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.planner.kernels import compile_all
from tests.helpers import MAPS_DIR, REPO
from tests.robot.helpers import FakeArduino

# "ci" (the default) tries enough examples to find rare maps; "dev" is a quick look.
# No deadline: the machines are shared, so one slow example is not a failure.
settings.register_profile(
    "ci", max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "dev", max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def movingai_dir() -> Path | None:
    """The MovingAI maps: ``$CCPP_MOVINGAI_DIR``, else ``../shared/bench-maps/movingai``."""
    default = REPO.parent / "shared" / "bench-maps" / "movingai"
    candidate = Path(os.environ.get("CCPP_MOVINGAI_DIR", default))
    return candidate if candidate.is_dir() else None


@pytest.fixture(scope="session", autouse=True)
def _compiled_kernels() -> None:
    """The planner kernels compiled (or loaded) once, before any test runs a command.

    A fresh checkout's first command compiles them: that costs some 20 s and,
    while LLVM works, more memory than a run ever takes, so the tests that time
    a command or bound its memory measure the run, not the first compile.  The
    test of the first compile itself uses a cache of its own.
    """
    compile_all()


@pytest.fixture(autouse=True)
def _private_config_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The app keeps preferences in the user's config folder: the test's own, not the real one."""
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))


@pytest.fixture(autouse=True)
def _unfrozen_objects() -> Iterator[None]:
    """The app freezes big results out of the garbage collector (``ui/long_lived.py``):
    a test's leftovers go back to it, so reference cycles among them are still collected."""
    yield
    gc.unfreeze()


@pytest.fixture
def maps_dir() -> Path:
    """The bundled maps folder, ``maps/``."""
    return MAPS_DIR


@pytest.fixture
def movingai() -> Path:
    """The MovingAI maps folder; skips the test when it is not present."""
    folder = movingai_dir()
    if folder is None:
        pytest.skip("MovingAI maps not found: set CCPP_MOVINGAI_DIR or keep ../shared by the repo")
    return folder


@pytest.fixture
def fig11() -> tuple[Grid, Plan]:
    grid = load_map(MAPS_DIR / "paper-fig11.txt")
    return grid, plan_coverage(grid)


@pytest.fixture
def room() -> tuple[Grid, Plan]:
    grid = load_map(MAPS_DIR / "room.txt")
    return grid, plan_coverage(grid)


@pytest.fixture
def arduino(tmp_path: Path) -> Iterator[FakeArduino]:
    fake = FakeArduino(tmp_path)
    fake.plug()
    yield fake
    if fake.port is not None:
        fake.unplug()
