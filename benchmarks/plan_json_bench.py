"""Time and peak memory of ``ccpp-tui plan MAP --json`` on cluttered maps, against planning.

For each side, the ``cluttered-SIDExSIDE`` map of ``ccpp-tui bench`` (each
cell an obstacle with probability 10%, seed 2017) is saved as a text file,
and the real command runs in fresh processes, ``--runs`` times with
``--json`` (its output to a file) and as many times without (the table).
Medians of:

* planning s: the planning time the command reports itself;
* JSON s: writing the JSON, the ``--json`` run's wall time less its planning
  time, less the same for the table run (start-up and loading the map are
  common to both);
* wall s and CPU s: the ``--json`` run's, start to exit (CPU: user and
  system time from ``os.wait4``, which a busy machine inflates less);
* peak MB and bytes per cell: the ``--json`` process's peak resident set
  size (``ru_maxrss`` from ``os.wait4``), interpreter and numpy included.

Usage::

    python benchmarks/plan_json_bench.py [--sides 1000,2000] [--runs 3] [--code DIR]

``--code DIR`` runs the command from another source checkout (its
``ccpp_tui`` first on ``PYTHONPATH``), to measure an earlier version alike.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ccpp_tui.bench.suite import DEFAULT_SEED, random_obstacles
from ccpp_tui.maps.load import save_map

#: The summary table's planning time row, e.g. ``planning time | 5,120.4 ms``.
TABLE_PLANNING = re.compile(r"planning time\D*([\d,.]+) ms")


def run_command(args: list[str], code: Path | None, output: Path) -> tuple[float, int, float]:
    """Run ``ccpp-tui ARGS`` with stdout to ``output``; its wall seconds, peak RSS, CPU seconds."""
    env = dict(os.environ)
    if code is not None:
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(code), env.get("PYTHONPATH")]))
    with output.open("wb") as stdout:
        began = time.perf_counter()
        # From the checkout's folder: ``-m`` puts the working folder first on the path.
        process = subprocess.Popen(
            [sys.executable, "-m", "ccpp_tui", *args], stdout=stdout, env=env, cwd=code
        )
        _, status, usage = os.wait4(process.pid, 0)
        wall = time.perf_counter() - began
    process.returncode = os.waitstatus_to_exitcode(status)
    if process.returncode:
        sys.exit(f"plan_json_bench: ccpp-tui {' '.join(args)} exited {process.returncode}")
    kib = 1 if sys.platform == "darwin" else 1024  # macOS reports bytes, Linux KiB
    return wall, usage.ru_maxrss * kib, usage.ru_utime + usage.ru_stime


def json_planning_seconds(output: Path) -> float:
    """``stats.seconds`` from the end of a ``plan --json`` output (the stats come last)."""
    with output.open("rb") as text:
        text.seek(max(0, output.stat().st_size - 4096))
        tail = text.read().decode()
    stats = tail[tail.rindex('"stats":') + len('"stats":') :].rstrip()[:-1]
    seconds: float = json.loads(stats)["seconds"]
    return seconds


def table_planning_seconds(output: Path) -> float:
    found = TABLE_PLANNING.search(output.read_text())
    if found is None:
        sys.exit(f"plan_json_bench: no planning time in {output}")
    return float(found.group(1).replace(",", "")) / 1000


def measure(side: int, runs: int, code: Path | None, folder: Path) -> dict[str, float]:
    map_path = folder / f"cluttered-{side}x{side}.txt"
    save_map(random_obstacles(side, side, 0.1, DEFAULT_SEED), map_path)
    planning, writing, walls, peaks, cpus = [], [], [], [], []
    for _ in range(runs):
        json_output, table_output = folder / "plan.json", folder / "plan.txt"
        json_wall, peak, cpu = run_command(["plan", str(map_path), "--json"], code, json_output)
        table_wall, _, _ = run_command(["plan", str(map_path)], code, table_output)
        json_planning = json_planning_seconds(json_output)
        table_planning = table_planning_seconds(table_output)
        planning.append(json_planning)
        writing.append((json_wall - json_planning) - (table_wall - table_planning))
        walls.append(json_wall)
        peaks.append(peak)
        cpus.append(cpu)
    return {
        "planning": statistics.median(planning),
        "json": statistics.median(writing),
        "wall": statistics.median(walls),
        "cpu": statistics.median(cpus),
        "peak": statistics.median(peaks),
        "bytes_per_cell": statistics.median(peaks) / side**2,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sides", default="1000,2000", help="map sides, comma-separated")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--code", type=Path, help="a source checkout to run the command from")
    args = parser.parse_args()
    sides = [int(side) for side in args.sides.split(",")]
    print(
        f"ccpp-tui plan MAP --json, cluttered maps (10% obstacles, seed {DEFAULT_SEED}), "
        f"median of {args.runs}; code: {args.code or 'this checkout'}; "
        f"load average {os.getloadavg()[0]:.2f}"
    )
    print(
        f"{'map':>10} {'planning s':>11} {'JSON s':>7} {'JSON/plan':>9} {'wall s':>7} "
        f"{'CPU s':>6} {'peak MB':>8} {'B/cell':>7}"
    )
    with tempfile.TemporaryDirectory() as folder:
        for side in sides:
            row = measure(side, args.runs, args.code, Path(folder))
            print(
                f"{side:>4}x{side:<5} {row['planning']:>11.2f} {row['json']:>7.2f} "
                f"{row['json'] / row['planning']:>9.2f} {row['wall']:>7.2f} {row['cpu']:>6.2f} "
                f"{row['peak'] / 1e6:>8.0f} {row['bytes_per_cell']:>7.0f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
