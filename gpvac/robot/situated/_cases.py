"""Fitness cases on the simulated robot and the results of evaluating programs on them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gpvac.sim.room import Room

FITNESS_FUNCTIONS = ("coverage", "auc")


@dataclass(frozen=True, eq=False)
class SituatedCase:
    """One fitness case on the simulated robot: a room, a start pose (index into
    ``room.starts``) and a world seed (sonar noise, odometry drift, Escape's random choices:
    the ``seed`` of ``gpvac simulate``)."""

    room: Room
    start: int = 0
    seed: int = 0

    def __post_init__(self):
        if not 0 <= self.start < len(self.room.starts):
            raise ValueError(f"start must index room {self.room.name!r}'s {len(self.room.starts)} "
                             f"start poses, got {self.start!r}")

    @property
    def label(self) -> str:
        return f"{self.room.name}#{self.start}@{self.seed}"


def situated_cases(rooms, seeds: int, starts: int | None = None, base_seed: int = 0) -> list[SituatedCase]:
    """Every room x its first ``starts`` start poses (all when None) x ``seeds`` world seeds.

    World seed k of (room index ri, start s) is a 31-bit number drawn from
    ``SeedSequence([base_seed, ri, s, k])``: deterministic, and different across cases.
    """
    if int(seeds) < 1:
        raise ValueError(f"seeds must be at least 1 world seed per case, got {seeds!r}")
    out = []
    for ri, room in enumerate(rooms):
        n = len(room.starts) if starts is None else min(int(starts), len(room.starts))
        for s in range(n):
            for k in range(int(seeds)):
                seed = int(np.random.SeedSequence([int(base_seed), ri, s, k]).generate_state(1)[0] >> 1)
                out.append(SituatedCase(room, s, seed))
    return out


@dataclass(frozen=True)
class SituatedResults:
    """Arrays of shape (n_programs, n_cases).

    ``coverage``: true swept fraction of the reachable floor at the end (0..1); ``auc``: mean
    coverage over the run (the coverage after each 100 ms cycle, averaged); ``collisions``:
    stall events as ``gpvac simulate`` counts them; ``distance``: true path length (m);
    ``actions``: macro actions started; ``cycles``: the 100 ms control cycles simulated
    (the kernel's; fewer than the case's after an early stop).
    """

    coverage: np.ndarray
    auc: np.ndarray
    collisions: np.ndarray
    distance: np.ndarray
    actions: np.ndarray
    minutes: float = 0.0
    cycles: np.ndarray | None = None  # control cycles simulated (fewer after an early stop)

    def fitness(self, function: str = "coverage", bump_penalty: float = 0.0) -> np.ndarray:
        """(n_programs,) mean over cases of ``coverage`` or ``auc``, minus ``bump_penalty``
        per collision per simulated minute (so a penalty of 0.01 costs one coverage point
        for one collision a minute)."""
        return self.case_scores(function, bump_penalty).mean(axis=1)

    def case_scores(self, function: str = "coverage", bump_penalty: float = 0.0) -> np.ndarray:
        """(n_programs, n_cases): each case's score, whose mean over cases is :meth:`fitness`."""
        if function not in FITNESS_FUNCTIONS:
            raise ValueError(f"fitness function must be one of {', '.join(FITNESS_FUNCTIONS)}, got {function!r}")
        base = self.coverage if function == "coverage" else self.auc
        score = base.astype(float)
        if bump_penalty:
            per_minute = self.collisions / self.minutes if self.minutes > 0 else self.collisions
            score = score - float(bump_penalty) * per_minute
        return score
