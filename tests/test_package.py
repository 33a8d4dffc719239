"""What importing the package sets up: numpy without transparent huge pages."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

# numpy's own switch, read back the way numpy's tests read it.
ASK = (
    "import ccpp_tui, numpy\n"
    "from numpy._core.multiarray import _get_madvise_hugepage\n"
    "print(_get_madvise_hugepage())\n"
)


def huge_pages_after_import(setting: str | None) -> str:
    env = {key: value for key, value in os.environ.items() if key != "NUMPY_MADVISE_HUGEPAGE"}
    if setting is not None:
        env["NUMPY_MADVISE_HUGEPAGE"] = setting
    done = subprocess.run(
        [sys.executable, "-c", ASK], env=env, capture_output=True, text=True, check=True
    )
    return done.stdout.strip()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="numpy asks for them on Linux")
def test_the_package_turns_numpys_huge_pages_off_before_numpy_loads() -> None:
    assert huge_pages_after_import(None) == "False"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="numpy asks for them on Linux")
def test_a_users_own_setting_wins() -> None:
    assert huge_pages_after_import("1") == "True"
