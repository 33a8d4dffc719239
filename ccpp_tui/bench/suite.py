"""The benchmark maps of ``ccpp-tui bench``: the paper's Table II, and far larger ones.

The paper (Gajjar et al. 2017, Table II) times its MATLAB planner on an Intel
i5-5200 at four sizes: 5x5 with 1 obstacle cell, 10x10 with 2, 50x50 with 10
and 100x100 with 20.  Those rows use the bundled ``maps/table2-*.txt`` files
(single random obstacle cells, seed 2017, start (0, 0)).  The rows beyond the
paper are generated here, reproducibly from a seed:

* ``scattered-300x300``: single obstacle cells at Table II's density (0.2%);
* ``sparse-1000x1000``: rectangles with sides of 1 to 8 cells covering about
  0.2% of the map;
* ``small-obstacles-1000x1000``: 1x1 to 2x2 blocks on about 5% of the map,
  which trap the greedy walk again and again and so force many backtracks;
* ``cluttered-100x100`` to ``cluttered-2000x2000``: each cell an obstacle
  with probability 10%, where the walk backtracks every 25 cells or so, some
  of the way across covered ground, so the searches weigh most.

They are measured by :mod:`ccpp_tui.bench.measure`.
"""

from __future__ import annotations

import stat
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ccpp_tui.errors import InputError, MapError
from ccpp_tui.files import mode_of
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map

if TYPE_CHECKING:
    from ccpp_tui.maps.occupancy import ImportSettings

#: The paper's Table II: (side, obstacle cells, MATLAB seconds on an i5-5200).
TABLE_II = ((5, 1, 0.009), (10, 2, 0.155), (50, 10, 0.191), (100, 20, 0.732))

#: Seed of the bundled Table II maps, and the default for generated maps.
DEFAULT_SEED = 2017

#: Where the bundled maps are in a source checkout.
BUNDLED_MAPS = Path(__file__).resolve().parents[2] / "maps"

#: The map file suffixes ``--maps DIR`` picks up.
MAP_SUFFIXES = (".txt", ".map", ".yaml", ".yml", ".png", ".pgm", ".bmp")


@dataclass(frozen=True)
class BenchMap:
    """A map to benchmark and where it came from."""

    name: str
    grid: Grid
    source: str
    paper_seconds: float | None = None


# -- generated maps --------------------------------------------------------


def scattered_cells(width: int, height: int, count: int, seed: int) -> Grid:
    """``count`` single obstacle cells at distinct random places, never the start (0, 0)."""
    rng = np.random.default_rng(seed)
    blocked = np.zeros(width * height, dtype=bool)
    blocked[1 + rng.choice(width * height - 1, size=count, replace=False)] = True
    return Grid(blocked.reshape(height, width), start=(0, 0))


def sparse_rectangles(
    width: int, height: int, fraction: float, seed: int, max_side: int = 8
) -> Grid:
    """Random rectangles (sides 1 to ``max_side``) until ``fraction`` of the cells are blocked.

    Rectangles that would cover the start (0, 0) are skipped.
    """
    rng = np.random.default_rng(seed)
    blocked = np.zeros((height, width), dtype=bool)
    wanted = round(fraction * width * height)
    count = 0
    while count < wanted:
        w, h = rng.integers(1, max_side + 1, size=2).tolist()
        x = int(rng.integers(0, max(1, width - w + 1)))
        y = int(rng.integers(0, max(1, height - h + 1)))
        if x == 0 and y == 0:
            continue
        block = blocked[y : y + h, x : x + w]
        count += block.size - int(np.count_nonzero(block))
        block[...] = True
    return Grid(blocked, start=(0, 0))


def small_obstacles(width: int, height: int, fraction: float, seed: int) -> Grid:
    """Many 1x1, 1x2, 2x1 and 2x2 blocks, about ``fraction`` of the cells in all.

    The 2x2 corner at the start (0, 0) is kept free.  Blocks may touch and
    wall in a few cells, which the planner reports as unreachable.
    """
    rng = np.random.default_rng(seed)
    blocks = round(fraction * width * height / 2.25)  # a block is 2.25 cells on average
    xs = rng.integers(0, max(1, width - 1), size=blocks)
    ys = rng.integers(0, max(1, height - 1), size=blocks)
    ws = rng.integers(1, 3, size=blocks)
    hs = rng.integers(1, 3, size=blocks)
    blocked = np.zeros((height, width), dtype=bool)
    for dx in (0, 1):
        for dy in (0, 1):
            pick = (dx < ws) & (dy < hs)
            blocked[np.minimum(ys[pick] + dy, height - 1), np.minimum(xs[pick] + dx, width - 1)] = (
                True
            )
    blocked[:2, :2] = False
    return Grid(blocked, start=(0, 0))


def random_obstacles(width: int, height: int, fraction: float, seed: int) -> Grid:
    """Each cell an obstacle with probability ``fraction``, the start (0, 0) always free.

    Cluttered ground: the greedy walk leaves single cells behind everywhere,
    so the planner backtracks about once every 25 cells, often far.
    """
    blocked = np.random.default_rng(seed).random((height, width)) < fraction
    blocked[0, 0] = False
    return Grid(blocked, start=(0, 0))


def _described(grid: Grid, text: str) -> Grid:
    grid.comments = [f" {text}"]
    return grid


def table2_maps(seed: int = DEFAULT_SEED) -> list[BenchMap]:
    """The paper's four sizes: the bundled files, or generated alike when they are absent."""
    rows = []
    for side, obstacles, matlab in TABLE_II:
        name = f"table2-{side}x{side}"
        path = BUNDLED_MAPS / f"{name}.txt"
        if path.is_file():
            grid, source = load_map(path), f"maps/{path.name}"
        else:
            source = f"generated: {obstacles} obstacle cells, seed {seed}"
            grid = _described(
                scattered_cells(side, side, obstacles, seed),
                f"Table II of Gajjar et al.: {side}x{side}, {source}, start (0,0).",
            )
        rows.append(BenchMap(name, grid, source, matlab))
    return rows


def standard_suite(seed: int = DEFAULT_SEED, quick: bool = False) -> list[BenchMap]:
    """Table II, then the larger generated maps (``quick``: only up to 300x300)."""
    suite = table2_maps(seed)
    recipes: list[tuple[str, str, Callable[[], Grid]]] = [
        (
            "scattered-300x300",
            "180 single obstacle cells (0.2%, Table II's density)",
            lambda: scattered_cells(300, 300, 180, seed),
        ),
        cluttered_recipe(100, seed),
    ]
    if not quick:
        recipes += [
            (
                "sparse-1000x1000",
                "rectangles with sides 1-8 on 0.2% of the cells",
                lambda: sparse_rectangles(1000, 1000, 0.002, seed),
            ),
            (
                "small-obstacles-1000x1000",
                "1x1 to 2x2 blocks on 5% of the cells",
                lambda: small_obstacles(1000, 1000, 0.05, seed),
            ),
            cluttered_recipe(1000, seed),
            cluttered_recipe(2000, seed),
        ]
    for name, what, build in recipes:
        source = f"generated: {what}, seed {seed}"
        text = f"ccpp-tui bench map {name}: {what}, seed {seed}, start (0,0)."
        suite.append(BenchMap(name, _described(build(), text), source))
    return suite


def cluttered_recipe(side: int, seed: int) -> tuple[str, str, Callable[[], Grid]]:
    """The name, description and builder of a ``cluttered-SIDExSIDE`` map."""
    return (
        f"cluttered-{side}x{side}",
        "each cell an obstacle with probability 10%",
        lambda: random_obstacles(side, side, 0.1, seed),
    )


def scaling_suite(seed: int = DEFAULT_SEED, quick: bool = False) -> list[BenchMap]:
    """The small-obstacles recipe at growing sizes, to show search work stays linear."""
    sides = (50, 100, 200) if quick else (250, 500, 1000)
    return [
        BenchMap(
            f"small-obstacles-{side}x{side}",
            small_obstacles(side, side, 0.05, seed),
            f"generated: 1x1 to 2x2 blocks on 5% of the cells, seed {seed}",
        )
        for side in sides
    ]


def folder_maps(
    folder: Path, settings: ImportSettings | None = None
) -> tuple[list[BenchMap], list[MapError]]:
    """Every map file in ``folder``, by name, and the load errors of the rest.

    Text, ``.map``, ROS map YAML and image files count; an image that a YAML
    in the folder names is read through that YAML only.  ``settings`` say how
    occupancy maps become cells.
    """
    from ccpp_tui.maps.ros_yaml import image_named_by

    expected = "a folder of map files"
    try:
        mode = mode_of(folder, expected)
    except InputError as error:
        raise MapError(error.source, error.found, error.expected) from None
    if mode is None or not stat.S_ISDIR(mode):
        raise MapError(str(folder), "no such folder" if mode is None else "a file", expected)
    paths = [
        path
        for path in sorted(folder.iterdir())
        if path.suffix.lower() in MAP_SUFFIXES and path.is_file()
    ]
    named = set()
    for path in paths:
        image = image_named_by(path)
        if image is not None:
            named.add(image.resolve())
    maps, errors = [], []
    for path in paths:
        if path.resolve() in named:
            continue
        try:
            maps.append(BenchMap(path.stem, load_map(path, settings), str(path)))
        except MapError as error:
            errors.append(error)
    return maps, errors


def save_suite(maps: Iterable[BenchMap], folder: Path) -> list[Path]:
    """Write the maps as text files into ``folder`` (created if needed)."""
    from ccpp_tui.maps.load import save_map

    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for bench_map in maps:
        path = folder / f"{bench_map.name}.txt"
        save_map(bench_map.grid, path)
        written.append(path)
    return written
