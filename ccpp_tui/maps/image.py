"""An image file as 8-bit grey and alpha, as Nav2's ``map_io.cpp`` (GraphicsMagick) reads it.

The grey rules are listed in :mod:`ccpp_tui.maps.occupancy`; Pillow is imported on first use,
so text maps never load it.
"""

from __future__ import annotations

import io
import os
import re
import stat
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, BinaryIO, NamedTuple

import numpy as np

from ccpp_tui.errors import MapError
from ccpp_tui.files import special_kind

#: The largest image read, in pixels (16384 x 16384): beyond it the pixel
#: arrays alone would take gigabytes.
MAX_IMAGE_PIXELS = 1 << 28


#: The most bytes an image may take decoded, as Pillow holds it: 1 a pixel for
#: 8-bit grey or a palette, 2 for 16-bit grey, 4 for colour, grey with alpha and
#: 32-bit grey.  That is 16384 x 16384 pixels of 8-bit grey, 8192 x 8192 in
#: colour; a small PNG of zeros may ask for gigabytes, and is refused by its
#: header alone.  Turning it to grey then goes a block of rows at a time.
MAX_DECODED_BYTES = 1 << 28

#: The largest image file read from a pipe, which is held in memory to be read:
#: a PGM of the largest decoded image, with room for its header.
MAX_IMAGE_FILE_BYTES = MAX_DECODED_BYTES + (1 << 20)

#: Pixels turned to grey at a time, which bounds that step's temporary arrays to a few MB.
_CONVERT_PIXELS = 1 << 18


#: First bytes of the image formats recognised by content.
_IMAGE_MAGIC = (
    b"\x89PNG\r\n\x1a\n",
    b"BM",
    b"GIF87a",
    b"GIF89a",
    b"\xff\xd8\xff",
    b"II*\x00",
    b"MM\x00*",
)


_NETPBM = re.compile(rb"P[1-7]\s")


#: A RIFF container holding a WebP image.
_WEBP = re.compile(rb"RIFF.{4}WEBP", re.DOTALL)


_IMAGE_EXPECTED = "a PNG, PGM or BMP image"


def looks_like_image(head: bytes) -> bool:
    """True when ``head`` (a file's first bytes) starts like an image file."""
    return (
        head.startswith(_IMAGE_MAGIC)
        or _NETPBM.match(head) is not None
        or _WEBP.match(head) is not None
    )


@contextmanager
def _pixel_limit() -> Iterator[None]:
    """Let Pillow open images past its decompression-bomb guard; the size is checked here."""
    from PIL import Image

    saved = Image.MAX_IMAGE_PIXELS
    Image.MAX_IMAGE_PIXELS = None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            yield
    finally:
        Image.MAX_IMAGE_PIXELS = saved


class GreyImage(NamedTuple):
    """An image as the import sees it: 8-bit grey and alpha (``None`` if none), row 0 on top."""

    grey: np.ndarray
    alpha: np.ndarray | None
    #: What the user should hear about how the image reads (said once the map is read).
    notes: tuple[str, ...] = ()


def image_stream(handle: BinaryIO, head: bytes, source: str) -> BinaryIO:
    """The image in ``handle``, whose first bytes ``head`` were read, to be read from the start.

    A regular file is read where it is.  A pipe or a FIFO cannot be read
    twice (``plan <(cat map.pgm)``), so what it holds is read now, once, up
    to :data:`MAX_IMAGE_FILE_BYTES`.
    """
    if stat.S_ISREG(os.fstat(handle.fileno()).st_mode):
        handle.seek(0)
        return handle
    data = head + handle.read(MAX_IMAGE_FILE_BYTES + 1 - len(head))
    if len(data) > MAX_IMAGE_FILE_BYTES:
        raise MapError(
            source,
            f"an image of more than {MAX_IMAGE_FILE_BYTES:,} bytes through a pipe",
            "a smaller image, or the file itself",
        )
    return io.BytesIO(data)


def read_grey(path: Path, named_by: str | None = None, opened: BinaryIO | None = None) -> GreyImage:
    """The image's 8-bit grey values and its alpha, as :class:`GreyImage`.

    ``opened`` is the image already open (:func:`image_stream`); without it
    ``path`` is opened, and must be a regular file: a FIFO would block.
    Raises :class:`MapError` for a missing file, one that is not an image,
    or one larger than :data:`MAX_IMAGE_PIXELS` or :data:`MAX_DECODED_BYTES`.
    """
    from PIL import Image, UnidentifiedImageError

    source = str(path)
    wanted = f"the image {named_by} names" if named_by else "an image file"
    if opened is None:
        _check_image_file(path, wanted)
    with _pixel_limit():
        try:
            image = Image.open(path if opened is None else opened)
        except FileNotFoundError:
            raise MapError(source, "no such file", wanted) from None
        except UnidentifiedImageError:
            raise MapError(source, "a file that is not an image", _IMAGE_EXPECTED) from None
        except OSError as error:
            found = (error.strerror or str(error)).lower()
            raise MapError(source, found, "a readable PNG, PGM or BMP image") from None
        except (ValueError, SyntaxError) as error:
            # Pillow's PGM reader raises ValueError for a header cut short or not numbers.
            raise MapError(
                source, f"a damaged image ({error})", "a readable PNG, PGM or BMP image"
            ) from None
        with image:
            width, height = image.size
            if width * height > MAX_IMAGE_PIXELS:
                raise MapError(
                    source,
                    f"an image of {width}x{height} pixels",
                    f"at most {MAX_IMAGE_PIXELS:,} pixels",
                )
            if image.mode == "F":
                # Not damaged: readable, but samples map_io.cpp has no grey rule for.
                raise MapError(
                    source,
                    "a floating-point image",
                    "an image of 8-, 16- or 32-bit integer samples",
                )
            decoded = width * height * _bytes_per_pixel(image.mode)
            if decoded > MAX_DECODED_BYTES:
                raise MapError(
                    source,
                    f"a {width}x{height} image of {decoded:,} bytes decoded ({image.mode})",
                    f"at most {MAX_DECODED_BYTES:,} bytes decoded"
                    " (16384x16384 pixels of 8-bit grey, 8192x8192 in colour)",
                )
            try:
                read = _grey_and_alpha(image)
            except (OSError, ValueError, SyntaxError) as error:
                raise MapError(
                    source, f"a damaged image ({error})", "a readable PNG, PGM or BMP image"
                ) from None
            if getattr(image, "is_animated", False):
                frames = f"an animated {image.format} of {getattr(image, 'n_frames', 2)} frames"
                return read._replace(notes=(f"{frames}: only the first is read", *read.notes))
            return read


def _check_image_file(path: Path, wanted: str) -> None:
    """Refuse, as :class:`MapError`, an image path that is not a regular file."""
    source = str(path)
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        raise MapError(source, "no such file", wanted) from None
    except OSError as error:  # a name too long, a loop of links, no permission
        raise MapError(source, (error.strerror or str(error)).lower(), wanted) from None
    if stat.S_ISDIR(mode):
        raise MapError(source, "a directory", wanted)
    if not stat.S_ISREG(mode):
        raise MapError(source, special_kind(mode), "a regular image file")


def _bytes_per_pixel(mode: str) -> int:
    """Bytes a pixel takes in Pillow's memory: 8-bit grey and palettes 1, 16-bit grey 2, else 4."""
    if mode in ("1", "L", "P"):
        return 1
    return 2 if mode.startswith("I;16") else 4


def _row_blocks(image: Any) -> Iterator[tuple[slice, Any]]:
    """The image a block of about :data:`_CONVERT_PIXELS` pixels at a time: (rows, block)."""
    width, height = image.size
    rows = max(1, _CONVERT_PIXELS // max(1, width))
    for top in range(0, height, rows):
        bottom = min(height, top + rows)
        yield slice(top, bottom), image.crop((0, top, width, bottom))


#: Pillow's modes of grey samples wider than 8 bits.
_WIDE_MODES = ("I", "I;16", "I;16B", "I;16L", "I;16N")


#: Formats Pillow opens in a wide mode only from 16-bit samples: a PNG holds at most 16 bits
#: a sample, and Pillow scales a PGM of any maxval above 255 to 0..65535.
_SIXTEEN_BIT_FORMATS = ("PNG", "PPM")


_TIFF_BITS_PER_SAMPLE = 258


_TIFF_SAMPLE_FORMAT = 339


_TIFF_SIGNED = 2


def sample_depth(image: Any) -> tuple[int, bool]:
    """``(bits, signed)`` of a wide grey image's samples (a mode in :data:`_WIDE_MODES`).

    A TIFF says both in its BitsPerSample and SampleFormat tags; a PNG or PGM
    in these modes is 16-bit, as is any ``I;16`` image.  Any other format in
    mode ``I`` is taken at the mode's own range, signed 32-bit: the file's
    depth is not read (docs/occupancy.md says so).
    """
    if image.format == "TIFF":
        tags = image.tag_v2
        bits = _first(tags.get(_TIFF_BITS_PER_SAMPLE, 32))
        signed = _first(tags.get(_TIFF_SAMPLE_FORMAT, 1)) == _TIFF_SIGNED
        if 1 < bits <= (16 if image.mode.startswith("I;16") else 32):
            return bits, signed
    if image.mode != "I" or image.format in _SIXTEEN_BIT_FORMATS:
        return 16, False
    return 32, True


def _first(value: Any) -> int:
    """A TIFF tag's value: Pillow gives a tuple (one item a sample) or a number."""
    return int(value[0] if isinstance(value, tuple) else value)


def _wide_grey(image: Any) -> GreyImage:
    """8-bit grey from samples of more than 8 bits, each scaled by its file's own bit depth.

    GraphicsMagick normalises a sample by the largest value of the file's
    depth (``2**bits - 1``; a signed one's positive range, below 0 black),
    and map_io.cpp takes the 8-bit grey of that: ``round(v * 255 / full)``.
    """
    bits, signed = sample_depth(image)
    full = (1 << (bits - 1)) - 1 if signed else (1 << bits) - 1
    width, height = image.size
    grey = np.empty((height, width), dtype=np.uint8)
    top = 0
    for rows, block in _row_blocks(image):
        samples = np.asarray(block)
        if not signed and samples.dtype == np.int32:
            samples = samples.view(np.uint32)  # mode "I" is signed: an unsigned TIFF's top bit
        wide = samples.astype(np.int64).clip(0, full)
        grey[rows] = (wide * 510 + full) // (2 * full)
        top = max(top, int(wide.max()) if wide.size else 0)
    notes: tuple[str, ...] = ()
    if top <= 255:
        notes = (
            f"a {bits}-bit image whose samples are all at most {top} of {full:,}, so it reads"
            " black as in Nav2; were they 8-bit grey values? Save them as an 8-bit image",
        )
    return GreyImage(grey, None, notes)


def _grey_and_alpha(image: Any) -> GreyImage:
    """The grey and alpha of any image, made a block of rows at a time (bounded temporaries)."""
    mode = image.mode
    if mode in _WIDE_MODES:
        return _wide_grey(image)
    has_alpha = mode in ("LA", "La", "PA", "RGBA", "RGBa") or "transparency" in image.info
    width, height = image.size
    grey = np.empty((height, width), dtype=np.uint8)
    alpha = np.empty((height, width), dtype=np.uint8) if has_alpha else None
    plain_grey = mode in ("1", "L", "LA", "La") or (mode == "P" and _grey_palette(image))
    for rows, block in _row_blocks(image):
        if plain_grey:
            pixels = np.asarray(block.convert("LA" if has_alpha else "L"))
            grey[rows] = pixels[..., 0] if has_alpha else pixels
        else:
            pixels = np.asarray(block.convert("RGBA" if has_alpha else "RGB"))
            grey[rows] = _luma(pixels[..., :3])
        if alpha is not None:
            alpha[rows] = pixels[..., -1]
    return GreyImage(grey, alpha)


def _grey_palette(image: Any) -> bool:
    palette = image.getpalette() or []
    channels = np.asarray(palette, dtype=np.int64).reshape(-1, 3)
    return bool((channels == channels[:, :1]).all())


def _luma(rgb: np.ndarray) -> np.ndarray:
    """GraphicsMagick's RGB to GRAY: Rec. 601 luma of the 16-bit samples, rounded, to 8 bits."""
    wide = rgb.astype(np.float64) * 257.0
    grey16 = np.floor(0.299 * wide[..., 0] + 0.587 * wide[..., 1] + 0.114 * wide[..., 2] + 0.5)
    return ((grey16.astype(np.int64) + 128) // 257).clip(0, 255).astype(np.uint8)
