"""Koza's computational effort (Genetic Programming I, ch. 8, p. 194).

From N independent runs of population M, each with its first successful generation (or
None): P(M,i) is the fraction of runs that succeeded by generation i; R(z) =
ceil(ln(1-z) / ln(1-P)) runs are needed for success with probability z (1 when P = 1,
infinite when P = 0); I(M,i,z) = M * (i+1) * R individuals are processed; the effort E is
the minimum of I over i, with z = 0.99. Generation 0 counts as one generation's work.

Uncertainty: E is a minimum over i of noisy estimates, so at small run counts it is biased
low: Christensen & Oppacher (EuroGP 2002) show it underestimates the true effort, by 25 % or
more at usual run counts, and reports i* too early. Report the number of runs with it, and
the bootstrap interval of :func:`bootstrap_effort`: the runs are resampled with replacement
(a seeded numpy generator) and E is recomputed for each resample; the interval is the
percentile interval of those E values (its upper end is inf when more than its tail of the
resamples has no success at all). The bootstrap shows the spread from the run count; it does
not remove the low bias (each resample's E is a minimum too).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np


@dataclass(frozen=True)
class Effort:
    effort: float            # E = min_i I(M, i, z); inf when no run succeeded
    generation: int | None   # i*, the argmin
    probability: float       # P(M, i*)
    runs_needed: float       # R(z) at i*
    runs: int
    successes: int
    curve: tuple[tuple[int, float, float], ...]  # (i, P(M,i), I(M,i,z)) for every generation

    def as_dict(self) -> dict:
        return {"effort": self.effort, "generation": self.generation, "probability": self.probability,
                "runs_needed": self.runs_needed, "runs": self.runs, "successes": self.successes}


def runs_needed(p: float, z: float = 0.99) -> float:
    """R(z): independent runs needed for at least one success with probability ``z``."""
    if p <= 0.0:
        return math.inf
    if p >= 1.0:
        return 1.0
    return float(math.ceil(math.log(1.0 - z) / math.log(1.0 - p)))


def computational_effort(first_success: Sequence[int | None], population_size: int,
                         generations: int | None = None, z: float = 0.99) -> Effort:
    """Koza's E from each run's first successful generation (None: the run never succeeded).

    ``generations`` is the number of generations considered, 0 .. generations - 1 (default:
    one past the latest success)."""
    if not first_success:
        raise ValueError("computational effort needs at least one run")
    if population_size < 1:
        raise ValueError(f"population size must be positive, got {population_size}")
    if not 0.0 < z < 1.0:
        raise ValueError(f"z must lie in (0, 1), got {z}")
    hits = [g for g in first_success if g is not None]
    if any(g < 0 for g in hits):
        raise ValueError("a first-success generation cannot be negative")
    n = len(first_success)
    if generations is None:
        generations = (max(hits) + 1) if hits else 1
    curve = []
    best = (math.inf, None, 0.0, math.inf)
    for i in range(generations):
        p = sum(1 for g in hits if g <= i) / n
        r = runs_needed(p, z)
        work = population_size * (i + 1) * r
        curve.append((i, p, work))
        if work < best[0]:
            best = (work, i, p, r)
    return Effort(best[0], best[1], best[2], best[3], n, len(hits), tuple(curve))


def first_success(run_dir) -> int | None:
    """The generation a finished run first met its target (``best.json``), None if it never did."""
    from pathlib import Path

    from gpvac.errors import CheckpointError
    from gpvac.primitives.best_json import read_best_json

    return read_best_json(Path(run_dir) / "best.json", CheckpointError).get("solved_generation")


@dataclass(frozen=True)
class EffortInterval:
    low: float
    high: float
    level: float
    resamples: int
    seed: int
    no_success: float        # share of resamples without any success (E = inf)

    def as_dict(self) -> dict:
        def num(x):
            return None if math.isinf(x) else x
        return {"low": num(self.low), "high": num(self.high), "level": self.level,
                "resamples": self.resamples, "seed": self.seed, "no_success_share": self.no_success}


def _resampled_efforts(first_success, population_size: int, generations: int, z: float,
                       resamples: int, rng: np.random.Generator) -> np.ndarray:
    n = len(first_success)
    f = np.array([generations if g is None else int(g) for g in first_success], dtype=np.int64)
    sample = f[rng.integers(0, n, size=(resamples, n))]
    best = np.full(resamples, np.inf)
    target = math.log(1.0 - z)
    for i in range(generations):
        p = (sample <= i).mean(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(p >= 1.0, 1.0, np.ceil(target / np.log1p(-np.minimum(p, 1.0 - 1e-300))))
        r = np.where(p <= 0.0, np.inf, r)
        best = np.minimum(best, population_size * (i + 1) * r)
    return best


def _interval(values: np.ndarray, level: float) -> tuple[float, float]:
    alpha = (1.0 - level) / 2.0
    return (float(np.quantile(values, alpha, method="lower")),
            float(np.quantile(values, 1.0 - alpha, method="higher")))


def bootstrap_effort(first_success: Sequence[int | None], population_size: int, generations: int,
                     z: float = 0.99, resamples: int = 2000, seed: int = 0,
                     level: float = 0.95) -> EffortInterval:
    """A percentile bootstrap interval for E, resampling the runs (seeded: same seed, same interval)."""
    if resamples < 1 or not first_success:
        raise ValueError("the bootstrap needs at least one run and one resample")
    values = _resampled_efforts(first_success, population_size, generations, z, resamples,
                                np.random.default_rng(seed))
    low, high = _interval(values, level)
    return EffortInterval(low, high, level, resamples, seed, float(np.isinf(values).mean()))


def bootstrap_ratio(first_a, first_b, population_size: int, generations: int, z: float = 0.99,
                    resamples: int = 2000, seed: int = 0, level: float = 0.95) -> EffortInterval:
    """A percentile bootstrap interval for E_a / E_b (the runs of a and b resampled separately)."""
    rng = np.random.default_rng(seed)
    ea = _resampled_efforts(first_a, population_size, generations, z, resamples, rng)
    eb = _resampled_efforts(first_b, population_size, generations, z, resamples, rng)
    with np.errstate(invalid="ignore"):
        ratio = ea / eb
    ratio = np.where(np.isnan(ratio), np.inf, ratio)  # inf / inf: neither succeeded; count as unknown-high
    low, high = _interval(ratio, level)
    return EffortInterval(low, high, level, resamples, seed, float(np.isinf(eb).mean()))
