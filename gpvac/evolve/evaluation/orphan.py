"""Evaluation workers exit when the run that started them dies.

loky's workers wait on their call queue and notice a parent that died by ``kill -9`` only
after a long timeout. ``watch_parent()`` starts one daemon thread that checks ``os.getppid()``
twice a second and ends the worker at once when the parent is gone (the worker has then been
re-parented). Every local executor gpvac opens (evolve's pool, compare's and effort's
``Parallel``) runs :func:`worker_started` as its worker initializer, before any task: a
worker whose parent died while it was still starting (importing numpy, loading kernels)
sees a parent other than the one that started it and exits there, and every other worker
is watched from its first instant, not from its first task.
"""

from __future__ import annotations

import os
import signal
import threading
import time

#: Seconds between two looks at the parent.
POLL_S = 0.5
_started = {"pid": None}


def _watch(parent: int) -> None:
    while True:
        time.sleep(POLL_S)
        if os.getppid() != parent:
            os._exit(1)


def watch_parent() -> None:
    """Start the watcher in this process (once per process; a no-op in the main process)."""
    pid = os.getpid()
    if _started["pid"] == pid:
        return
    _started["pid"] = pid
    parent = os.getppid()
    if parent <= 1:
        return
    threading.Thread(target=_watch, args=(parent,), name="gpvac-parent-watch", daemon=True).start()


def worker_started(parent: int) -> None:
    """A local worker's initializer: exit at once if ``parent`` (the process that started the
    executor) is already gone, else watch it for the rest of the worker's life.

    The worker ignores SIGINT. A Ctrl-C at the terminal reaches the whole process group; the
    parent handles it (a run checkpoints, then ends its workers), and a worker that raised
    KeyboardInterrupt mid-task printed a traceback under the command's one line."""
    if os.getppid() != parent:
        os._exit(1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    watch_parent()
