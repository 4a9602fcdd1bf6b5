"""Koza's computational effort (Genetic Programming I, ch. 8, p. 194).

From N independent runs of population M, each with its first successful generation (or
None): P(M,i) is the fraction of runs that succeeded by generation i; R(z) =
ceil(ln(1-z) / ln(1-P)) runs are needed for success with probability z (1 when P = 1,
infinite when P = 0); I(M,i,z) = M * (i+1) * R individuals are processed; the effort E is
the minimum of I over i, with z = 0.99. Generation 0 counts as one generation's work.
Christensen & Oppacher (2002) show E tends to underestimate the true effort; report the
number of runs with it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence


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
    from gpvac.inputs import load_json

    record = load_json(Path(run_dir) / "best.json", "best.json", CheckpointError)
    if not isinstance(record, dict):
        raise CheckpointError(f"{Path(run_dir) / 'best.json'}: expected a JSON object (a best.json of gpvac evolve)")
    return record.get("solved_generation")
