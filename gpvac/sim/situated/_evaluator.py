"""SituatedEvaluator: a batch of vacuum programs x situated cases in one call."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from gpvac.primitives import Node, Program, get_primitive_set
from gpvac.primitives.encode import EncodedBatch
from gpvac.sim.continuous._body import LIGHT_RANGES
from gpvac.sim.situated._cases import SituatedCase, SituatedResults
from gpvac.sim.situated._reference import check_minutes, reference_run

FIELDS = ("coverage", "auc", "collisions", "distance", "actions")


def decode_batch(batch: EncodedBatch, pset_id: str = "vacuum-1") -> list[Program]:
    """The programs of an encoded batch, as Program objects of ``pset_id``."""
    pset = get_primitive_set(pset_id)
    by_code = {p.opcode: p for p in pset.primitives}
    out = []
    for k in range(batch.n_programs):
        codes = batch.codes[batch.offsets[k]:batch.offsets[k + 1]]
        out.append(Program(pset, tuple(Node(by_code[int(c)].name, by_code[int(c)].arity) for c in codes)))
    return out


class SituatedEvaluator:
    """Scores programs on the simulated Pioneer: ``evaluate(programs)`` -> SituatedResults.

    ``localize`` is False by default: the situated kernel does not run the sonar-line
    dead-reckoning correction (see the package docstring for what that costs).
    """

    def __init__(self, cases: Sequence[SituatedCase], minutes: float = 10.0, lighting: str = "standard",
                 noise: bool = True, localize: bool = False):
        self.cases = list(cases)
        if not self.cases:
            raise ValueError("SituatedEvaluator needs at least one case")
        self.minutes = check_minutes(minutes)
        if lighting not in LIGHT_RANGES:
            raise ValueError(f"lighting must be one of {', '.join(map(repr, LIGHT_RANGES))}, got {lighting!r}")
        self.lighting = lighting
        self.noise = bool(noise)
        self.localize = bool(localize)

    @property
    def n_cases(self) -> int:
        return len(self.cases)

    def evaluate(self, programs) -> SituatedResults:
        if isinstance(programs, EncodedBatch):
            programs = decode_batch(programs)
        programs = list(programs)
        n, m = len(programs), self.n_cases
        out = {f: np.zeros((n, m), dtype=np.int64 if f in ("collisions", "actions") else float) for f in FIELDS}
        for i, prog in enumerate(programs):
            for j, case in enumerate(self.cases):
                r = reference_run(prog, case, self.minutes, lighting=self.lighting, noise=self.noise,
                                  localize=self.localize)
                for f in FIELDS:
                    out[f][i, j] = r[f]
        return SituatedResults(minutes=self.minutes, **out)
