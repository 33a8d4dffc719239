"""Small, fast inputs for the tests that throw hostile values at the commands.

Every file here makes a command finish in well under a second when the
values around it are valid, so a test that expects a refusal cannot hang
if a regression lets the value through.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from tests.helpers import REPO

#: A 4x3 map with its start marked.
TINY_MAP = "; tiny\n....\n.#..\nS...\n"


def tiny_recording(path: Path) -> Path:
    """Write a recording of a short run that ends in DONE, every line at t = 0."""
    header = {"format": "ccpp-tui recording", "version": 1, "started": "", "source": "test"}
    lines = ["READY", "POS,0,0", "POS,1,0", "DONE"]
    records = [json.dumps(header)] + [json.dumps({"t": 0.0, "line": line}) for line in lines]
    path.write_text("\n".join(records) + "\n")
    return path


def ccpp(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "ccpp_tui", *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=120,
    )
