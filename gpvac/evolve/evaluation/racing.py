"""Racing (``[fitness] robot_racing``): robot fitness in two rounds, the second only for the
programs that can still be selected.

Round one scores every program a generation asks for on half the robot cases (the even
indices, so every room is in it when each room has two or more cases). A program whose mean
over them is below the race's threshold stops there, and its fitness is that mean. The others
are scored on the other half too, and get their full fitness, the same floats as without
racing: the case scores of both rounds are put back in case order and averaged as
``SituatedResults.fitness`` does.

The threshold is a quantile of the previous generation's fitness: with ``keep = 0.5`` its
median, so that about half of the new programs go on. Under a tournament of 7 the programs
below the median win about 1 % of the tournaments, so the programs that stop early would
seldom have been parents. Their estimate still ranks them, and it can be above a finished
program's fitness. Generation 0 has no previous generation and is scored in full.

What a program scores in either round is a pure function of its text. The race keeps those
scores (:class:`Racer`'s cache) and decides again for every generation, so a resumed run,
whose cache starts empty, makes the same decisions and gets the same floats. The Evolver's
own fitness memo is off under racing, because the fitness told depends on the threshold.
"""

from __future__ import annotations

import numpy as np

#: Programs whose scores the race keeps at most (texts of a few hundred bytes and a row of floats).
CACHE_LIMIT = 200_000


def race_threshold(previous: np.ndarray, keep: float) -> float | None:
    """The first round's bar: the ``1 - keep`` quantile of the previous generation's fitness
    (``method="lower"``: one of its values); None before generation 0 is told."""
    values = np.asarray(previous, dtype=np.float64)
    if values.size == 0:
        return None
    return float(np.quantile(values, 1.0 - float(keep), method="lower"))


class Racer:
    """Scores programs in two rounds through an :class:`EvaluationPool`; see the module docstring.

    ``n_cases``: the spec's robot cases. Counters: ``case_runs`` (cases simulated) against
    ``case_runs_full`` (what a run without racing simulates: every program new to the race in
    full, once), and
    ``stopped`` / ``raced`` (programs that stopped after round one / that took part)."""

    def __init__(self, n_cases: int):
        self.n_cases = int(n_cases)
        self.first = tuple(range(0, self.n_cases, 2))
        self.second = tuple(range(1, self.n_cases, 2))
        self._half: dict[str, np.ndarray] = {}   # text -> scores on the first round's cases
        self._full: dict[str, float] = {}        # text -> full fitness
        self.case_runs = 0
        self.case_runs_full = 0
        self.stopped = 0
        self.raced = 0

    def fitness(self, pool, programs, texts: list[str], threshold: float | None) -> np.ndarray:
        """Each program's fitness (float64, in order); ``texts`` name the programs."""
        n = len(texts)
        if len(programs) != n:
            raise ValueError(f"{len(programs)} programs but {n} texts")
        half = _Overflow(self._half)
        full = _Overflow(self._full)
        # what a run without racing simulates (its memo scores a program once)
        self.case_runs_full += sum(t not in half and t not in full for t in set(texts)) * self.n_cases
        if threshold is None or self.n_cases < 2:  # nothing to race against: every case of every program
            todo = [i for i in range(n) if texts[i] not in full or texts[i] not in half]
            if todo:
                scores = pool.evaluate(_take(programs, todo), 0, "robot", cases=tuple(range(self.n_cases)))
                self.case_runs += len(todo) * self.n_cases
                for i, row, mean in zip(todo, *self.split(scores)):
                    half[texts[i]] = row
                    full[texts[i]] = float(mean)
            return np.array([full[t] for t in texts], dtype=np.float64)
        self.raced += n
        todo = [i for i in range(n) if texts[i] not in half]
        if todo:
            scores = pool.evaluate(_take(programs, todo), 0, "robot", cases=self.first)
            self.case_runs += len(todo) * len(self.first)
            for i, row in zip(todo, scores):
                half[texts[i]] = np.array(row, dtype=np.float64)
        out = np.empty(n, dtype=np.float64)
        go_on = []
        for i, t in enumerate(texts):
            first = float(half[t].mean())
            if first < threshold:
                out[i] = first
                self.stopped += 1
            elif t in full:
                out[i] = full[t]
            else:
                go_on.append(i)
        if go_on:
            rest = pool.evaluate(_take(programs, go_on), 0, "robot", cases=self.second)
            self.case_runs += len(go_on) * len(self.second)
            scores = np.empty((len(go_on), self.n_cases), dtype=np.float64)
            scores[:, list(self.first)] = [half[texts[i]] for i in go_on]
            scores[:, list(self.second)] = rest
            for i, mean in zip(go_on, scores.mean(axis=1)):  # as SituatedResults.fitness averages
                full[texts[i]] = float(mean)
                out[i] = float(mean)
        return out

    def split(self, scores: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
        """From every case's scores (n, n_cases): each program's first-round row and its full
        fitness (averaged as ``SituatedResults.fitness`` does). Its first-half mean, which a
        program that stops keeps, is ``row.mean()``."""
        first = list(self.first)
        return [np.array(row[first], dtype=np.float64) for row in scores], scores.mean(axis=1)

    @property
    def counts(self) -> dict:
        """The counters as a dict (a run's ``RunOutcome.racing``)."""
        return {"case_runs": self.case_runs, "case_runs_full": self.case_runs_full, "stopped": self.stopped,
                "raced": self.raced}

    def summary(self) -> str:
        """One line: the case runs saved and the programs stopped."""
        if not self.case_runs_full:
            return "racing: nothing scored"
        saved = 1.0 - self.case_runs / self.case_runs_full
        return (f"racing: {self.case_runs:,} of {self.case_runs_full:,} robot case runs ({saved:.0%} saved); "
                f"{self.stopped:,} of {self.raced:,} raced programs stopped after half the cases")


class _Overflow(dict):
    """A view of the race's cache that keeps new entries in itself once the cache is full
    (they are then forgotten after the call; the values are pure, so a later call that scores
    them again gets the same)."""

    def __init__(self, cache: dict):
        super().__init__()
        self.cache = cache

    def __contains__(self, key) -> bool:
        return key in self.cache or dict.__contains__(self, key)

    def __getitem__(self, key):
        return self.cache[key] if key in self.cache else dict.__getitem__(self, key)

    def __setitem__(self, key, value) -> None:
        if len(self.cache) < CACHE_LIMIT:
            self.cache[key] = value
        else:
            dict.__setitem__(self, key, value)


def _take(programs, index: list[int]):
    """The programs at ``index``: a ProgramBatch keeps its encoding (no re-encoding), a list is a list."""
    from gpvac.primitives.encode import EncodedBatch, ProgramBatch

    if isinstance(programs, ProgramBatch):
        return ProgramBatch(programs.pset, programs.encoded.select(index))
    if isinstance(programs, EncodedBatch):
        return programs.select(index)
    return [programs[i] for i in index]


class RacedFitness:
    """A generation's raced fitness, as the driver waits for a pool's (``result()``); the rounds
    run when it is asked for, after the driver has written the previous generation's files."""

    def __init__(self, racer: Racer, pool, programs, texts: list[str], threshold: float | None):
        self.racer, self.pool, self.programs, self.texts, self.threshold = racer, pool, programs, texts, threshold

    def result(self) -> np.ndarray:
        return self.racer.fitness(self.pool, self.programs, list(self.texts), self.threshold)
