"""CMA-ES over network weights (the ``cma`` package), seeded and replayable.

Rules:
- The sampler draws from one ``numpy.random.Generator`` seeded from the run's seed (cma's
  ``randn`` option), never from numpy's global generator, so a run is a pure function of its
  seed and of the fitness values it is told.
- Its linear algebra (the covariance's eigendecomposition) runs on one BLAS thread: with two,
  OpenBLAS rounds it otherwise, so a run's floats would depend on the machine's cores and on
  OPENBLAS_NUM_THREADS (a dask LocalCluster sets it to 1 in the process that starts it).
- Hence a checkpoint needs only the fitness values told so far: :func:`replay` rebuilds the
  strategy by asking and telling them again, and :func:`state_digest` (of the mean, the step
  size and the covariance) proves that the rebuilt state is the one that was saved.
"""

from __future__ import annotations

import hashlib
import math
from contextlib import contextmanager

import numpy as np

from gpvac.errors import CheckpointError, ConfigError

#: Mixed into the run seed for the sampler's stream.
SAMPLER_STREAM = 0xC3A


def _extra(module: str):
    import importlib

    try:
        return importlib.import_module(module)
    except ModuleNotFoundError:
        raise ConfigError(f"a network run needs the {module} package: pip install 'gpvac[neuro]' "
                          f"(or -e '.[neuro]' from the project folder)") from None


_BLAS = []  # threadpoolctl's controller of the BLAS numpy loaded, made once (0.3 ms a time)


@contextmanager
def one_blas_thread():
    """Within it, BLAS and LAPACK calls run on one thread (threadpoolctl; 0.01 ms a call)."""
    if not _BLAS:
        _BLAS.append(_extra("threadpoolctl").ThreadpoolController())
    with _BLAS[0].limit(limits=1, user_api="blas"):
        yield


def new_strategy(n_weights: int, sigma: float, popsize: int, seed: int):
    """A CMA-ES of ``popsize`` offspring per generation from the all-zero network."""
    cma = _extra("cma")

    rng = np.random.default_rng(np.random.SeedSequence([int(seed), SAMPLER_STREAM]))

    def randn(*shape):
        return rng.standard_normal(shape)

    opts = {"popsize": int(popsize), "seed": math.nan, "randn": randn, "verbose": -9, "verb_disp": 0,
            "verb_log": 0, "verb_filenameprefix": "", "maxiter": math.inf, "maxfevals": math.inf,
            "tolfun": 0, "tolfunhist": 0, "tolx": 0, "tolstagnation": math.inf, "CMA_diagonal": False}
    return cma.CMAEvolutionStrategy(np.zeros(int(n_weights)), float(sigma), opts)


def ask(es) -> np.ndarray:
    """One generation of genomes, (popsize, n_weights)."""
    with one_blas_thread():
        return np.array(es.ask(), dtype=np.float64)


def tell(es, genomes: np.ndarray, fitness) -> None:
    """Tell the fitness (higher is better; CMA-ES minimises its negative)."""
    with one_blas_thread():
        es.tell([g for g in genomes], [-float(f) for f in fitness])


def state_digest(es) -> str:
    """A hash of the strategy's mean, step size and covariance (exact bytes)."""
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(es.mean, dtype=np.float64).tobytes())
    h.update(np.float64(es.sigma).tobytes())
    h.update(np.ascontiguousarray(es.sm.C, dtype=np.float64).tobytes())
    return h.hexdigest()[:24]


def replay(es, history, digest: str | None = None, where: str = "checkpoint") -> None:
    """Ask and tell ``history`` (fitness per generation) again; check the digest if given."""
    for fitness in history:
        genomes = ask(es)
        if len(fitness) != genomes.shape[0]:
            raise CheckpointError(f"{where}: a generation holds {len(fitness)} fitness values, but "
                                  f"CMA-ES asks {genomes.shape[0]}; the checkpoint is damaged")
        tell(es, genomes, fitness)
    if digest is not None and state_digest(es) != digest:
        raise CheckpointError(f"{where}: replaying its fitness values does not rebuild the CMA-ES state "
                              f"it saved (another version of the cma package or of numpy?); resume with "
                              f"the versions that wrote it, or start the run afresh")
