"""How long importing an occupancy map and writing the metric exports and pictures take.

Imports the ROS maps of ``../shared/bench-maps/ros`` (when present) and a
generated 8192 x 8192 px image that becomes a 4096 x 4096 grid (the size
limit), then times each export on a plan of a 1024 x 1024 and a 4096 x 4096
generated map.  Prints the median of ``--runs`` runs (one untimed run first).
Usage::

    python benchmarks/occupancy_bench.py [--ros DIR] [--runs 3] [--quick]

``--quick`` leaves out the 4096 x 4096 plan, whose planning alone takes
about half a minute.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from PIL import Image

from ccpp_tui.bench.suite import sparse_rectangles
from ccpp_tui.export import metric, picture
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.occupancy import ImportSettings, import_image, import_ros_map
from ccpp_tui.planner import Plan
from ccpp_tui.planner.ccost import plan_coverage

ROS_DEFAULT = Path(__file__).resolve().parents[2] / "shared" / "bench-maps" / "ros"


def median_ms(job: Callable[[], object], runs: int) -> float:
    job()
    times = []
    for _ in range(runs):
        began = time.perf_counter()
        job()
        times.append(time.perf_counter() - began)
    return statistics.median(times) * 1000


def quiet(_: str) -> None:
    """Swallow the import's warnings: the timings are the point here."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ros", type=Path, default=ROS_DEFAULT)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    print(f"median of {args.runs} runs\n")
    print(f"{'import':<40} {'pixels':>10} {'grid':>11} {'ms':>7}")
    if (args.ros / "depot.yaml").is_file():
        for name, settings in (
            ("depot.yaml", ImportSettings(cell_size=0.3)),
            ("tb3_sandbox.yaml", ImportSettings()),
        ):
            path = args.ros / name
            imported = import_ros_map(path, settings, quiet)
            ms = median_ms(lambda p=path, s=settings: import_ros_map(p, s, quiet), args.runs)
            print(
                f"{name:<40} {_size(imported.pixels):>10} {_size(imported.grid.size):>11} {ms:7.1f}"
            )
        for png in sorted(args.ros.glob("*.png")):
            settings = ImportSettings(resolution=0.05)
            imported = import_image(png, settings, quiet)
            ms = median_ms(lambda p=png, s=settings: import_image(p, s, quiet), args.runs)
            grid_size = _size(imported.grid.size)
            print(f"{png.name:<40} {_size(imported.pixels):>10} {grid_size:>11} {ms:7.1f}")
    with tempfile.TemporaryDirectory() as folder:
        big = Path(folder) / "big.png"
        rng = np.random.default_rng(2017)
        grey = np.full((8192, 8192), 254, dtype=np.uint8)
        for _ in range(4000):  # furniture-sized blocks
            y, x = rng.integers(0, 8192 - 40, size=2)
            h, w = rng.integers(4, 40, size=2)
            grey[y : y + h, x : x + w] = 0
        Image.fromarray(grey).save(big)
        settings = ImportSettings(cell_size=0.1, resolution=0.05)
        imported = import_image(big, settings, quiet)
        ms = median_ms(lambda: import_image(big, settings, quiet), args.runs)
        print(f"{'generated 8192x8192 px, 0.1 m cells':<40} {_size(imported.pixels):>10} "
              f"{_size(imported.grid.size):>11} {ms:7.1f}")  # fmt: skip
        print("\nexport                          poses   csv ms  yaml ms  geojson ms  png ms")
        sides = (1024,) if args.quick else (1024, 4096)
        for side in sides:
            grid = sparse_rectangles(side, side, 0.002, 2017)
            plan = plan_coverage(grid, (0, 0))
            timings = export_timings(plan, grid, Path(folder), args.runs)
            cells = " ".join(f"{t:8.0f}" for t in timings)
            print(f"sparse {side}x{side:<18} {len(plan.xy):>10,} {cells}")


def export_timings(plan: Plan, grid: Grid, out: Path, runs: int) -> list[float]:
    """Median ms of the waypoint CSV, the ROS path, the GeoJSON and the PNG of ``plan``."""
    frame = metric.frame_of(grid, 0.25)
    return [
        median_ms(lambda: metric.write_waypoints_csv(plan, frame, out / "w.csv"), runs),
        median_ms(lambda: metric.write_ros_path(plan, frame, out / "p.yaml"), runs),
        median_ms(lambda: metric.write_geojson(plan, frame, out / "g.geojson"), runs),
        median_ms(lambda: picture.write_plan_png(plan, grid, out / "p.png"), runs),
    ]


def _size(size: tuple[int, int]) -> str:
    return f"{size[0]}x{size[1]}"


if __name__ == "__main__":
    main()
