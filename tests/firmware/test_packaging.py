"""The sketches ship in the wheel, as package data that ``ccpp-tui firmware`` reads."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

from ccpp_tui.export import SHARED_HEADER_NAMES, shipped_header, shipped_sketch

REPO = Path(__file__).resolve().parents[2]
SKETCH = "ccpp_tui/firmware/ccpp_follower/ccpp_follower.ino"
STREAM_SKETCH = "ccpp_tui/firmware/ccpp_stream/ccpp_stream.ino"


def test_the_sketch_is_in_the_wheel(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(REPO)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    (wheel,) = tmp_path.glob("ccpp_tui-*.whl")
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
        assert SKETCH in names
        assert "ccpp_tui/robot/simavr.py" in names
        assert "ccpp_tui/export/arduino.py" in names
        assert archive.read(SKETCH) == shipped_sketch()
        assert archive.read(STREAM_SKETCH) == shipped_sketch("ccpp_stream")
        for name in SHARED_HEADER_NAMES:
            assert archive.read(f"ccpp_tui/firmware/{name}") == shipped_header(name)
