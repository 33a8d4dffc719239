"""Occupancy maps built to break the import: YAML bombs and depths, huge files, image bombs,
special files, pipes, origins at the edge of the doubles (issue 23)."""

from __future__ import annotations

import json
import struct
import tracemalloc
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image

from ccpp_tui.errors import MapError
from ccpp_tui.maps.image import MAX_DECODED_BYTES, _luma, read_grey
from ccpp_tui.maps.load import load_map
from ccpp_tui.maps.occupancy import MAX_FRAME_METRES, SAVER_UNKNOWN_GREY, ImportSettings
from ccpp_tui.maps.ros_yaml import MAX_MAP_YAML_BYTES, MAX_YAML_DEPTH, MAX_YAML_VALUES
from tests.helpers import one_line_exit_2, run_capped
from tests.maps.helpers import write_map_yaml, write_pgm, write_room

#: The keys of a map YAML a bomb may sit in, with the value each has in a good file.
GOOD_VALUES = {
    "image": "room.pgm",
    "resolution": "0.1",
    "origin": "[0.0, 0.0, 0.0]",
    "occupied_thresh": "0.65",
    "free_thresh": "0.25",
}


def yaml_with(folder: Path, key: str, value: str, before: str = "") -> Path:
    """``room.yaml`` with ``key``'s value replaced by ``value``, and ``before`` above the keys."""
    write_room(folder)
    fields = {**GOOD_VALUES, key: value}
    path = folder / "hostile.yaml"
    path.write_text(before + "".join(f"{k}: {v}\n" for k, v in fields.items()))
    return path


def laughs(levels: int = 9) -> str:
    """The "billion laughs": nine lists of nine aliases of the level below, 9**9 values."""
    lines = ['l0: &l0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for level in range(1, levels):
        lines.append(f"l{level}: &l{level} [" + ", ".join([f"*l{level - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


# -- YAML aliases, depth and size (items 8, 9, 10) -------------------------------


@pytest.mark.parametrize("key", ["origin", "resolution", "image"])
def test_an_alias_bomb_is_one_short_line_and_exit_2_in_bounded_time(
    tmp_path: Path, key: str
) -> None:
    path = yaml_with(tmp_path, key, "*l8", before=laughs())
    assert path.stat().st_size < 1500
    result = run_capped(["plan", str(path)], timeout=60)
    stderr = one_line_exit_2(result)
    assert f"found more than {MAX_YAML_VALUES:,} values" in stderr
    assert len(stderr) < 300


def test_an_alias_bomb_in_a_key_nobody_reads_is_refused_too(tmp_path: Path) -> None:
    path = yaml_with(tmp_path, "origin", "[0.0, 0.0, 0.0]", before=laughs())
    with pytest.raises(MapError, match=r"values \(aliases counted as what they name\)"):
        load_map(path)


def test_a_recursive_alias_is_refused_where_it_is(tmp_path: Path) -> None:
    path = yaml_with(tmp_path, "origin", "&loop [0.0, 0.0, *loop]")
    with pytest.raises(MapError) as caught:
        load_map(path)
    assert "found an alias *loop inside the value it names" in str(caught.value)
    assert caught.value.line == 3


def test_a_merge_of_aliases_is_still_read(tmp_path: Path) -> None:
    """The limit counts what aliases stand for; a real file's few of them are fine."""
    write_room(tmp_path)
    path = tmp_path / "merged.yaml"
    path.write_text(
        "saver: &saver {occupied_thresh: 0.65, free_thresh: 0.25}\n"
        "zero: &zero 0.0\n"
        "<<: *saver\nimage: room.pgm\nresolution: 0.1\norigin: [*zero, *zero, *zero]\n"
    )
    assert load_map(path).size == (8, 8)


def test_a_value_nested_500_deep_is_one_line_not_a_recursion_error(tmp_path: Path) -> None:
    path = yaml_with(tmp_path, "origin", "[" * 500 + "]" * 500)
    with pytest.raises(MapError) as caught:
        load_map(path)
    assert f"found values nested more than {MAX_YAML_DEPTH} deep" in str(caught.value)
    assert (caught.value.line, caught.value.column) == (3, 8 + MAX_YAML_DEPTH)
    one_line_exit_2(run_capped(["plan", str(path)], timeout=60))


def test_a_value_at_the_depth_limit_is_read_and_judged_by_its_value(tmp_path: Path) -> None:
    path = yaml_with(tmp_path, "origin", "[" * (MAX_YAML_DEPTH - 1) + "]" * (MAX_YAML_DEPTH - 1))
    with pytest.raises(MapError, match=r"found origin \[\[\[\[...\]\]\]\], expected \[x, y, yaw\]"):
        load_map(path)


def test_a_map_yaml_over_the_size_limit_is_refused_and_one_at_it_is_read(
    tmp_path: Path,
) -> None:
    path = yaml_with(tmp_path, "origin", "[0.0, 0.0, 0.0]")
    text = path.read_text()
    padding = MAX_MAP_YAML_BYTES - len(text) - 3
    path.write_text(f"# {'x' * padding}\n{text}")
    assert path.stat().st_size == MAX_MAP_YAML_BYTES
    assert load_map(path).size == (8, 8)
    path.write_text(f"# {'x' * (padding + 1)}\n{text}")
    with pytest.raises(MapError) as caught:
        load_map(path)
    assert str(caught.value) == (
        f"{path}: found a map YAML of more than {MAX_MAP_YAML_BYTES:,} bytes,"
        " expected a ROS map YAML (a real one is under 1 KB)"
    )


def test_a_400_kb_yaml_is_refused_at_once(tmp_path: Path) -> None:
    """400 KB of values took 70 s and 175 MB to parse; now it is refused before parsing."""
    values = ", ".join(["0.0"] * 80_000)
    path = yaml_with(tmp_path, "origin", f"[{values}]")
    assert path.stat().st_size > 400_000
    stderr = one_line_exit_2(run_capped(["plan", str(path)], timeout=30))
    assert "more than 16,384 bytes" in stderr


def test_many_values_in_a_small_file_are_refused_while_composing(tmp_path: Path) -> None:
    path = yaml_with(tmp_path, "origin", "[" + ",".join(["0"] * 5000) + "]")
    assert path.stat().st_size <= MAX_MAP_YAML_BYTES
    with pytest.raises(MapError, match=f"found more than {MAX_YAML_VALUES:,} values"):
        load_map(path)


# -- decompression bombs (item 11) ------------------------------------------------


def png_of_zeros(path: Path, size: int, colour_type: int, bit_depth: int) -> Path:
    """A ``size`` x ``size`` PNG of zero samples (2: RGB, 0: grey), deflated: under 4 MB."""
    channels = {0: 1, 2: 3}[colour_type]
    rows = (b"\0" * (1 + size * channels * bit_depth // 8)) * 256
    deflate = zlib.compressobj(1)
    data = b"".join(deflate.compress(rows) for _ in range(size // 256)) + deflate.flush()

    def chunk(kind: bytes, body: bytes) -> bytes:
        return (
            struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
        )

    header = struct.pack(">IIBBBBB", size, size, bit_depth, colour_type, 0, 0, 0)
    signature = b"\x89PNG\r\n\x1a\n"
    path.write_bytes(
        signature + chunk(b"IHDR", header) + chunk(b"IDAT", data) + chunk(b"IEND", b"")
    )
    return path


@pytest.mark.parametrize(
    ("colour_type", "bit_depth", "decoded"),
    [(2, 8, 1 << 30), (0, 16, 1 << 29)],
    ids=["rgb-6-gib", "grey16-2-gib"],
)
def test_a_png_bomb_inside_the_pixel_limit_is_one_line_by_its_decoded_size(
    tmp_path: Path, colour_type: int, bit_depth: int, decoded: int
) -> None:
    """16384 x 16384 is within the pixel limit, but decoded (and turned to grey with
    float64 temporaries) it once asked for 6 GiB in colour and 2 GiB in 16-bit grey."""
    path = png_of_zeros(tmp_path / "bomb.png", 16384, colour_type, bit_depth)
    assert path.stat().st_size < 4 << 20
    result = run_capped(["plan", str(path), "--resolution", "0.05"], timeout=120)
    stderr = one_line_exit_2(result)
    assert f"found a 16384x16384 image of {decoded:,} bytes decoded" in stderr
    assert f"expected at most {MAX_DECODED_BYTES:,} bytes decoded" in stderr


def grey_and_numpy_peak(path: Path) -> tuple[np.ndarray, int]:
    """``read_grey(path).grey``, and the most memory numpy (which tracemalloc sees) held."""
    tracemalloc.start()
    try:
        grey = read_grey(path).grey
        return grey, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_colour_turns_to_grey_a_block_at_a_time_in_bounded_memory(tmp_path: Path) -> None:
    """A 2048 x 2048 colour image (12 MB of samples) once took 150 MB of numpy temporaries."""
    rng = np.random.default_rng(23)
    rgb = rng.integers(0, 256, size=(2048, 2048, 3), dtype=np.uint8)
    Image.fromarray(rgb).save(tmp_path / "colour.png")
    grey, peak = grey_and_numpy_peak(tmp_path / "colour.png")
    assert np.array_equal(grey, _luma(rgb))
    assert peak < grey.nbytes + (16 << 20), f"{peak:,} bytes at the peak"


def test_a_16_bit_image_turns_to_grey_a_block_at_a_time_in_bounded_memory(tmp_path: Path) -> None:
    samples = np.random.default_rng(5).integers(0, 65536, size=(2048, 2048), dtype=np.uint16)
    Image.fromarray(samples).save(tmp_path / "wide.png")
    grey, peak = grey_and_numpy_peak(tmp_path / "wide.png")
    assert np.array_equal(grey, ((samples.astype(np.int64) * 510 + 65535) // (2 * 65535)))
    assert peak < grey.nbytes + (16 << 20), f"{peak:,} bytes at the peak"


# -- an origin at the edge of the doubles (item 15) --------------------------------


def strict_json(text: str) -> object:
    """JSON as a strict reader takes it: bare ``inf`` or ``NaN`` is an error."""

    def refuse(constant: str) -> object:
        raise ValueError(f"{constant} is not JSON")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize("origin", ["[1.7976931348623157e308, 0.0, 0.0]", "[0.0, -1e300, 0.5]"])
def test_an_origin_whose_cells_are_not_finite_is_one_line_and_writes_nothing(
    tmp_path: Path, origin: str
) -> None:
    path = yaml_with(tmp_path, "origin", origin)
    waypoints, geojson = tmp_path / "w.csv", tmp_path / "g.geojson"
    result = run_capped(
        ["plan", str(path), "--waypoints", str(waypoints), "--geojson", str(geojson)], timeout=60
    )
    stderr = one_line_exit_2(result)
    assert f"expected an origin whose cells lie within {MAX_FRAME_METRES:g} m of (0, 0)" in stderr
    assert not waypoints.exists() and not geojson.exists()


def test_an_origin_near_the_limit_gives_finite_exports(tmp_path: Path) -> None:
    path = yaml_with(tmp_path, "origin", f"[{-MAX_FRAME_METRES + 10:.1f}, 5e8, 0.3]")
    geojson = tmp_path / "g.geojson"
    result = run_capped(["plan", str(path), "--geojson", str(geojson), "--json"], timeout=60)
    assert result.returncode == 0, result.stderr[-2000:]
    strict_json(result.stdout)
    strict_json(geojson.read_text())


# -- animated images (the small ones) ----------------------------------------------


@pytest.mark.parametrize("suffix", [".png", ".gif"])
def test_an_animated_image_warns_that_only_its_first_frame_is_read(
    tmp_path: Path, suffix: str
) -> None:
    free = Image.fromarray(np.full((20, 20), 254, dtype=np.uint8))
    wall = Image.fromarray(np.zeros((20, 20), dtype=np.uint8))
    half = Image.fromarray(
        np.repeat(np.array([[0], [254]], dtype=np.uint8), 10, axis=0).repeat(20, axis=1)
    )
    path = tmp_path / f"anim{suffix}"
    free.save(path, save_all=True, append_images=[wall, half])
    seen: list[str] = []
    grid = load_map(path, ImportSettings(resolution=0.1), seen.append)
    assert not grid.blocked.all()  # the first frame, the free one
    assert seen == [f"{path}: an animated {suffix[1:].upper()} of 3 frames: only the first is read"]
    seen.clear()
    free.save(tmp_path / f"still{suffix}")
    load_map(tmp_path / f"still{suffix}", ImportSettings(resolution=0.1), seen.append)
    assert seen == []


# -- the "no cell fits" hint (the small ones) -------------------------------------


def test_the_no_cell_fits_hint_offers_unknown_free_only_when_it_was_not_given(
    tmp_path: Path,
) -> None:
    grey = np.full((20, 20), SAVER_UNKNOWN_GREY, dtype=np.uint8)
    grey[::3, :] = 0  # walls every third row: no 0.25 m cell is clear, known or not
    write_pgm(tmp_path / "room.pgm", grey)
    path = write_map_yaml(tmp_path, "room.pgm", "room.yaml")
    hints = []
    for unknown_free in (False, True):
        with pytest.raises(MapError) as caught:
            load_map(path, ImportSettings(unknown_free=unknown_free))
        hints.append(caught.value.expected)
    assert hints == [
        "free space: a smaller --robot-radius or --cell-size, or --unknown free",
        "free space: a smaller --robot-radius or --cell-size",
    ]


# -- any YAML: a grid or one MapError -------------------------------------------

#: Pieces of YAML that anchors, aliases, merges, flows and nesting are made of.
_YAML_PIECES = [
    "&a ", "&b ", "*a", "*b", "[", "]", "{", "}", ", ", ": ", "- ", "<<: ", "\n", "  ",
    "image", "origin", "resolution", "0.1", "1e308", "-0", "room.pgm", "'x'", "!!str ", "? ",
]  # fmt: skip


@given(pieces=st.lists(st.sampled_from(_YAML_PIECES), max_size=80))
def test_any_yaml_of_aliases_and_nesting_is_a_grid_or_one_map_error(
    tmp_path_factory: pytest.TempPathFactory, pieces: list[str]
) -> None:
    folder = tmp_path_factory.mktemp("any-yaml")
    path = yaml_with(folder, "origin", "[0.0, 0.0, 0.0]")
    path.write_text(path.read_text() + "extra: " + "".join(pieces) + "\n")
    try:
        load_map(path)
    except MapError as error:
        assert "\n" not in str(error) and len(str(error)) < 600
