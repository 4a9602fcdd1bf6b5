"""One process per run folder: ``evolve`` and ``resume`` hold ``RUN/.gpvac-lock`` while they run.

The lock is an advisory ``flock`` on that file, so the kernel drops it when its holder exits
in any way (``kill -9`` included): a stale lock cannot block a later resume. The holder's PID
is written into the file, so a second process refuses naming it. The holder deletes the file
when it is done (finished, refused or interrupted), so a finished run leaves no lock naming a
dead process; only ``kill -9`` leaves one, which the next run takes over.

Deleting a lock file races with a process that opened it just before: that process may lock
the deleted file while a third creates a new one. So a process that got the lock checks that
the file it locked is still the one at the name, and tries again if not.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
from pathlib import Path

from gpvac.errors import CheckpointError
from gpvac.outputs import open_lock

LOCK_FILE = ".gpvac-lock"


def _still_named(fd: int, path: Path) -> bool:
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return False
    mine = os.fstat(fd)
    return (st.st_dev, st.st_ino) == (mine.st_dev, mine.st_ino)


def _acquire(run_dir: Path, path: Path) -> int:
    for _ in range(20):
        fd = open_lock(path, "run lock file", CheckpointError)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "unknown"
            os.close(fd)
            if err.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise CheckpointError(f"{path}: cannot lock the run folder: {err.strerror or err}") from None
            raise CheckpointError(f"{run_dir} is in use by another gpvac run (process {holder}); wait for it "
                                  f"to finish, or stop it (Ctrl-C or kill {holder}) and resume then") from None
        if _still_named(fd, path):
            return fd
        os.close(fd)  # the holder before us deleted it as we locked it: lock the new one
    raise CheckpointError(f"{path}: the lock file keeps being replaced; is another program deleting it?")


@contextlib.contextmanager
def run_lock(run_dir: Path):
    """Hold the run folder's lock for the ``with`` body; CheckpointError if another holds it.
    The lock file is removed when the body ends."""
    path = Path(run_dir) / LOCK_FILE
    fd = _acquire(Path(run_dir), path)
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
        yield
    finally:
        try:
            if _still_named(fd, path):
                os.unlink(path)  # while still locked: no one can hold a file about to vanish
        except OSError:
            pass
        os.close(fd)  # releases the flock
