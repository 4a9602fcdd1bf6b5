"""One process per run folder: ``evolve`` and ``resume`` hold ``RUN/.gpvac-lock`` while they run.

The lock is an advisory ``flock`` on that file, so the kernel drops it when its holder exits
in any way (``kill -9`` included): a stale lock cannot block a later resume. The holder's PID
is written into the file, so a second process refuses naming it.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
from pathlib import Path

from gpvac.errors import CheckpointError

LOCK_FILE = ".gpvac-lock"


@contextlib.contextmanager
def run_lock(run_dir: Path):
    """Hold the run folder's lock for the ``with`` body; CheckpointError if another holds it."""
    path = Path(run_dir) / LOCK_FILE
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            if err.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise
            holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "unknown"
            raise CheckpointError(f"{run_dir} is in use by another gpvac run (process {holder}); wait for it "
                                  f"to finish, or stop it (Ctrl-C or kill {holder}) and resume then") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
        yield
    finally:
        os.close(fd)  # releases the flock
