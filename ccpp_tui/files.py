"""Writing files safely: a save or an export never leaves a half-written file behind."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from ccpp_tui.errors import InputError


def write_atomic(target: Path, data: bytes) -> None:
    """Replace ``target`` with ``data`` so that readers see the old or the new file, never half."""
    folder = target.parent if str(target.parent) else Path(".")
    fd, temp_name = tempfile.mkstemp(dir=folder, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        try:
            os.chmod(temp_name, target.stat().st_mode & 0o7777)
        except FileNotFoundError:
            os.chmod(temp_name, 0o644)
        os.replace(temp_name, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temp_name)
        raise


@contextlib.contextmanager
def writing(
    target: str | os.PathLike[str], expected: str = "a file that can be written"
) -> Iterator[None]:
    """Turn an ``OSError`` while writing ``target`` into an :class:`InputError` naming it."""
    try:
        yield
    except OSError as error:
        raise InputError(str(target), _what_failed(error), expected) from None


def _what_failed(error: OSError) -> str:
    if isinstance(error, IsADirectoryError):
        return "a directory"
    if isinstance(error, NotADirectoryError):
        return "a file where a folder should be"
    if isinstance(error, FileNotFoundError):
        return "no such folder"
    if isinstance(error, PermissionError):
        return "no permission to write there"
    return (error.strerror or str(error)).lower()


def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    """True when ``a`` and ``b`` name one file (or one path not yet made), links included."""
    first, second = Path(a), Path(b)
    try:
        return first.resolve() == second.resolve() or (
            first.exists() and second.exists() and first.samefile(second)
        )
    except OSError:
        return False
