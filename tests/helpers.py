"""What the tests share: the repository's paths, and commands run under a memory cap.

Imported as ``from tests.helpers import MAPS_DIR``.  :func:`run_capped` runs
``ccpp-tui`` in a child process under a memory and CPU cap: a test of what a
command does with an endless or huge input runs it there, so that a regression
ends in a ``MemoryError`` inside the cap instead of taking the machine's memory
(``resource.setrlimit(RLIMIT_AS)`` in the child only).
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
#: The bundled maps folder; tests that take it as a fixture use ``maps_dir``.
MAPS_DIR = REPO / "maps"


#: Address space a capped child may map: room for Python, numpy, the compiled
#: planners' runtime (numba with LLVM maps about 250 MB on import) and a map of
#: the size limit, far below what an unbounded read would take.
MEMORY_CAP = 768 * 1024 * 1024
#: CPU seconds a capped child may use before the kernel stops it.
CPU_CAP = 60


def run_capped(
    args: Sequence[str],
    *,
    memory: int = MEMORY_CAP,
    timeout: float = 120,
    cwd: Path | None = None,
) -> subprocess.CompletedProcess[str]:
    """``python -m ccpp_tui ARGS`` with at most ``memory`` bytes and :data:`CPU_CAP` seconds."""

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
        resource.setrlimit(resource.RLIMIT_CPU, (CPU_CAP, CPU_CAP))

    env = dict(os.environ)
    env["OPENBLAS_NUM_THREADS"] = "1"  # each BLAS thread reserves address space
    env["PYTHONPATH"] = str(REPO)
    return subprocess.run(
        [sys.executable, "-m", "ccpp_tui", *args],
        preexec_fn=cap,
        capture_output=True,
        text=True,
        errors="replace",
        timeout=timeout,
        cwd=cwd or REPO,
        stdin=subprocess.DEVNULL,
        check=False,
    )


def one_line_exit_2(result: subprocess.CompletedProcess[str]) -> str:
    """Assert ``result`` is one line on stderr, no traceback, exit status 2; the line."""
    assert result.returncode == 2, result.stderr[-2000:]
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr, result.stderr[
        -2000:
    ]
    return result.stderr
