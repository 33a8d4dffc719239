"""The compiled kernels are cached on disk: a first run compiles and says so, later ones load.

Each test process gets an empty cache folder of its own (``NUMBA_CACHE_DIR``),
so the first run really compiles every kernel (the slowest test of this
folder, some 10 to 30 s).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from tests.helpers import MAPS_DIR

COMPILING = "compiling the planner kernels once"

# Plans with every registered planner and reports what numba's cache did.
CACHE_REPORT = """
import json
from ccpp_tui.planner.kernels import compile_stats, needs_compiling
from ccpp_tui.planner.registry import plan_with, planner_names
from ccpp_tui.maps.load import load_map
cold = needs_compiling()
grid = load_map({map!r})
for name in planner_names():
    plan_with(name, grid)
print(json.dumps({{"cold": cold, "stats": compile_stats()}}))
"""


def run_python(cache: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    return subprocess.run(
        [sys.executable, *args], env=env, capture_output=True, text=True, check=True, timeout=600
    )


def test_a_first_run_compiles_once_and_later_processes_load_from_the_cache(
    tmp_path: Path,
) -> None:
    room = str(MAPS_DIR / "room.txt")
    first = run_python(tmp_path, "-m", "ccpp_tui", "plan", room)
    assert first.stderr.count(COMPILING) == 1
    assert first.stderr.startswith("ccpp-tui: compiling the planner kernels once, about ")
    assert any(tmp_path.rglob("*.nbi"))  # the cache is where it was told to be

    report = json.loads(run_python(tmp_path, "-c", CACHE_REPORT.format(map=room)).stdout)
    assert report["cold"] is False
    stats = report["stats"]
    assert all(misses == 0 for _, misses in stats.values()), stats
    assert stats["ccpp_tui.planner.ccost_kernel.advance"][0] >= 1  # loaded, not compiled

    again = run_python(tmp_path, "-m", "ccpp_tui", "plan", room)
    assert COMPILING not in again.stderr
