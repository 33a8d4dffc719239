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


# Compiles every kernel in this one process and lists each compiled version.
SIGNATURES_REPORT = """
import gc, json
import ccpp_tui.planner
from ccpp_tui.planner import kernels
from numba.core.dispatcher import Dispatcher
for run in kernels._WARM_UPS + kernels._APART_WARM_UPS:
    run()
ours = [d for d in gc.get_objects() if isinstance(d, Dispatcher)
        and d.py_func.__module__.startswith("ccpp_tui.")]
print(json.dumps({d.py_func.__module__ + "." + d.__name__: [str(s) for s in d.signatures]
                  for d in ours}))
"""


def test_each_kernel_compiles_once_whatever_constants_its_callers_pass(tmp_path: Path) -> None:
    # numba's own dispatcher compiled push(path, 1, cell) apart from
    # push(path, length, cell), and so for ten more kernels.
    report = json.loads(run_python(tmp_path, "-c", SIGNATURES_REPORT).stdout)
    assert "ccpp_tui.planner.flat_kernel.push" in report
    assert "ccpp_tui.planner.drive.improve_kernel._improve_round" in report
    twice = {name: signatures for name, signatures in report.items() if len(signatures) > 1}
    assert not twice
    assert not [name for name, signatures in report.items() if "Literal" in str(signatures)]
