"""How long does a version-2 robot stand still between cells while the host replans?

Runs ``ccpp-tui simulate MAP --stream`` on a pty with hidden obstacles put on
the plan's path at the given steps, and the headless monitor on that pty with
``--record``, for ``--seconds`` of wall-clock time (or until DONE).  The
simulated robot drives ``--rate`` cells a second and stops at each obstacle
until the replanned route reaches it.  From the recording it reports, in the
host's time (when each line was read):

* the pause at each obstacle: from its ``OBS`` line to the next ``POS``;
* the longest gap between two ``POS`` lines elsewhere (the robot never waits
  on the host while it has moves in hand, so this is about 1 / rate);
* the host's own longest replan (from the monitor's progress lines).

Usage::

    python benchmarks/stream_replan_pause.py MAP [--steps 800 2400] [--rate 100] [--seconds 40]
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from ccpp_tui.maps.load import load_map
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.robot.checked import unframe


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("map")
    parser.add_argument("--steps", type=int, nargs="+", default=[800, 2400])
    parser.add_argument("--rate", type=float, default=100.0)
    parser.add_argument("--seconds", type=float, default=40.0)
    args = parser.parse_args()
    grid = load_map(args.map)
    plan = plan_coverage(grid)
    hidden = [plan.path[step + 1] for step in args.steps]
    print(f"{args.map}: {grid.width}x{grid.height}, plan of {len(plan.path) - 1} moves")
    print(f"hidden obstacles {hidden} (the moves after steps {args.steps}), {args.rate:g} cells/s")
    obstacles = [arg for cell in hidden for arg in ("--obstacle", f"{cell[0]},{cell[1]}")]
    simulate = [sys.executable, "-m", "ccpp_tui", "simulate", args.map, "--stream"]
    robot = subprocess.Popen(
        [*simulate, "--rate", str(args.rate), *obstacles],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    try:
        assert robot.stdout is not None
        port = robot.stdout.readline().split(": ", 1)[1].strip()
        with tempfile.TemporaryDirectory() as folder:
            recording = Path(folder) / "run.jsonl"
            monitor = [sys.executable, "-m", "ccpp_tui", "monitor", args.map, "--port", port]
            headless = ["--no-ui", "--until-done", "--json", "--record", str(recording)]
            try:
                result = subprocess.run(
                    [*monitor, *headless], capture_output=True, text=True, timeout=args.seconds
                )
                progress = result.stderr
            except subprocess.TimeoutExpired as stopped:
                progress = (stopped.stderr or b"").decode()
            written = recording if recording.exists() else recording.with_suffix(".jsonl.partial")
            records = [json.loads(line) for line in written.read_text().splitlines()[1:]]
    finally:
        robot.kill()
        robot.wait()
    report(records, progress)
    return 0


def report(records: list[dict[str, object]], progress: str) -> None:
    pauses: list[float] = []
    gaps: list[float] = []
    last_pos: float | None = None
    waiting_since: float | None = None
    for record in records:
        body = unframe(str(record["line"]))
        t = float(str(record["t"]))
        if body is None:
            continue
        kind = body.split(",")[0]
        if kind == "OBS" and waiting_since is None:
            waiting_since = t
        elif kind == "POS":
            if waiting_since is not None:
                pauses.append(t - waiting_since)
                waiting_since = None
            elif last_pos is not None:
                gaps.append(t - last_pos)
            last_pos = t
    steps = sum(1 for r in records if str(r["line"]).startswith("$POS,"))
    print(f"{steps} cells driven")
    for number, pause in enumerate(pauses, 1):
        print(f"obstacle {number}: the robot waited {pause:.3f} s from OBS to its next cell")
    if gaps:
        print(
            f"between cells elsewhere: median {statistics.median(gaps) * 1000:.1f} ms, "
            f"longest {max(gaps) * 1000:.1f} ms"
        )
    replans = re.findall(r"replans (\d+) \(longest ([\d.]+) s\)", progress)
    if replans:
        count, longest = replans[-1]
        print(f"host replans: {count}, the longest took {longest} s")


if __name__ == "__main__":
    sys.exit(main())
