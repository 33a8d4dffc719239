"""Writing files safely: a save or an export never leaves a half-written file behind.

:func:`write_atomic` is the one way the project writes a file the user names:

* a regular file (or a new one) is replaced atomically: the data goes to a
  temporary file beside it (unnamed until complete where the system has
  ``O_TMPFILE``, then ``.NAME.XXXXXXXX.tmp``), is synced, renamed over the
  file, and the folder is synced, so readers (and a crash) see the old file
  or the new one, never half;
* a symbolic link is written *through*: the file it points to is replaced as
  above and the link stays a link;
* a new file gets the permissions the umask allows (as ``>`` in a shell
  would); a replaced file keeps its permissions and, where the process may,
  its owner and group;
* a character device (a terminal, ``/dev/null``), standard output (``-``,
  ``/dev/stdout``) and a pipe the shell hands over (``/dev/fd/N`` of
  ``>(gzip > f.gz)``) are written directly, as a stream, since there is
  nothing to replace;
* any other special file (a FIFO, a socket, a block device) is refused.

A temporary file is removed on every error path; one left behind by a
process that was killed is removed by the next save of the same file.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import re
import secrets
import stat
import sys
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import BinaryIO

from ccpp_tui.errors import InputError, quoted

#: Names that mean standard output.
STDOUT_NAMES = frozenset({"-", "/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"})
#: A file descriptor the process was given, by name (bash's process substitution).
_GIVEN_FD = re.compile(r"/(?:dev|proc/self)/fd/[0-9]+")
#: Bytes per write to a stream, so a reader (``| head``) sees data as it comes.
STREAM_CHUNK = 64 * 1024

FileData = bytes | Iterable[bytes]


def write_atomic(target: str | os.PathLike[str], data: FileData) -> None:
    """Write ``data`` (bytes, or chunks of bytes) to ``target`` as the module docstring says.

    Raises :class:`OSError` when the write fails (the old file is then left
    exactly as it was) and :class:`InputError` for a target that is not a
    file that can be written (an empty name, a name ending in ``/``, a FIFO).
    """
    name = os.fspath(target)
    check_output(name)
    if name in STDOUT_NAMES:
        sys.stdout.flush()
        _stream(sys.stdout.buffer, data)
        return
    if is_given_pipe(name):
        with open(name, "wb") as pipe:
            _stream(pipe, data)
        return
    path = Path(os.path.realpath(name))  # through symlinks, to the file they name
    try:
        old: os.stat_result | None = path.stat()
    except FileNotFoundError:
        old = None
    if old is not None and stat.S_ISCHR(old.st_mode):
        with open(path, "wb") as device:
            _stream(device, data)
        return
    _replace(path, data, old)


def check_output(target: str, option: str | None = None) -> None:
    """Raise :class:`InputError` unless ``target`` names something :func:`write_atomic` writes.

    ``option`` (``--csv``) names the source in the error; by default the path does.
    """
    source = option or target
    if target in STDOUT_NAMES or is_given_pipe(target):
        return
    if not target:
        raise InputError(source, "an empty file name", "a file name, or - for standard output")
    if target.endswith(os.sep) or target.endswith(f"{os.sep}."):
        raise InputError(
            source,
            f"{quoted(target)}, a folder name",
            "a file name (a path that does not end in /)",
        )
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        return  # a new file (or a dangling link, whose target is created)
    except OSError as error:
        raise InputError(source, what_failed(error), "a file that can be written") from None
    if stat.S_ISDIR(mode):
        raise InputError(source, f"{quoted(target)}, a directory", "a file name")
    if not (stat.S_ISREG(mode) or stat.S_ISCHR(mode)):
        raise InputError(source, f"{quoted(target)}, {special_kind(mode)}", "a regular file")


def check_writable(target: str, option: str | None = None) -> None:
    """Raise :class:`InputError` unless a file can be made beside ``target`` (after links).

    What :func:`check_output` cannot see from the name: a read-only file
    system, a folder without write permission or one that does not exist.
    Tried for real, with the temporary file a write would make (unnamed where
    the system allows, else removed at once), so a long job learns it before
    it starts.  Standard output, given pipes and character devices pass.
    """
    if target in STDOUT_NAMES or is_given_pipe(target):
        return
    path = Path(os.path.realpath(target))
    try:
        if stat.S_ISCHR(path.stat().st_mode):
            return
    except OSError:
        pass  # a new file: its folder is what matters
    try:
        fd, temp = _create_temp(path)
    except OSError as error:
        found = what_failed(error)
        if error.errno == errno.EROFS:
            found = "a read-only file system"
        expected = "a file that can be written" + (f" for {option}" if option else "")
        raise InputError(target, found, expected) from None
    os.close(fd)
    if temp is not None:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temp)


def is_given_pipe(name: str) -> bool:
    """Whether ``name`` is ``/dev/fd/N`` of a pipe this process holds: ``--csv >(gzip > f.gz)``.

    Such a pipe has its reader already, so writing it is a stream like
    standard output; a named FIFO, which may have no reader, is refused.
    """
    if _GIVEN_FD.fullmatch(name) is None:
        return False
    try:
        return os.readlink(name).startswith("pipe:")
    except OSError:
        return False


def special_kind(mode: int) -> str:
    """What a file that is not a regular file is, for a message: ``"a FIFO (named pipe)"``."""
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISDIR(mode):
        return "a directory"
    return "a special file"


def mode_of(path: str | os.PathLike[str], expected: str) -> int | None:
    """``path``'s ``st_mode`` (after links), or ``None`` when nothing is there.

    Any other failure to look (a name over 255 bytes, a loop of links, no
    permission on a folder on the way) is an :class:`InputError` naming
    ``path``: ``Path.exists()`` and ``is_dir()`` raise those as ``OSError``.
    """
    try:
        return os.stat(path).st_mode
    except (FileNotFoundError, NotADirectoryError):
        return None
    except OSError as error:
        raise InputError(str(path), what_failed(error), expected) from None


def check_regular_file(path: str | os.PathLike[str], expected: str) -> None:
    """Raise :class:`InputError` when ``path`` exists and is not a regular file (after links).

    Reading a FIFO would block until something writes to it, and a device may
    never end, so files the project reads whole are checked with this first.
    """
    try:
        mode = os.stat(path).st_mode
    except (FileNotFoundError, NotADirectoryError):
        return  # nothing there yet: writing it says what is wrong with its folder
    except OSError as error:
        raise InputError(str(path), what_failed(error), expected) from None
    if not stat.S_ISREG(mode):
        raise InputError(str(path), special_kind(mode), expected)


def _chunks(data: FileData) -> Iterator[bytes]:
    if isinstance(data, bytes | bytearray | memoryview):
        view = memoryview(data)
        for start in range(0, len(view), STREAM_CHUNK):
            yield bytes(view[start : start + STREAM_CHUNK])
    else:
        yield from data


def _stream(handle: BinaryIO, data: FileData) -> None:
    for chunk in _chunks(data):
        handle.write(chunk)
        handle.flush()


def _replace(path: Path, data: FileData, old: os.stat_result | None) -> None:
    folder = path.parent
    _sweep_stale_temps(path)
    fd, temp = _create_temp(path)
    try:
        # Held while the temp exists, so a later save can tell a live temp from a stale one.
        with contextlib.suppress(OSError):  # a file system without locks: no sweeping
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with os.fdopen(fd, "wb", closefd=False) as handle:
            for chunk in _chunks(data):
                handle.write(chunk)
            handle.flush()
            if old is not None:
                _keep_owner_and_mode(fd, old)
            os.fsync(fd)
        if temp is None:
            temp = _link_unnamed(fd, path)
        os.replace(temp, path)
        temp = None  # renamed: nothing to clean up
        _sync_folder(folder)
    finally:
        os.close(fd)
        if temp is not None:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(temp)


#: ``os.open`` flags of a temporary file.
_TEMP_FLAGS = os.O_WRONLY | getattr(os, "O_CLOEXEC", 0)
#: ``O_TMPFILE`` errors that mean "not on this file system": fall back to a named temp.
_NO_TMPFILE = {errno.EOPNOTSUPP, errno.EISDIR, errno.EINVAL, errno.ENOTSUP}


def _create_temp(path: Path) -> tuple[int, str | None]:
    """A temporary file beside ``path``: its descriptor and its name (``None``: unnamed yet).

    Where the system has ``O_TMPFILE`` the file has no name until it is
    complete, so a save killed half way (SIGKILL, a power cut) leaves nothing
    behind; elsewhere it is ``.NAME.XXXXXXXX.tmp`` from the start.  Mode 0o666
    lets the kernel apply the umask (and a folder's default ACL), as a
    shell's ``>`` would; ``mkstemp`` would always give 0600.
    """
    unnamed = getattr(os, "O_TMPFILE", 0)
    if unnamed and os.path.isdir("/proc/self/fd"):
        try:
            return os.open(path.parent, _TEMP_FLAGS | unnamed, 0o666), None
        except OSError as error:
            if error.errno not in _NO_TMPFILE:
                raise
    for _ in range(100):
        temp = _temp_name(path)
        try:
            return os.open(temp, _TEMP_FLAGS | os.O_CREAT | os.O_EXCL, 0o666), temp
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(path))


def _temp_name(path: Path) -> str:
    return str(path.parent / f".{path.name}.{secrets.token_hex(4)}.tmp")


def _link_unnamed(fd: int, path: Path) -> str:
    """Give the complete unnamed temp a name beside ``path``, for the rename over it."""
    # linkat(AT_SYMLINK_FOLLOW) on /proc/self/fd/N names the open file; Python uses
    # linkat (not link, which would try to link the /proc entry itself) when given a dir_fd.
    folder = os.open(path.parent, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        for _ in range(100):
            temp = _temp_name(path)
            try:
                os.link(
                    f"/proc/self/fd/{fd}", Path(temp).name, dst_dir_fd=folder, follow_symlinks=True
                )
                return temp
            except FileExistsError:
                continue
    finally:
        os.close(folder)
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(path))


def _keep_owner_and_mode(fd: int, old: os.stat_result) -> None:
    # Owner first: chown clears set-user-ID bits, which the chmod then restores.
    try:
        os.fchown(fd, old.st_uid, old.st_gid)
    except PermissionError:
        with contextlib.suppress(PermissionError):
            os.fchown(fd, -1, old.st_gid)  # a member of the file's group may keep that
    os.fchmod(fd, stat.S_IMODE(old.st_mode))


def _sync_folder(folder: Path) -> None:
    """Make the rename durable: without this a crash may bring the old file back."""
    try:
        dir_fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return
    try:
        os.fsync(dir_fd)
    except OSError as error:
        if error.errno not in (errno.EINVAL, errno.ENOTSUP, errno.EBADF):
            raise
    finally:
        os.close(dir_fd)


def _sweep_stale_temps(path: Path) -> None:
    """Remove ``.NAME.*.tmp`` files a killed save of ``path`` left; a live save keeps its lock."""
    prefix = f".{path.name}."
    with contextlib.suppress(OSError):
        names = [n for n in os.listdir(path.parent) if n.startswith(prefix) and n.endswith(".tmp")]
        for name in names:
            _remove_if_unlocked(path.parent / name)


def _remove_if_unlocked(temp: Path) -> None:
    try:
        fd = os.open(temp, os.O_RDONLY | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0))
    except OSError:
        return
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return  # another save is writing it now
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temp)
    finally:
        os.close(fd)


@contextlib.contextmanager
def writing(
    target: str | os.PathLike[str], expected: str = "a file that can be written"
) -> Iterator[None]:
    """Turn an ``OSError`` while writing ``target`` into an :class:`InputError` naming it.

    A closed standard output (``| head`` stopped reading) is not the target's
    fault: that :class:`BrokenPipeError` goes on to ``cli.main``.
    """
    try:
        yield
    except BrokenPipeError:
        raise
    except OSError as error:
        raise InputError(str(target), what_failed(error), expected) from None


def what_failed(error: OSError) -> str:
    """What went wrong writing a file, said as an error's ``found`` (``no such folder``)."""
    if isinstance(error, IsADirectoryError):
        return "a directory"
    if isinstance(error, NotADirectoryError):
        return "a file where a folder should be"
    if isinstance(error, FileNotFoundError):
        return "no such folder"
    if isinstance(error, PermissionError):
        return "no permission to write there"
    if error.errno == errno.ELOOP:
        return "a loop of symbolic links"
    return (error.strerror or str(error)).lower()


#: What tells a file's content was replaced or changed: (mtime in ns, size, inode, device).
FileStamp = tuple[int, int, int, int]


def file_stamp(path: str | os.PathLike[str]) -> FileStamp | None:
    """``path``'s :data:`FileStamp` (after links), or ``None`` when nothing can be seen there.

    Another program's save changes the modification time (to the nanosecond
    where the file system keeps it), the size, or, for an atomic save as
    this project's, the inode.
    """
    try:
        info = os.stat(path)
    except OSError:
        return None
    return info.st_mtime_ns, info.st_size, info.st_ino, info.st_dev


def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    """True when ``a`` and ``b`` name one file (or one path not yet made), links included."""
    first, second = Path(a), Path(b)
    try:
        return first.resolve() == second.resolve() or (
            first.exists() and second.exists() and first.samefile(second)
        )
    except OSError:
        return False
