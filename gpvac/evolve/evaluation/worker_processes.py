"""Local evaluation workers' lifetime: start them early, end them at once.

Rules:
- This module imports only joblib (and the worker module, which imports numpy), not numba or
  DEAP: ``gpvac evolve`` starts the workers from here as soon as the config is read, so the
  worker processes load gpvac and their kernels while the parent is still importing its own.
- The workers are loky's reusable processes (joblib's entry to them): starting again with
  the same count finds the same processes; :class:`~gpvac.evolve.evaluation.pool.EvaluationPool`
  uses them.
"""

from __future__ import annotations

import os

from gpvac.evolve.evaluation.orphan import worker_started
from gpvac.evolve.evaluation.worker_tasks import prepare


def _local_executor(workers: int):
    # joblib's own entry to loky's reusable executor: the same worker processes that
    # joblib.Parallel(backend="loky") uses, set up the way Parallel expects to find them
    # (a bare loky.get_reusable_executor leaves them unusable for a later Parallel call).
    # Every worker first runs worker_started: it ends with this process, even mid-start.
    from joblib.executor import get_memmapping_executor

    return get_memmapping_executor(workers, initializer=worker_started, initargs=(os.getpid(),))


def local_executor(workers: int):
    """The reusable local executor of ``workers`` processes that the evaluation pool uses
    (the same processes, when the count matches): for other independent jobs of a run."""
    return _local_executor(workers)


def loky_backend():
    """joblib's loky backend for ``Parallel(backend=loky_backend())`` whose workers end with
    this process (their initializer is :func:`~gpvac.evolve.evaluation.orphan.worker_started`),
    as the evaluation workers do: ``gpvac compare`` and ``gpvac effort --jobs`` use it."""
    from joblib._parallel_backends import LokyBackend

    return LokyBackend(initializer=worker_started, initargs=(os.getpid(),))


def start_workers(workers: int, backend: str = "loky", kind: str = "vacuum"):
    """Start the local worker processes (``workers - 1``: the parent is the other) and load
    ``kind``'s kernels in them, without waiting (nothing to do for one worker or dask). The
    pool opened later finds them warm. Returns what :func:`stop_workers` takes (None when
    nothing was started)."""
    if backend == "dask" or workers < 2:
        return None
    executor = _local_executor(int(workers) - 1)
    for _ in range(int(workers) - 1):
        executor.submit(prepare, None, kind)
    return executor


def start_config_workers(config):
    """:func:`start_workers` for a run config's ``[parallel]`` section."""
    par = config.parallel
    return start_workers(par.workers, par.backend, config.primitive_set.name)


def stop_workers(started) -> None:
    """End workers :func:`start_workers` started, at once (a run that fails before it begins
    must not wait for them to finish loading)."""
    if started is not None:
        _quiet_manager_thread()
        started.shutdown(wait=False, kill_workers=True)


def release_workers() -> None:
    """End the idle local workers now (a command that has finished with them calls this
    before it exits; the next pool starts fresh ones)."""
    from joblib.externals.loky import reusable_executor

    executor = getattr(reusable_executor, "_executor", None)
    if executor is not None:
        _quiet_manager_thread()
        executor.shutdown(wait=False, kill_workers=True)


def _quiet_manager_thread() -> None:
    """Killing loky's executor while its manager thread is still queueing a call (the warm-up
    jobs of :func:`start_workers`, when a run fails on bad input at once) can make that thread
    raise ``KeyError`` inside loky. The workers are being ended anyway, so its traceback is
    noise, and it would break bad input's one error line: from now on this process drops
    exceptions of loky's manager threads (any other thread's still reach the previous hook)."""
    import threading

    previous = threading.excepthook
    if getattr(previous, "_gpvac_quiet", False):
        return

    def hook(args):
        if args.thread is not None and args.thread.name.startswith("ExecutorManagerThread"):
            return
        previous(args)

    hook._gpvac_quiet = True
    threading.excepthook = hook
