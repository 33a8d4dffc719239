"""Reading ROS map_server YAML + images and plain images into coverage grids."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from ccpp_tui.errors import InputError, MapError
from ccpp_tui.maps.load import load_map
from ccpp_tui.maps.occupancy import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    ImportSettings,
    classify_pixels,
    footprint_free,
    import_ros_map,
    threshold_table,
)
from ccpp_tui.planner.ccost import plan_coverage
from tests.helpers import MAPS_DIR
from tests.maps.helpers import ros_maps_dir, write_map_yaml, write_pgm

WHITE, BLACK, SAVER_FREE, SAVER_UNKNOWN = 255, 0, 254, 205


def collect() -> tuple[list[str], object]:
    seen: list[str] = []
    return seen, seen.append


# -- a hand-made PGM worked out on paper ------------------------------------

# 6 x 4 pixels of 0.1 m, cells of 0.2 m: 3 columns and 2 rows of 2 x 2 pixels.
# Image row 0 is the top, so the map's row y = 1 is image rows 0-1.
PAPER = np.full((4, 6), SAVER_FREE, dtype=np.uint8)
PAPER[0, 5] = BLACK  # top right pixel: cell (2, 1)
PAPER[3, 0] = BLACK  # bottom left pixel: cell (0, 0)


def test_a_hand_made_pgm_gives_the_grid_worked_out_on_paper(tmp_path: Path) -> None:
    write_pgm(tmp_path / "paper.pgm", PAPER, comment="CREATOR: a test")
    yaml_path = write_map_yaml(tmp_path, "paper.pgm", resolution=0.1)
    grid = load_map(yaml_path, ImportSettings(cell_size=0.2))
    # Robot radius 0.1 m = half a cell: only the cells holding a black pixel are blocked;
    # pixels of the cell next door are exactly 0.1 m from the centre and do not count.
    assert grid.size == (3, 2)
    assert grid.blocked.tolist() == [[True, False, False], [False, False, True]]
    assert grid.frame is not None
    assert (grid.frame.origin_x, grid.frame.origin_y, grid.frame.yaw) == (0.0, 0.0, 0.0)
    assert grid.frame.cell_size == 0.2
    # 22 free pixels, 16 of them in the 4 free cells.
    assert grid.frame.free_area_covered == pytest.approx(16 / 22)


def test_a_wider_robot_blocks_the_cells_within_its_radius(tmp_path: Path) -> None:
    # 10 x 6 pixels, 5 x 3 cells; one black pixel at (4, 2) px from the bottom left: the
    # lower-left pixel of cell (2, 1), whose centre is at (5, 3) px.
    grey = np.full((6, 10), SAVER_FREE, dtype=np.uint8)
    grey[6 - 1 - 2, 4] = BLACK
    write_pgm(tmp_path / "dot.pgm", grey)
    yaml_path = write_map_yaml(tmp_path, "dot.pgm", resolution=0.1)

    def blocked(radius: float) -> list[list[int]]:
        settings = ImportSettings(cell_size=0.2, robot_radius=radius, unknown_free=True)
        rows = load_map(yaml_path, settings).blocked[::-1]  # top row first, as drawn here
        return rows.astype(int).tolist()

    # 0.15 m = 1.5 px: centres within 1.5 px of the pixel square: (1, 0) at 1.41 px, (1, 1)
    # and (2, 0) at 1 px, (2, 1) at 0; (3, 1) and (2, 2) are 2 px away.
    assert blocked(0.15) == [
        [0, 0, 0, 0, 0],
        [0, 1, 1, 0, 0],
        [0, 1, 1, 0, 0],
    ]
    # 0.25 m = 2.5 px adds the cells 2 and 2.24 px away, not (3, 2) at 2.83 px.
    assert blocked(0.25) == [
        [0, 1, 1, 0, 0],
        [0, 1, 1, 1, 0],
        [0, 1, 1, 1, 0],
    ]


def test_space_outside_the_image_is_unknown(tmp_path: Path) -> None:
    write_pgm(tmp_path / "open.pgm", np.full((4, 6), SAVER_FREE, dtype=np.uint8))
    yaml_path = write_map_yaml(tmp_path, "open.pgm", resolution=0.1)
    # 0.15 m reaches past the image's edge from every cell but none: all blocked.
    with pytest.raises(MapError, match=r"no 0.2 m cell where a robot of radius 0.15 m fits"):
        load_map(yaml_path, ImportSettings(cell_size=0.2, robot_radius=0.15))
    free = load_map(yaml_path, ImportSettings(cell_size=0.2, robot_radius=0.15, unknown_free=True))
    assert not free.blocked.any()


def test_the_strip_narrower_than_a_cell_is_left_out(tmp_path: Path) -> None:
    write_pgm(tmp_path / "odd.pgm", np.full((5, 5), SAVER_FREE, dtype=np.uint8))
    grid = load_map(write_map_yaml(tmp_path, "odd.pgm"), ImportSettings(cell_size=0.2))
    assert grid.size == (2, 2)
    assert grid.frame is not None and grid.frame.free_area_covered == pytest.approx(16 / 25)


def test_negate_swaps_black_and_white(tmp_path: Path) -> None:
    write_pgm(tmp_path / "paper.pgm", 255 - PAPER)
    yaml_path = write_map_yaml(tmp_path, "paper.pgm", negate=1)
    grid = load_map(yaml_path, ImportSettings(cell_size=0.2))
    assert grid.blocked.tolist() == [[True, False, False], [False, False, True]]


# -- the modes and thresholds, as map_io.cpp reads them ----------------------


def test_trinary_thresholds_are_inclusive_in_single_precision() -> None:
    table = threshold_table("trinary", False, 0.65, 0.25)
    # occ = 1 - g / 255: 89 -> 0.65098 (occupied), 90 -> 0.6471, 191 -> 0.2510, 192 -> 0.2471.
    assert table[[0, 89, 90, 191, 192, 255]].tolist() == [
        OCCUPIED, OCCUPIED, UNKNOWN, UNKNOWN, FREE, FREE
    ]  # fmt: skip
    # 51 / 255 is 0.2 exactly on paper; in float 1 - 0.2 rounds to 0.8 the same way Nav2 sees it.
    exact = threshold_table("trinary", False, 0.8, 0.2)
    shade = np.float32(51) / np.float32(255)
    assert (exact[51] == OCCUPIED) == (float(np.float32(1) - shade) >= 0.8)
    assert threshold_table("trinary", True, 0.65, 0.25)[[0, 255]].tolist() == [FREE, OCCUPIED]


def test_the_saver_unknown_grey_is_unknown_in_trinary_mode_only() -> None:
    grey = np.array([[SAVER_UNKNOWN, SAVER_FREE, BLACK]], dtype=np.uint8)
    classes, kept = classify_pixels(grey, None, "trinary", False, 0.65, 0.25)
    assert classes.tolist() == [[UNKNOWN, FREE, OCCUPIED]] and kept == 1
    # With the thresholds of tb3_sandbox (free_thresh 0.196) 205 is unknown anyway: no warning.
    classes, kept = classify_pixels(grey, None, "trinary", False, 0.65, 0.196)
    assert classes.tolist() == [[UNKNOWN, FREE, OCCUPIED]] and kept == 0
    # Scale mode reads it as Nav2 does: free by the thresholds.
    classes, kept = classify_pixels(grey, None, "scale", False, 0.65, 0.25)
    assert classes.tolist() == [[FREE, FREE, OCCUPIED]] and kept == 0


def test_scale_mode_keeps_the_in_between_greys_unknown() -> None:
    grey = np.array([[0, 128, 255]], dtype=np.uint8)
    classes, _ = classify_pixels(grey, None, "scale", False, 0.65, 0.25)
    assert classes.tolist() == [[OCCUPIED, UNKNOWN, FREE]]


def test_raw_mode_reads_grey_as_percent_and_ignores_alpha() -> None:
    grey = np.array([[0, 25, 50, 65, 100, 101, 200, 255]], dtype=np.uint8)
    alpha = np.zeros_like(grey)
    classes, _ = classify_pixels(grey, alpha, "raw", False, 0.65, 0.25)
    assert classes.tolist() == [
        [FREE, FREE, UNKNOWN, OCCUPIED, OCCUPIED, UNKNOWN, UNKNOWN, UNKNOWN]
    ]


def test_each_mode_through_a_yaml(tmp_path: Path) -> None:
    grey = np.full((2, 6), SAVER_FREE, dtype=np.uint8)
    grey[:, 2:4] = 128  # in between: unknown in trinary and scale mode
    write_pgm(tmp_path / "mid.pgm", grey)
    for mode in ("trinary", "scale"):
        path = write_map_yaml(tmp_path, "mid.pgm", name=f"{mode}.yaml", mode=mode)
        grid = load_map(path, ImportSettings(cell_size=0.2))
        assert grid.blocked.tolist() == [[False, True, False]], mode
    # raw: 0 is free (0 %), 100 occupied, 50 between the thresholds and 254 out of 0..100.
    raw_grey = np.array([[0, 0, 100, 100, 50, 50, 254, 254]] * 2, dtype=np.uint8)
    write_pgm(tmp_path / "raw.pgm", raw_grey)
    path = write_map_yaml(tmp_path, "raw.pgm", name="raw.yaml", mode="raw")
    grid = load_map(path, ImportSettings(cell_size=0.2, unknown_free=True))
    assert grid.blocked.tolist() == [[False, True, False, False]]


def test_alpha_below_255_is_unknown(tmp_path: Path) -> None:
    rgba = np.full((2, 4, 4), 255, dtype=np.uint8)
    rgba[:, 2:, 3] = 254
    Image.fromarray(rgba, "RGBA").save(tmp_path / "alpha.png")
    grid = load_map(tmp_path / "alpha.png", ImportSettings(cell_size=0.2, resolution=0.1))
    assert grid.blocked.tolist() == [[False, True]]


def test_colour_is_turned_to_rec601_luma(tmp_path: Path) -> None:
    rgb = np.zeros((2, 6, 3), dtype=np.uint8)
    rgb[:, 0:2] = (255, 255, 255)  # free
    rgb[:, 2:4] = (0, 255, 0)  # luma 150: occ 0.41, unknown
    rgb[:, 4:6] = (0, 0, 255)  # luma 29: occupied
    Image.fromarray(rgb, "RGB").save(tmp_path / "rgb.png")
    settings = ImportSettings(cell_size=0.2, resolution=0.1, free_thresh=0.42)
    grid = load_map(tmp_path / "rgb.png", settings)
    assert grid.blocked.tolist() == [[False, False, True]]


def test_a_saver_unknown_region_is_not_covered_and_is_reported(tmp_path: Path) -> None:
    grey = np.full((20, 20), SAVER_FREE, dtype=np.uint8)
    grey[:, 10:] = SAVER_UNKNOWN  # the right half was never seen
    write_pgm(tmp_path / "half.pgm", grey)
    yaml_path = write_map_yaml(tmp_path, "half.pgm", free_thresh=0.25)
    warnings, warn = collect()
    imported = import_ros_map(yaml_path, ImportSettings(cell_size=0.2), warn)  # type: ignore[arg-type]
    plan = plan_coverage(imported.grid, imported.grid.effective_start)
    assert max(x for x, _ in plan.path) < 5  # cells 5..9 hold the right half
    assert imported.saver_unknown_kept == 200
    assert len(warnings) == 1 and "200 pixels of grey 205" in warnings[0]
    assert "free_thresh 0.25" in warnings[0]


def test_a_rotated_origin_is_kept_in_the_frame(tmp_path: Path) -> None:
    write_pgm(tmp_path / "paper.pgm", PAPER)
    yaml_path = write_map_yaml(tmp_path, "paper.pgm", origin=[1.5, -2.0, math.pi / 2])
    grid = load_map(yaml_path, ImportSettings(cell_size=0.2))
    assert grid.frame is not None
    assert grid.frame.yaw == pytest.approx(math.pi / 2)
    centre = grid.frame.centres(np.array([[0, 0], [2, 1]]))
    # The grid's x axis points along +y of the map: cell (i, j) centre at (1.5 - v, -2.0 + u).
    assert centre.ravel().tolist() == pytest.approx([1.4, -1.9, 1.2, -1.5])


def test_the_mode_is_read_in_any_case_as_nav2_does(tmp_path: Path) -> None:
    grey = np.array([[0, 0, 100, 100]] * 2, dtype=np.uint8)
    write_pgm(tmp_path / "raw.pgm", grey)
    path = write_map_yaml(tmp_path, "raw.pgm", mode="Raw")
    assert load_map(path, ImportSettings(cell_size=0.2)).blocked.tolist() == [[False, True]]


def test_a_yaml_without_mode_or_negate_is_trinary(tmp_path: Path) -> None:
    write_pgm(tmp_path / "paper.pgm", PAPER)
    path = write_map_yaml(tmp_path, "paper.pgm", mode=None, negate=None)
    assert load_map(path, ImportSettings(cell_size=0.2)).blocked[1, 2]


def test_the_image_path_is_relative_to_the_yaml(tmp_path: Path) -> None:
    (tmp_path / "maps").mkdir()
    write_pgm(tmp_path / "maps" / "paper.pgm", PAPER)
    path = write_map_yaml(tmp_path / "maps", "paper.pgm")
    assert load_map(path, ImportSettings(cell_size=0.2)).size == (3, 2)


# -- bad input: one MapError naming the file and what was expected ----------


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"resolution": None}, "found no 'resolution' key, expected a ROS map YAML"),
        ({"resolution": 0}, "resolution 0, expected a positive number"),
        ({"resolution": -0.05}, "resolution -0.05, expected a positive number"),
        ({"occupied_thresh": 1.5}, "occupied_thresh 1.5, expected a number from 0 to 1"),
        ({"free_thresh": -0.1}, "free_thresh -0.1, expected a number from 0 to 1"),
        ({"free_thresh": 0.7}, "free_thresh 0.7 above occupied_thresh 0.65"),
        ({"origin": [0, 0]}, "origin [0, 0], expected [x, y, yaw]"),
        ({"mode": "fancy"}, "mode 'fancy', expected trinary, scale or raw"),
        ({"negate": "perhaps"}, "negate 'perhaps', expected 0, 1, true or false"),
        ({"image": "missing.pgm"}, "missing.pgm: found no such file, expected the image"),
    ],
)
def test_bad_yaml_fields_are_one_clear_error(
    tmp_path: Path, fields: dict[str, object], message: str
) -> None:
    write_pgm(tmp_path / "paper.pgm", PAPER)
    path = write_map_yaml(tmp_path, "paper.pgm", **fields)
    with pytest.raises(MapError) as caught:
        load_map(path, ImportSettings(cell_size=0.2))
    assert message in str(caught.value)
    assert "\n" not in str(caught.value)


def test_a_yaml_syntax_error_names_the_line(tmp_path: Path) -> None:
    path = tmp_path / "broken.yaml"
    path.write_text("image: a.pgm\nresolution: [0.05\n")
    with pytest.raises(MapError, match=r"broken.yaml:\d+:\d+: found invalid YAML"):
        load_map(path)


DUPLICATED = """\
image: paper.pgm
resolution: 0.1
origin: [0.0, 0.0, 0.0]
occupied_thresh: 0.65
free_thresh: 0.25
  # a second resolution, as an edit by hand leaves one
resolution: 0.05
"""


def test_a_duplicate_key_names_its_second_place_instead_of_taking_the_last(
    tmp_path: Path,
) -> None:
    write_pgm(tmp_path / "paper.pgm", PAPER)
    path = tmp_path / "map.yaml"
    path.write_text(DUPLICATED)
    with pytest.raises(MapError) as caught:
        load_map(path, ImportSettings(cell_size=0.2))
    assert str(caught.value) == (
        f"{path}:7:1: found a second 'resolution' key (the first is on line 2, column 1),"
        " expected each key once"
    )
    # A flow mapping, a quoted key: the same key all the same.
    path.write_text(
        "{image: paper.pgm, resolution: 0.1, origin: [0, 0, 0], occupied_thresh: 0.65,"
        ' free_thresh: 0.25, "free_thresh": 0.3}\n'
    )
    with pytest.raises(MapError) as caught:
        load_map(path, ImportSettings(cell_size=0.2))
    assert str(caught.value).endswith(
        "map.yaml:1:98: found a second 'free_thresh' key (the first is on line 1, column 79),"
        " expected each key once"
    )


def test_a_merge_key_and_the_key_it_overrides_are_not_duplicates(tmp_path: Path) -> None:
    write_pgm(tmp_path / "paper.pgm", PAPER)
    path = tmp_path / "map.yaml"
    path.write_text(
        "saver: &saver {occupied_thresh: 0.65, free_thresh: 0.25, resolution: 0.05}\n"
        "<<: *saver\nimage: paper.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n"
    )
    assert load_map(path, ImportSettings(cell_size=0.2)).size == (3, 2)  # 0.1 m pixels


def test_a_bad_value_names_its_line(tmp_path: Path) -> None:
    write_pgm(tmp_path / "paper.pgm", PAPER)
    path = write_map_yaml(tmp_path, "paper.pgm", resolution="fast")
    with pytest.raises(MapError, match=r"map.yaml:3:13: found resolution 'fast'"):
        load_map(path)


def test_an_image_that_is_not_one(tmp_path: Path) -> None:
    (tmp_path / "fake.pgm").write_text("#####\n#...#\n")
    path = write_map_yaml(tmp_path, "fake.pgm")
    with pytest.raises(MapError, match=r"fake.pgm: found a file that is not an image"):
        load_map(path)
    with pytest.raises(MapError, match=r"fake.pgm: found a file that is not an image"):
        load_map(tmp_path / "fake.pgm")


def test_an_image_needs_a_resolution(tmp_path: Path) -> None:
    write_pgm(tmp_path / "plain.pgm", PAPER)
    with pytest.raises(MapError, match="expected --resolution M"):
        load_map(tmp_path / "plain.pgm")


def test_a_grid_too_large_after_downsampling(tmp_path: Path) -> None:
    write_pgm(tmp_path / "long.pgm", np.full((1, 4097), SAVER_FREE, dtype=np.uint8))
    settings = ImportSettings(cell_size=0.05, resolution=0.05, unknown_free=True)
    with pytest.raises(MapError, match=r"a grid of 4097x1 cells.*at most 4096 cells a side"):
        load_map(tmp_path / "long.pgm", settings)
    wider = ImportSettings(cell_size=0.1, resolution=0.05, unknown_free=True)
    with pytest.raises(MapError, match=r"at least one 0.1 m cell"):
        load_map(tmp_path / "long.pgm", wider)


def test_a_cell_smaller_than_a_pixel(tmp_path: Path) -> None:
    write_pgm(tmp_path / "paper.pgm", PAPER)
    with pytest.raises(MapError, match=r"a cell size of 0.05 m, smaller than its 0.1 m pixels"):
        load_map(write_map_yaml(tmp_path, "paper.pgm"), ImportSettings(cell_size=0.05))


@pytest.mark.parametrize(
    ("settings", "option"),
    [
        (ImportSettings(cell_size=0), "--cell-size"),
        (ImportSettings(robot_radius=-1), "--robot-radius"),
        (ImportSettings(resolution=0), "--resolution"),
        (ImportSettings(occupied_thresh=2), "--occupied-thresh"),
        (ImportSettings(free_thresh=-0.5), "--free-thresh"),
    ],
)
def test_bad_option_values(tmp_path: Path, settings: ImportSettings, option: str) -> None:
    write_pgm(tmp_path / "paper.pgm", PAPER)
    with pytest.raises(InputError, match=f"^{option}: "):
        load_map(write_map_yaml(tmp_path, "paper.pgm"), settings)


def test_text_maps_are_still_text() -> None:
    grid = load_map(MAPS_DIR / "room.txt")
    assert grid.frame is None and grid.size == (40, 20)


# -- the real maps -----------------------------------------------------------


def test_nav2_depot_and_tb3_sandbox() -> None:
    folder = ros_maps_dir()
    warnings, warn = collect()
    depot = import_ros_map(folder / "depot.yaml", ImportSettings(cell_size=0.3), warn)  # type: ignore[arg-type]
    assert depot.pixels == (604, 307)
    assert depot.grid.size == (100, 51)  # floor(30.2 / 0.3), floor(15.35 / 0.3)
    assert depot.saver_unknown_kept > 0 and len(warnings) == 1
    assert 0.8 < depot.free_area_covered < 1.0
    # tb3_sandbox: no mode key, a comment line in the PGM, origin (-10, -10).
    sandbox = import_ros_map(folder / "tb3_sandbox.yaml", ImportSettings(), warn)  # type: ignore[arg-type]
    assert sandbox.grid.size == (76, 76)
    assert sandbox.grid.frame is not None
    assert (sandbox.grid.frame.origin_x, sandbox.grid.frame.origin_y) == (-10.0, -10.0)
    assert len(warnings) == 1  # free_thresh 0.196 already reads 205 as unknown


def test_ipa_floor_plans_with_a_resolution() -> None:
    folder = ros_maps_dir()
    settings = ImportSettings(cell_size=0.25, resolution=0.05)
    for name in ("lab_ipa_furnitures", "office_a_furnitures", "Freiburg52_scan_furnitures"):
        grid = load_map(folder / f"{name}.png", settings, warn=lambda _: None)
        assert grid.frame is not None and 0.5 < (grid.frame.free_area_covered or 0) <= 1


def test_footprint_matches_a_direct_distance_check_on_depot() -> None:
    """The fast rule against the definition, pixel by pixel, on part of a real map."""
    folder = ros_maps_dir()
    from ccpp_tui.maps.image import read_grey

    grey = read_grey(folder / "depot.pgm").grey
    classes, _ = classify_pixels(grey[-80:, :120], None, "trinary", False, 0.65, 0.25)
    blocking = classes[::-1] != FREE
    cell_px, radius_px = 6.0, 3.5
    free = footprint_free(blocking, cell_px, radius_px, True, (20, 13))
    ys, xs = np.nonzero(blocking)
    for row in range(13):
        for column in range(20):
            cx, cy = (column + 0.5) * cell_px, (row + 0.5) * cell_px
            dx = np.maximum(0, np.maximum(xs - cx, cx - (xs + 1)))
            dy = np.maximum(0, np.maximum(ys - cy, cy - (ys + 1)))
            near = np.hypot(dx, dy).min() < radius_px
            edge = min(cx, cy, 120 - cx, 80 - cy) < radius_px
            assert free[row, column] == (not (near or edge)), (column, row)


def test_an_empty_file_is_an_empty_text_map_not_an_image(tmp_path: Path) -> None:
    (tmp_path / "empty.txt").write_bytes(b"")
    with pytest.raises(MapError, match="found no grid rows"):
        load_map(tmp_path / "empty.txt")


def test_an_imported_map_starts_in_its_largest_region(tmp_path: Path) -> None:
    grey = np.full((10, 20), SAVER_FREE, dtype=np.uint8)
    grey[:, 4:6] = BLACK  # a wall: a 2-cell-wide pocket on the left, the room on the right
    write_pgm(tmp_path / "pocket.pgm", grey)
    grid = load_map(write_map_yaml(tmp_path, "pocket.pgm"), ImportSettings(cell_size=0.2))
    assert grid.default_start() == (0, 0)  # the pocket
    assert grid.start == (3, 0)  # the room's lowest, leftmost cell
    plan = plan_coverage(grid, grid.effective_start)
    assert plan.stats.covered == 7 * 5 and plan.stats.unreachable == 2 * 5


@pytest.mark.parametrize(
    "data",
    [
        b"P5\n6",  # the header ends before the height
        b"P5\n6 4\n",  # ... before the largest grey value
        b"P5\n6 4\n2x5\n",  # a largest grey value that is not a number
        b"P5\n6\xfc 4\n255\n",  # a width that is not a number
    ],
)
def test_a_pgm_with_a_damaged_header_is_one_clear_error(tmp_path: Path, data: bytes) -> None:
    (tmp_path / "cut.pgm").write_bytes(data)
    for path in (write_map_yaml(tmp_path, "cut.pgm"), tmp_path / "cut.pgm"):
        with pytest.raises(MapError, match=r"cut.pgm: found a damaged image \(.+\), expected"):
            load_map(path, ImportSettings(resolution=0.1))


@pytest.mark.parametrize("negate", [2, -1])
def test_negate_is_0_or_1_as_the_docs_say(tmp_path: Path, negate: int) -> None:
    write_pgm(tmp_path / "paper.pgm", PAPER)
    path = write_map_yaml(tmp_path, "paper.pgm", negate=negate)
    with pytest.raises(MapError, match=rf"map.yaml:\d+:9: found negate {negate}, expected 0, 1"):
        load_map(path, ImportSettings(cell_size=0.2))


def test_an_empty_yaml_is_a_yaml_without_a_mapping_not_a_text_map(tmp_path: Path) -> None:
    (tmp_path / "empty.yaml").write_bytes(b"")
    with pytest.raises(MapError, match=r"empty\.yaml:1:1: found no YAML mapping, expected a ROS"):
        load_map(tmp_path / "empty.yaml")


def test_a_webp_image_is_read_as_an_image(tmp_path: Path) -> None:
    Image.fromarray(PAPER).save(tmp_path / "paper.webp", lossless=True)
    grid = load_map(tmp_path / "paper.webp", ImportSettings(cell_size=0.2, resolution=0.1))
    assert grid.size == (3, 2)
    assert grid.blocked.tolist() == [[True, False, False], [False, False, True]]


def test_a_floating_point_image_is_refused_as_such_not_as_damaged(tmp_path: Path) -> None:
    Image.fromarray(PAPER.astype(np.float32)).save(tmp_path / "float.tif")
    with pytest.raises(MapError) as caught:
        load_map(tmp_path / "float.tif", ImportSettings(cell_size=0.2, resolution=0.1))
    assert str(caught.value) == (
        f"{tmp_path / 'float.tif'}: found a floating-point image,"
        " expected an image of 8-, 16- or 32-bit integer samples"
    )


def test_a_refused_import_is_its_error_alone_without_the_saver_unknown_warning(
    tmp_path: Path,
) -> None:
    grey = PAPER.copy()
    grey[1, 1] = SAVER_UNKNOWN  # with the saver's free_thresh 0.25, a warning on a good import
    write_pgm(tmp_path / "paper.pgm", grey)
    path = write_map_yaml(tmp_path, "paper.pgm")
    seen, warn = collect()
    load_map(path, ImportSettings(cell_size=0.2), warn)  # type: ignore[arg-type]
    assert len(seen) == 1 and "grey 205" in seen[0]
    seen.clear()
    with pytest.raises(MapError, match=r"found no 0\.2 m cell where a robot of radius 5 m fits"):
        load_map(path, ImportSettings(cell_size=0.2, robot_radius=5), warn)  # type: ignore[arg-type]
    assert seen == []


def test_a_resolution_given_with_a_yaml_is_said_to_be_ignored(tmp_path: Path) -> None:
    write_pgm(tmp_path / "paper.pgm", PAPER)
    path = write_map_yaml(tmp_path, "paper.pgm")  # 0.1 m a pixel
    seen, warn = collect()
    grid = load_map(path, ImportSettings(cell_size=0.2, resolution=0.05), warn)  # type: ignore[arg-type]
    assert grid.size == (3, 2)  # the YAML's 0.1 m pixels
    assert seen == [
        f"{path}: --resolution 0.05 is for an image without a map YAML;"
        " the YAML's resolution, 0.1 m a pixel, applies"
    ]
    seen.clear()
    load_map(path, ImportSettings(cell_size=0.2, resolution=0.1), warn)  # type: ignore[arg-type]
    assert seen == []  # the same value: nothing to say
