"""Every headless command of the README's Usage runs as written, on the bundled maps."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import REPO

#: the commands that end by themselves without a robot, a terminal or minutes of work
RUN_AS_WRITTEN = ("plan", "compare", "firmware", "ports")


def usage_lines() -> list[str]:
    readme = (REPO / "README.md").read_text()
    block = readme.split("## Usage", 1)[1].split("```sh\n", 1)[1].split("```", 1)[0]
    return [line.split("  #", 1)[0].strip() for line in block.splitlines() if line.strip()]


def test_every_map_the_usage_names_is_bundled() -> None:
    named = {
        word for line in usage_lines() for word in shlex.split(line) if word.startswith("maps/")
    }
    assert "maps/hall.yaml" in named
    for name in named:
        assert list(REPO.glob(name)), name  # a file, or a pattern that finds some
    # The ROS map's image is bundled with it, and its licence is said.
    hall = (REPO / "maps" / "hall.yaml").read_text()
    assert re.search(r"^image: hall\.pgm$", hall, re.M) and "Licence: MIT" in hall
    assert (REPO / "maps" / "hall.pgm").stat().st_size < 32 * 1024


@pytest.mark.parametrize(
    "line",
    [
        line
        for line in usage_lines()
        if shlex.split(line)[1:2] and shlex.split(line)[1] in RUN_AS_WRITTEN
    ],
)
def test_the_usage_command_runs_as_written(line: str, tmp_path: Path) -> None:
    (tmp_path / "maps").symlink_to(REPO / "maps")
    (tmp_path / "home").mkdir()
    assert line.startswith("ccpp-tui ")
    # Through a shell, as typed: maps/*.txt is the shell's to expand, ~ is HOME.
    command = f"{shlex.quote(sys.executable)} -m ccpp_tui {line.removeprefix('ccpp-tui ')}"
    result = subprocess.run(
        command,
        shell=True,
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
        env={**os.environ, "HOME": str(tmp_path / "home")},
    )
    assert result.returncode == 0, result.stderr
    assert "warning" not in result.stderr
