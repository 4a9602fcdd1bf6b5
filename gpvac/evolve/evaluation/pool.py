"""Evaluation in worker processes: joblib (loky) locally, or a dask.distributed cluster.

Strategy:
- The population is split into one contiguous chunk per worker, balanced by expected cost
  (program size x the spec's action budget over all cases), not by count; the batch is
  encoded once in the parent (an evolver's programs arrive encoded) and each chunk is a slice
  of it, sent whole: joblib has a ~10 ms floor per call, so a call must carry a lot of work,
  never one program.
- Locally, the parent is one of the ``workers``: it evaluates the first chunk itself, in a
  thread (the kernels release the GIL, so the run's bookkeeping goes on beside it), and
  ``workers - 1`` loky processes take the others. Otherwise the parent would only wait, and
  a whole run would start one more process (an interpreter, gpvac and its kernels) on the
  same cores.
- ``start_workers`` (:mod:`gpvac.evolve.evaluation.worker_processes`, re-exported here) starts the local
  workers and loads the numba kernels in them while the parent is still importing, loading
  rooms and building generation 0 (``gpvac evolve`` calls it as soon as the config is read);
  the pool then sends each worker the spec to build its evaluator from. Until every worker
  has done so, the parent evaluates whole generations itself (in its thread, beside the
  bookkeeping) rather than wait for a worker that is still starting: the split never
  changes a fitness. The parent's thread hands the workers their chunks, then evaluates
  its own: the parent's main thread goes on to the bookkeeping at once.
- ``release_workers`` ends the local workers at once when a command is done with them
  (an idle loky worker otherwise takes a few tenths of a second to wind down at exit).
- Fitness is a pure function of (spec, program, seed), so concatenating the chunks gives the
  same array as one in-process call, for any worker count.
- Local workers are joblib's loky processes, driven through loky's reusable executor
  (``joblib.externals.loky``): futures, no ``Parallel`` polling loop and its ~10 ms floor per
  call (a generation of the paper-scale run evaluates in well under 100 ms). The workers
  stay up between generations and runs; each builds its evaluator once (``_worker.py``) and
  loads the numba code from its on-disk cache.
- dask: ``distributed.Client(address)``; the spec is scattered to every worker once and the
  chunks refer to it.
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from typing import Sequence

import numpy as np

from gpvac.errors import ConfigError, GpvacError
from gpvac.evolve.evaluation.worker_tasks import evaluate_chunk, evaluation_kernels_cached, prepare, prepare_report
from gpvac.evolve.evaluation.worker_processes import _local_executor, release_workers, start_workers, stop_workers  # noqa: F401
from gpvac.evolve.evaluation.problem import EvalSpec
from gpvac.primitives import Program
from gpvac.primitives.encode import EncodedBatch, encode_programs

#: Below this many programs per worker a batch is evaluated in this process.
MIN_PER_WORKER = 8
#: Seconds to wait for a dask scheduler before giving up.
DASK_CONNECT_TIMEOUT = 20


def balanced_chunks(sizes: np.ndarray, n_chunks: int) -> list[tuple[int, int]]:
    """Contiguous ``(start, stop)`` ranges of about equal total cost (``sizes``, one per program)."""
    n = len(sizes)
    if n_chunks <= 1 or n == 0:
        return [(0, n)]
    cum = np.cumsum(np.asarray(sizes, dtype=np.float64))
    cuts = np.searchsorted(cum, cum[-1] * np.arange(1, n_chunks) / n_chunks, side="left") + 1
    bounds = [0] + [int(min(max(c, 1), n - 1)) for c in cuts] + [n]
    bounds = sorted(set(bounds))
    return list(zip(bounds, bounds[1:]))


class EvaluationPool:
    """``evaluate(programs, seed) -> fitness`` over 1..n local processes or a dask cluster."""

    def __init__(self, spec: EvalSpec, workers: int = 1, backend: str = "loky", address: str = ""):
        if workers < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        self.spec, self.workers, self.backend, self.address = spec, int(workers), backend, address
        self._local = None
        self._executor = None
        self._thread = None  # the parent's own chunk runs here
        self._client = None
        self._spec_future = None
        self._preparing = None  # the local workers' futures of building the evaluator
        #: True when numba's cache lacks the evaluation kernels: until the workers have built
        #: them, the workers evaluate alone (the parent does not compile the same kernels at
        #: the same time) and the parent is free to compile its own (gpvac.evolve.run.warmup)
        self.cold_start = False
        #: Seconds spent so far encoding programs (in this process) and waiting for fitness.
        self.seconds = {"encode": 0.0, "evaluate": 0.0}

    # -- lifetime -------------------------------------------------------------------------
    def __enter__(self) -> "EvaluationPool":
        if self.backend == "dask":
            self._open_dask()
        elif self.workers > 1:
            # a robot run's kernel is the situated one: a cache warm for the grid alone is cold for it
            self.cold_start = not evaluation_kernels_cached(self.spec.kind, robot=self.spec.robot is not None)
            self._executor = _local_executor(self.workers - 1)
            # each worker builds its evaluator while we breed
            self._preparing = [self._executor.submit(prepare, self.spec, self.spec.kind)
                               for _ in range(self.workers - 1)]
            self._thread = ThreadPoolExecutor(1, thread_name_prefix="gpvac-eval")
        return self

    def __exit__(self, *exc):
        self.close()

    def workers_ready(self, wait: bool = False) -> bool:
        """Whether the local workers have built their evaluators (True without local workers);
        with ``wait``, wait until they have. Until then :meth:`submit` evaluates here."""
        if self._preparing is not None:
            if wait:
                for f in self._preparing:
                    f.result()
            if all(f.done() for f in self._preparing):
                self._preparing = None
        return self._preparing is None

    def close(self):
        self._executor = None  # the reusable workers stay up for the next pool (loky's idle timeout ends them)
        if self._thread is not None:
            self._thread.shutdown(wait=True)
            self._thread = None
        if self._client is not None:
            self._client.close()
            self._client = None

    def _open_dask(self):
        try:
            from distributed import Client
        except ImportError:
            raise ConfigError("[parallel] backend = \"dask\" needs the dask extra: "
                              "pip install 'gpvac[dask]'") from None
        try:
            self._client = Client(self.address, timeout=DASK_CONNECT_TIMEOUT)
        except OSError as err:
            raise GpvacError(f"[parallel] address = {self.address!r}: cannot reach the dask scheduler "
                             f"({err}); start one with `dask scheduler` or fix the address") from None
        self._spec_future = self._client.scatter(self.spec, broadcast=True)

    # -- evaluation -----------------------------------------------------------------------
    def evaluate(self, programs: Sequence[Program] | EncodedBatch, seed: int = 0,
                 world: str = "grid", cases=None) -> np.ndarray:
        """Fitness (float64) of each program, in order, in ``world`` ("grid" or "robot");
        with ``cases``, each program's scores on those robot cases (``SpecScorer.fitness``)."""
        return self.submit(programs, seed, world, cases).result()

    def submit(self, programs: Sequence[Program] | EncodedBatch, seed: int = 0,
               world: str = "grid", cases=None) -> "PendingFitness":
        """Start evaluating; the caller may work meanwhile, then call ``.result()``.

        Programs are encoded here, in this process; with workers the chunks are on their way
        when this returns (in-process evaluation happens inside ``result``)."""
        cases = None if cases is None else tuple(int(j) for j in cases)
        t0 = time.perf_counter()
        n = len(programs)
        remote = self._client is not None or self._executor is not None
        per_worker = MIN_PER_WORKER if world == "grid" else 1  # a robot program is costly alone
        n_chunks = min(self.workers, max(1, n // per_worker))
        batch = (programs if isinstance(programs, EncodedBatch) else encode_programs(programs)) if n else None
        if n == 0 or not remote or (n_chunks < 2 and self._client is None):
            self.seconds["encode"] += time.perf_counter() - t0
            return PendingFitness(self, n, [(0, n)], local=(batch, int(seed), world, cases))
        if self._client is None and not self.workers_ready() and self.cold_start:  # all to the workers
            costs = batch.sizes if world == "grid" else np.ones(n)
            chunks = balanced_chunks(costs, max(1, min(self.workers - 1, n // per_worker)))
            futures = [self._executor.submit(evaluate_chunk, self.spec, batch.take(a, b), int(seed), world, cases)
                       for a, b in chunks]
            self.seconds["encode"] += time.perf_counter() - t0
            return PendingFitness(self, n, chunks, futures=futures)
        if self._client is None and not self.workers_ready():  # all here, in the thread
            self.seconds["encode"] += time.perf_counter() - t0
            return PendingFitness(self, n, [(0, n)], futures=[
                self._thread.submit(self._evaluate_here, batch, int(seed), world, cases)])
        # expected cost: on the grid, program size x actions per case, summed over the cases
        # (the same budget for every program of a spec, so the split follows the sizes); on the
        # robot every program runs the same simulated minutes, so the split is by count
        costs = batch.sizes if world == "grid" else np.ones(n)
        chunks = balanced_chunks(costs, n_chunks)
        parts = [batch.take(a, b) for a, b in chunks]
        self.seconds["encode"] += time.perf_counter() - t0
        if self._client is not None:
            futures = [self._client.submit(evaluate_chunk, self._spec_future, b, int(seed), world, cases,
                                           pure=False) for b in parts]
        else:  # this process's thread sends the workers' chunks, then evaluates its own
            futures = [self._thread.submit(self._send_then_evaluate, parts, int(seed), world, cases)]
            return PendingFitness(self, n, chunks, futures=futures, sending=True)
        return PendingFitness(self, n, chunks, futures=futures)

    def warm_report(self, robot: bool) -> None:
        """Cold start: have a worker compile the kernels of the run's end (route pictures and,
        with ``robot``, the simulated robot of the closing table) after its queued chunks."""
        if self._executor is not None and self.cold_start and self.spec.kind == "vacuum":
            self._executor.submit(prepare_report, robot)

    def _send_then_evaluate(self, parts: list[EncodedBatch], seed: int, world: str, cases=None):
        """In this process's evaluation thread: hand ``parts[1:]`` to the workers, evaluate
        ``parts[0]``; (its fitness, the workers' futures). The caller goes on at once (to the
        run's bookkeeping) instead of waiting on loky's threads for the hand-over."""
        sent = [self._executor.submit(evaluate_chunk, self.spec, b, seed, world, cases) for b in parts[1:]]
        return self._evaluate_here(parts[0], seed, world, cases), sent

    def _evaluate_here(self, batch: EncodedBatch, seed: int, world: str, cases=None) -> np.ndarray:
        if self._local is None:
            self._local = self.spec.build()
        return self._local.fitness(batch, seed, world, cases)


class PendingFitness:
    """Fitness on its way from the workers (``result()`` waits and assembles it in order)."""

    def __init__(self, pool: EvaluationPool, n: int, chunks: list[tuple[int, int]], futures=None, local=None,
                 sending: bool = False):
        self.pool, self.n, self.chunks, self.futures, self.local = pool, n, chunks, futures, local
        self.sending = sending  # futures[0] gives (the first chunk's fitness, the other chunks' futures)
        self.n_chunks = len(chunks)
        self.started = time.perf_counter()

    def result(self) -> np.ndarray:
        pool = self.pool
        if self.n == 0:
            return np.zeros(0, dtype=np.float64)
        if self.local is not None:
            batch, seed, world, cases = self.local
            if pool._local is None:
                pool._local = pool.spec.build()
            t = time.perf_counter()
            out = pool._local.fitness(batch, seed, world, cases)
            pool.seconds["evaluate"] += time.perf_counter() - t
            return out
        if pool._client is not None:
            results = pool._client.gather(self.futures)
        elif self.sending:
            first, sent = self.futures[0].result()
            results = [first] + [f.result() for f in sent]
        else:
            results = [f.result() for f in self.futures]
        out = np.empty((self.n,) + np.shape(results[0])[1:], dtype=np.float64)  # (n,), (n, objectives), (n, cases)
        for (a, b), res in zip(self.chunks, results):
            out[a:b] = res
        pool.seconds["evaluate"] += time.perf_counter() - self.started
        return out
