"""Images of more than 8 bits a sample: each scaled by its own bit depth, as map_io.cpp reads it.

Nav2 reads the image through GraphicsMagick, which normalises every sample by
the largest value of the file's own depth before the 8-bit grey is taken.
The files here are written by Pillow and numpy as a user's script would.
"""

from __future__ import annotations

import struct
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image

from ccpp_tui.maps.image import read_grey
from ccpp_tui.maps.load import load_map
from ccpp_tui.maps.occupancy import ImportSettings
from tests.maps.helpers import write_map_yaml, write_pgm

#: The 8-bit greys the map saver writes: free, unknown, occupied.
SAVER_GREYS = np.array([254, 205, 0])
#: Grey values on the way from black to white, and each as 8-bit occupancy reads it.
GREYS = np.array([[0, 1, 64, 127, 128, 205, 254, 255]])

SIGNED_32_MAX = 2**31 - 1
UNSIGNED_32_MAX = 2**32 - 1


def widen(grey: np.ndarray, full: int) -> np.ndarray:
    """8-bit ``grey`` as samples of a depth whose white is ``full`` (exact: a round trip)."""
    return (grey.astype(np.int64) * full + 127) // 255


def write_signed_32_tiff(path: Path, samples: np.ndarray) -> Path:
    """A 32-bit TIFF as Pillow writes one from int32 data: SampleFormat 2 (signed)."""
    Image.fromarray(samples.astype(np.int32)).save(path)
    return path


def write_unsigned_32_tiff(path: Path, samples: np.ndarray) -> Path:
    """A 32-bit unsigned TIFF (SampleFormat 1), as libtiff, GDAL or GraphicsMagick write one.

    Pillow writes 32-bit samples only as signed, so its file's one SampleFormat
    entry is set to 1 (unsigned) and the samples are the uint32 bits.
    """
    write_signed_32_tiff(path, samples.astype(np.uint32).view(np.int32))
    data = bytearray(path.read_bytes())
    assert data[:4] == b"II*\x00"
    (ifd,) = struct.unpack_from("<I", data, 4)
    (entries,) = struct.unpack_from("<H", data, ifd)
    formats = 0
    for index in range(entries):
        entry = ifd + 2 + 12 * index
        tag, kind, count = struct.unpack_from("<HHI", data, entry)
        if tag == 339:  # SampleFormat: one SHORT, held in the entry itself
            assert (kind, count) == (3, 1)
            struct.pack_into("<H", data, entry + 8, 1)
            formats += 1
    assert formats == 1
    path.write_bytes(bytes(data))
    return path


#: Each supported depth: a file name and how to write 8-bit greys at that depth.
DEPTHS = {
    "8.pgm": lambda path, grey: write_pgm(path, grey),
    "8.png": lambda path, grey: Image.fromarray(grey.astype(np.uint8)).save(path),
    "16.png": lambda path, grey: Image.fromarray(widen(grey, 65535).astype(np.uint16)).save(path),
    "16.pgm": lambda path, grey: Image.fromarray(widen(grey, 65535).astype(np.uint16)).save(path),
    "16.tif": lambda path, grey: Image.fromarray(widen(grey, 65535).astype(np.uint16)).save(path),
    "signed32.tif": lambda path, grey: write_signed_32_tiff(path, widen(grey, SIGNED_32_MAX)),
    "unsigned32.tif": lambda path, grey: write_unsigned_32_tiff(path, widen(grey, UNSIGNED_32_MAX)),
}


def test_pillow_opens_each_wide_image_in_the_mode_the_reader_expects(tmp_path: Path) -> None:
    """What each file comes in as: the facts the bit-depth rule stands on."""
    samples = np.array([[0, 1000, 65535]], dtype=np.uint16)
    Image.fromarray(samples).save(tmp_path / "wide.png")
    Image.fromarray(samples).save(tmp_path / "wide.pgm")
    write_signed_32_tiff(tmp_path / "signed.tif", np.array([[0, 70000, SIGNED_32_MAX]]))
    write_unsigned_32_tiff(tmp_path / "unsigned.tif", np.array([[0, 70000, UNSIGNED_32_MAX]]))
    with Image.open(tmp_path / "wide.png") as png:
        # Older Pillow releases open a 16-bit grey PNG as "I", newer ones as "I;16";
        # neither says the depth in image.info: a PNG in these modes is always 16-bit.
        assert png.format == "PNG" and png.mode in ("I", "I;16", "I;16B")
        assert "bits" not in png.info
    with Image.open(tmp_path / "wide.pgm") as pgm:
        # Pillow scales any PGM maxval above 255 to 0..65535 in mode "I".
        assert pgm.format == "PPM" and pgm.mode == "I"
        assert np.asarray(pgm).tolist() == [[0, 1000, 65535]]
    with Image.open(tmp_path / "signed.tif") as tiff:
        assert tiff.mode == "I" and tiff.tag_v2[258] == (32,) and tiff.tag_v2[339] == (2,)
    with Image.open(tmp_path / "unsigned.tif") as tiff:
        # Mode "I" is signed: white (2**32 - 1) comes in as -1, the bits of the uint32.
        assert tiff.mode == "I" and tiff.tag_v2[339] == (1,)
        assert np.asarray(tiff).tolist() == [[0, 70000, -1]]


@pytest.mark.parametrize("name", ["16.png", "16.pgm", "16.tif", "signed32.tif", "unsigned32.tif"])
def test_each_depth_is_scaled_by_its_own_largest_value(tmp_path: Path, name: str) -> None:
    DEPTHS[name](tmp_path / name, GREYS)
    image = read_grey(tmp_path / name)
    assert image[0].tolist() == GREYS.tolist() and image[1] is None
    assert image.notes == ()


def test_a_pgm_of_any_maxval_is_scaled_by_it(tmp_path: Path) -> None:
    (tmp_path / "1000.pgm").write_bytes(
        b"P5 4 1 1000\n" + np.array([0, 500, 804, 1000], dtype=">u2").tobytes()
    )
    assert read_grey(tmp_path / "1000.pgm")[0].tolist() == [[0, 128, 205, 255]]


def test_a_wide_image_of_8_bit_values_reads_dark_as_in_nav2_and_says_why(tmp_path: Path) -> None:
    grey8 = np.array([[254, 254, 205, 0]])
    write_signed_32_tiff(tmp_path / "small.tif", grey8)
    image = read_grey(tmp_path / "small.tif")
    assert image[0].tolist() == [[0, 0, 0, 0]]  # 254 of 2**31 - 1 is black
    (note,) = image.notes
    assert note == (
        "a 32-bit image whose samples are all at most 254 of 2,147,483,647, so it reads"
        " black as in Nav2; were they 8-bit grey values? Save them as an 8-bit image"
    )
    yaml_path = write_map_yaml(tmp_path, "small.tif", negate=1)  # black is free here
    seen: list[str] = []
    load_map(yaml_path, ImportSettings(cell_size=0.1), seen.append)
    assert seen == [f"{yaml_path}: {note}"]
    # A full-range 16-bit image says nothing.
    Image.fromarray(widen(grey8, 65535).astype(np.uint16)).save(tmp_path / "full.png")
    assert read_grey(tmp_path / "full.png").notes == ()


@pytest.mark.filterwarnings("ignore:IM image format is deprecated:DeprecationWarning")
def test_a_32_bit_image_of_a_format_without_a_depth_is_read_as_signed_32_bit(
    tmp_path: Path,
) -> None:
    """Pillow's IM format says nothing the reader looks at: mode "I" is taken at its own range."""
    Image.fromarray(widen(GREYS, SIGNED_32_MAX).astype(np.int32)).save(tmp_path / "map.im")
    assert read_grey(tmp_path / "map.im")[0].tolist() == GREYS.tolist()


# -- every depth gives the same cells -------------------------------------------


@st.composite
def occupancy_arrays(draw: st.DrawFn) -> np.ndarray:
    """A random map of the saver's greys (free, unknown, occupied) with one free pixel at least."""
    height, width = draw(st.integers(1, 12)), draw(st.integers(1, 12))
    seed = draw(st.integers(0, 2**32 - 1))
    classes = np.random.default_rng(seed).integers(0, 3, size=(height, width))
    classes.flat[draw(st.integers(0, height * width - 1))] = 0
    return SAVER_GREYS[classes]


@given(occupancy_arrays())
def test_a_random_map_saved_at_each_depth_loads_to_the_same_cells(grey: np.ndarray) -> None:
    settings = ImportSettings(cell_size=0.1, resolution=0.1)  # a cell a pixel
    expected = (grey != SAVER_GREYS[0])[::-1]  # row 0 at the bottom
    with tempfile.TemporaryDirectory() as folder:
        for name, write in DEPTHS.items():
            path = Path(folder) / name
            write(path, grey)
            grid = load_map(path, settings, warn=lambda _: None)  # 205's warning
            assert grid.blocked.tolist() == expected.tolist(), name
