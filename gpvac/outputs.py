"""Writing where a user points, safely: the one path every file gpvac creates, locks, replaces
or deletes goes through (the twin of :mod:`gpvac.inputs`).

Rules:

* **Only regular files are replaced.** A folder, FIFO, socket or device where a file belongs
  is refused, naming it; so is a **symbolic link**: gpvac never writes through a link onto
  another file (and does not silently replace the link either: the user said that name).
* **Only real places.** An output under ``/proc``, ``/sys`` or ``/dev``, on a read-only file
  system, or in a folder this user cannot write, is refused before any work is done.
* **Outputs never eat inputs.** :func:`check_output` takes the command's input files and
  refuses an output that is one of them, after resolving links (``run P --png P``).
* **Atomic.** A file is written as a temporary sibling (created exclusively, never through a
  link), flushed, then renamed over its name: a crash leaves the old file or the new one.
* **Deletion** (:func:`remove`) takes only a regular file or a link itself, never a folder
  and never what a link points at.

Each refusal is ``error`` (default :class:`~gpvac.errors.OutputError`) with one line naming
the path, what is wrong and what to do. A full disk stays an ``OSError`` (ENOSPC), which the
command line reports as such, naming the file.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
from pathlib import Path
from typing import Callable, Iterable

from gpvac.errors import GpvacError, OutputError

#: Places that are not storage: kernel interfaces and devices.
SPECIAL_ROOTS = ("/proc", "/sys", "/dev")
#: errno values that mean a full disk: left as OSError for the command line's one message.
DISK_FULL = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)


def file_kind(mode: int) -> str:
    """What a file of ``st_mode`` ``mode`` is, in words, for a refusal ("a folder", "a FIFO
    (named pipe)"...); the one wording :mod:`gpvac.inputs` and this module use."""
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _special(path: Path) -> str | None:
    """The special root ``path`` lies under (after resolving links), or None."""
    real = os.path.realpath(path)
    for root in SPECIAL_ROOTS:
        if real == root or real.startswith(root + os.sep):
            if root == "/dev" and (real == "/dev/shm" or real.startswith("/dev/shm/")):
                return None  # a real (memory) file system
            return root
    return None


def _nearest_existing(path: Path) -> Path:
    probe = Path(os.path.abspath(path))
    while not os.path.lexists(probe) and probe != probe.parent:
        probe = probe.parent
    return probe


def _check_place(path: Path, what: str, error: type[GpvacError]) -> None:
    """The folder that will receive ``path`` (or its nearest existing ancestor) is storage
    this user may write: not special, not read-only, writable."""
    root = _special(path)
    if root is not None:
        raise error(f"{path}: {what} under {root}, which is no place for files (a kernel or device "
                    f"interface); give a path in a normal folder")
    folder = _nearest_existing(path.parent if path.name else path)
    if not folder.is_dir():
        raise error(f"{path}: {folder} is {_describe(folder)}, not a folder; give a path whose "
                    f"folders are folders")
    try:
        if os.statvfs(folder).f_flag & os.ST_RDONLY:
            raise error(f"{path}: {folder} is on a read-only file system; give a {what} on a "
                        f"writable disk (e.g. under your home folder)")
    except OSError:  # pragma: no cover - statvfs unsupported: the access check below decides
        pass
    if not os.access(folder, os.W_OK | os.X_OK):
        raise error(f"{path}: the folder {folder} is not writable by you; give a {what} in a folder you own")


def _describe(path: Path) -> str:
    try:
        return file_kind(os.lstat(path).st_mode)
    except OSError:
        return "missing"


def named_path(path: str | Path, error: type[GpvacError], noun: str = "a file name") -> Path:
    """``path`` as a Path, refused (``error``) when it holds a NUL character, which no file
    name may: the first check of every reader and writer here and in :mod:`gpvac.inputs`."""
    path = Path(path)
    if "\x00" in str(path):
        raise error(f"{str(path)!r}: {noun} cannot contain a NUL character")
    return path


def same_file(a: str | Path, b: str | Path) -> bool:
    """Whether ``a`` and ``b`` are the same existing file (links resolved)."""
    try:
        sa, sb = os.stat(a), os.stat(b)
    except (OSError, ValueError):
        return os.path.realpath(a) == os.path.realpath(b)
    return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


def check_target(path: str | Path, what: str = "output", error: type[GpvacError] = OutputError) -> Path:
    """Refuse unless ``path`` is absent or a regular file (not a link) that may be replaced."""
    path = named_path(path, error)
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return path
    except OSError as err:
        raise error(f"{path}: cannot use it as the {what}: {err.strerror or err}") from None
    if stat.S_ISLNK(st.st_mode):
        raise error(f"{path}: is a symbolic link (to {os.readlink(path)}); gpvac does not write through "
                    f"links onto other files: give the {what} a plain file name")
    if not stat.S_ISREG(st.st_mode):
        raise error(f"{path}: is {file_kind(st.st_mode)}, not a file; the {what} must be a regular file "
                    f"(give another name)")
    return path


def check_output(path: str | Path, what: str = "output", *, inputs: Iterable = (),
                 error: type[GpvacError] = OutputError) -> Path:
    """Refuse an output file that cannot or must not be written (see the module rules):
    its folder must exist and be writable storage, the file must be absent or a regular
    file, and it must not be one of ``inputs`` (paths; None and names that are no file are
    ignored)."""
    path = check_target(path, what, error)
    _check_place(path, what, error)
    if not os.path.isdir(path.parent if str(path.parent) else "."):
        raise error(f"{path}: the folder {path.parent} does not exist; create it first")
    for source in inputs:
        if source is None:
            continue
        source = str(source)
        if os.path.exists(source) and same_file(source, path):
            raise error(f"{path}: is also this command's input ({source}); writing the {what} there "
                        f"would replace it: give the {what} another name")
    return path


def check_folder(path: str | Path, what: str = "output folder", error: type[GpvacError] = OutputError) -> Path:
    """Refuse a folder that cannot be made or filled: a file (or link to one) in its way, a
    special place, a read-only or unwritable ancestor."""
    path = named_path(path, error, "a path")
    if os.path.lexists(path) and not path.is_dir():
        raise error(f"{path}: is {_describe(path)}, not a folder; give the {what} another name")
    for parent in reversed(path.parents):
        if os.path.lexists(parent) and not parent.is_dir():
            raise error(f"{path}: {parent} is {_describe(parent)}, not a folder")
    root = _special(path)
    if root is not None:
        raise error(f"{path}: the {what} is under {root}, which is no place for files (a kernel or "
                    f"device interface); give a folder on a disk")
    probe = path if path.is_dir() else _nearest_existing(path)
    try:
        if os.statvfs(probe).f_flag & os.ST_RDONLY:
            raise error(f"{path}: {probe} is on a read-only file system; give a {what} on a writable disk")
    except OSError:  # pragma: no cover
        pass
    if not os.access(probe, os.W_OK | os.X_OK):
        raise error(f"{path}: {probe} is not writable by you; give a {what} in a folder you own")
    return path


def make_folder(path: str | Path, what: str = "output folder", error: type[GpvacError] = OutputError) -> Path:
    """``mkdir -p`` after :func:`check_folder`; a failure is ``error`` naming the folder."""
    path = check_folder(path, what, error)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        if err.errno in DISK_FULL:
            raise
        raise error(f"{path}: cannot create the {what}: {err.strerror or err}") from None
    return path


def _fail(path: Path, what: str, err: OSError, error: type[GpvacError]):
    if err.errno in DISK_FULL:
        return err
    if err.errno == errno.ELOOP:
        return error(f"{path}: is a symbolic link; gpvac does not write through links (give a plain name)")
    return error(f"{path}: cannot write the {what}: {err.strerror or err}")


def write_with(path: str | Path, write: Callable[[Path], None], what: str = "file",
               error: type[GpvacError] = OutputError, *, sync: bool = False) -> Path:
    """``write(tmp)`` into a fresh temporary sibling, then rename it over ``path`` (after
    :func:`check_target`): a crash or a refused write leaves the old file and no half one."""
    path = check_target(path, what, error)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}{path.suffix}")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | _NOFOLLOW, 0o644)
        os.close(fd)
        write(tmp)
        if sync:
            fd = os.open(tmp, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        check_target(path, what, error)  # replaced by a link or a folder meanwhile
        os.replace(tmp, path)
    except OSError as err:
        _drop(tmp)
        raise _fail(path, what, err, error) from None
    except BaseException:
        _drop(tmp)
        raise
    if sync:
        _sync_folder(path.parent)
    return path


def write_bytes(path: str | Path, data: bytes, what: str = "file", error: type[GpvacError] = OutputError,
                *, sync: bool = False) -> Path:
    """Write ``data`` atomically to ``path`` (see :func:`write_with`)."""
    def put(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()

    return write_with(path, put, what, error, sync=sync)


def write_text(path: str | Path, text: str, what: str = "file", error: type[GpvacError] = OutputError,
               *, sync: bool = False) -> Path:
    """Write UTF-8 ``text`` atomically to ``path``."""
    return write_bytes(path, text.encode("utf-8"), what, error, sync=sync)


def open_stream(path: str | Path, what: str = "log", error: type[GpvacError] = OutputError):
    """A text file opened for writing from the start (a log written as it goes), never
    through a link and only when it is (or becomes) a regular file."""
    path = check_target(path, what, error)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | _NOFOLLOW | getattr(os, "O_NONBLOCK", 0), 0o644)
    except OSError as err:
        raise _fail(path, what, err, error) from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):  # pragma: no cover - swapped since the check
        os.close(fd)
        raise error(f"{path}: is not a regular file; give the {what} another name")
    return os.fdopen(fd, "w", encoding="utf-8")


def open_lock(path: str | Path, what: str = "lock file", error: type[GpvacError] = OutputError) -> int:
    """A read-write descriptor of the lock file ``path`` (created if absent): a regular file,
    not a link; a folder, device or link there is refused."""
    path = check_target(path, what, error)
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | _NOFOLLOW | getattr(os, "O_NONBLOCK", 0), 0o644)
    except OSError as err:
        raise _fail(path, what, err, error) from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):  # pragma: no cover - swapped since the check
        os.close(fd)
        raise error(f"{path}: is not a regular file; remove it so gpvac can lock the folder")
    return fd


def remove(path: str | Path, error: type[GpvacError] = OutputError) -> bool:
    """Delete a regular file or a link itself (never a folder, never a link's target);
    whether something was deleted."""
    path = Path(path)
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return False
    if not (stat.S_ISREG(st.st_mode) or stat.S_ISLNK(st.st_mode)):
        raise error(f"{path}: is {file_kind(st.st_mode)}; gpvac deletes only files it wrote")
    try:
        os.unlink(path)
    except FileNotFoundError:
        return False
    except OSError as err:
        raise error(f"{path}: cannot delete it: {err.strerror or err}") from None
    return True


def _drop(path: Path) -> None:
    with contextlib.suppress(OSError):
        os.unlink(path)


def _sync_folder(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)
