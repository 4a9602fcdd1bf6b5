"""The generation loop as ask/tell, with elitism and a hall of fame; run state as a value.

Rules:
- ``ask()`` returns the distinct programs that need a fitness (the whole initial population,
  then the changed offspring; everything when sensor noise makes fitness vary per
  generation). ``tell(fitnesses)`` takes one value per program ``ask`` returned, in order,
  finishes the generation and returns its logbook row. Nothing is printed.
- The committed state changes only in ``tell``. An interrupt anywhere inside ask or the
  evaluation leaves :attr:`state` at the last finished generation, ready to checkpoint.
- DEAP draws from Python's global ``random``: the Evolver swaps its own state in around
  every DEAP call and out again, so other users of ``random`` cannot change a run. numpy
  (a PCG64 generator) draws the per-generation evaluation seed.
- Generation 0 is the initial population; the run is done after generation
  ``run.generations``, or as soon as the best fitness reaches ``run.target_fitness``.
"""

from __future__ import annotations

import heapq
import operator
import random
import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from deap import algorithms, tools

from gpvac.errors import CheckpointError
from gpvac.evolve.toolbox import build_toolbox
from gpvac.primitives import Program, parse_program

#: Logbook columns, in order. ``seconds`` is the only one that is not reproducible.
LOG_COLUMNS = ("gen", "evals", "best", "mean", "median", "std", "size_mean", "size_max",
               "height_mean", "height_max", "best_so_far", "seconds")


def _wvalues(ind):
    return ind.fitness.wvalues


def python_state_to_json(state) -> list:
    version, internal, gauss = state
    return [version, list(internal), gauss]


def python_state_from_json(data) -> tuple:
    version, internal, gauss = data
    return (int(version), tuple(int(x) for x in internal), gauss)


@dataclass(frozen=True)
class RunState:
    """Everything needed to continue a run, as plain values (the checkpoint's content)."""

    generation: int                       # the last finished generation; -1 before generation 0
    population: tuple[tuple[str, float], ...]
    hall_of_fame: tuple[tuple[str, float], ...]
    logbook: tuple[dict, ...]
    python_random: list
    numpy_random: dict
    evaluations: int = 0
    best: dict | None = None              # {"program", "fitness", "generation"}
    solved_generation: int | None = None

    def to_json(self) -> dict:
        return {"generation": self.generation,
                "population": [[t, f] for t, f in self.population],
                "hall_of_fame": [[t, f] for t, f in self.hall_of_fame],
                "logbook": [dict(r) for r in self.logbook],
                "random_state": {"python": self.python_random, "numpy": self.numpy_random},
                "evaluations": self.evaluations, "best": self.best,
                "solved_generation": self.solved_generation}

    @classmethod
    def from_json(cls, data: dict) -> "RunState":
        try:
            return cls(int(data["generation"]),
                       tuple((str(t), float(f)) for t, f in data["population"]),
                       tuple((str(t), float(f)) for t, f in data["hall_of_fame"]),
                       tuple(dict(r) for r in data["logbook"]),
                       list(data["random_state"]["python"]), dict(data["random_state"]["numpy"]),
                       int(data["evaluations"]), data.get("best"), data.get("solved_generation"))
        except (KeyError, TypeError, ValueError) as err:
            raise CheckpointError(f"run state is incomplete or malformed: {err!r}") from None


@dataclass
class _Pending:
    population: list
    programs: Sequence[Program]
    texts: list[str]
    invalid: list
    python_random: tuple
    numpy_random: dict
    eval_seed: int
    started: float = field(default_factory=time.perf_counter)


class Evolver:
    """One run's evolution: ``programs = ask()``; evaluate; ``tell(fitness)``; repeat until ``done``."""

    def __init__(self, config, state: RunState | None = None):
        self.config = config
        self.toolbox, self.deap_set = build_toolbox(config)
        self.pset = config.primitive_set
        self._pending: _Pending | None = None
        self._hof = tools.HallOfFame(config.elitism.hall_of_fame, similar=operator.eq)
        self.logbook = tools.Logbook()
        self.logbook.header = list(LOG_COLUMNS)
        if state is None:
            seed = config.run.seed
            self._python_random = random.Random(seed).getstate()
            self._numpy_random = np.random.Generator(np.random.PCG64(seed)).bit_generator.state
            self._population: list = []
            self._generation = -1
            self._evaluations = 0
            self._best = None
            self._solved = None
        else:
            self._restore(state)

    # -- state ------------------------------------------------------------------------------
    def _individual(self, text: str, fitness: float):
        ind = self.deap_set.to_tree(parse_program(text, self.pset))
        ind.fitness.values = (fitness,)
        ind.text = text
        ind.tree_height = ind.height
        return ind

    def _restore(self, state: RunState):
        try:
            self._population = [self._individual(t, f) for t, f in state.population]
            hof_items = [self._individual(t, f) for t, f in state.hall_of_fame]
        except Exception as err:  # ProgramError and friends: the texts do not fit this set
            raise CheckpointError(f"the checkpoint's programs do not parse for {self.pset.id}: {err}") from None
        for ind in reversed(hof_items):  # inserting worst first rebuilds the same order
            self._hof.insert(ind)
        for row in state.logbook:
            self.logbook.record(**row)
        self._python_random = python_state_from_json(state.python_random)
        self._numpy_random = state.numpy_random
        self._generation = state.generation
        self._evaluations = state.evaluations
        self._best = dict(state.best) if state.best else None
        self._solved = state.solved_generation

    @property
    def state(self) -> RunState:
        """The last finished generation as a value (pending work is not part of it)."""
        return RunState(
            self._generation,
            tuple((ind.text, float(ind.fitness.values[0])) for ind in self._population),
            tuple((ind.text, float(ind.fitness.values[0])) for ind in self._hof),
            tuple(dict(r) for r in self.logbook),
            python_state_to_json(self._python_random), dict(self._numpy_random),
            self._evaluations, dict(self._best) if self._best else None, self._solved)

    @property
    def generation(self) -> int:
        return self._generation

    @property
    def done(self) -> bool:
        return self._generation >= self.config.run.generations or self._solved is not None

    @property
    def best(self) -> dict | None:
        return dict(self._best) if self._best else None

    def hall_of_fame(self) -> list[tuple[Program, float]]:
        return [(self.deap_set.to_program(ind), float(ind.fitness.values[0])) for ind in self._hof]

    @property
    def eval_seed(self) -> int:
        """The evaluation seed of the pending generation (call after ``ask``)."""
        if self._pending is None:
            raise RuntimeError("eval_seed is known only between ask() and tell()")
        return self._pending.eval_seed

    # -- ask / tell -------------------------------------------------------------------------
    def _breed(self) -> list:
        tb, cfg = self.toolbox, self.config
        if self._generation < 0:
            return tb.population(n=cfg.population.size)
        n_elites = cfg.elitism.elites
        # = tools.selBest (same order, ties kept stable), comparing wvalues tuples in C
        best = heapq.nlargest(n_elites, self._population, key=_wvalues) if n_elites else []
        elites = [tb.clone(ind) for ind in best]
        offspring = tb.select(self._population, cfg.population.size - n_elites)
        offspring = algorithms.varAnd(offspring, tb, cfg.variation.crossover_probability,
                                      cfg.variation.mutation_probability)
        return elites + offspring

    def ask(self) -> Sequence[Program]:
        """The distinct programs of the next generation that need a fitness: a read-only
        sequence (a :class:`~gpvac.primitives.encode.ProgramBatch`) that carries their encoding."""
        if self.done:
            raise RuntimeError(f"the run is finished (generation {self._generation})")
        if self._pending is not None:
            return self._pending.programs
        started = time.perf_counter()
        outside = random.getstate()
        random.setstate(self._python_random)
        try:
            population = self._breed()
            python_after = random.getstate()
        finally:
            random.setstate(outside)
        gen = np.random.Generator(np.random.PCG64(0))  # its state is replaced next line
        gen.bit_generator.state = self._numpy_random
        eval_seed = int(gen.integers(0, 2**32))
        everything = self.config.fitness.sensor_noise > 0
        invalid = [ind for ind in population if everything or not ind.fitness.valid]
        ds = self.deap_set
        fresh = [ind for ind in invalid if not (ind.fitness.valid and hasattr(ind, "text"))]
        if hasattr(ds, "describe_batch"):  # texts, heights and encodings in batch passes
            ds.describe_batch(fresh)
        else:
            for ind in fresh:
                _, ind.text, ind.tree_height = ds.describe(ind)
        chosen, texts, seen = [], [], set()
        for ind in invalid:
            if ind.text not in seen:
                seen.add(ind.text)
                texts.append(ind.text)
                chosen.append(ind)
        # a ProgramBatch carries its encoding to the evaluator
        programs = ds.program_batch(chosen) if hasattr(ds, "program_batch") else [ds.to_program(i) for i in chosen]
        self._pending = _Pending(population, programs, texts, invalid, python_after,
                                 gen.bit_generator.state, eval_seed, started)
        return programs

    def tell(self, fitnesses: Sequence[float]) -> dict:
        """Finish the pending generation with one fitness per asked program; its logbook row."""
        p = self._pending
        if p is None:
            raise RuntimeError("tell() without a pending ask()")
        values = np.asarray(fitnesses, dtype=np.float64).ravel()
        if len(values) != len(p.texts):
            raise ValueError(f"tell() got {len(values)} fitness values for {len(p.texts)} programs")
        if not np.all(np.isfinite(values)):
            raise ValueError("tell() got a non-finite fitness")
        by_text = dict(zip(p.texts, (float(v) for v in values)))
        for ind in p.invalid:
            ind.fitness.values = (by_text[ind.text],)
        population = p.population
        self._hof.update(population)
        gen = self._generation + 1
        fit = np.array([ind.fitness.values[0] for ind in population])
        sizes = np.array([len(ind) for ind in population])
        heights = np.array([ind.tree_height for ind in population])
        k = int(np.argmax(fit))
        if self._best is None or fit[k] > self._best["fitness"]:
            self._best = {"program": population[k].text, "fitness": float(fit[k]), "generation": gen}
        target = self.config.run.target_fitness
        if self._solved is None and target is not None and self._best["fitness"] >= target:
            self._solved = gen
        row = {"gen": gen, "evals": len(p.invalid), "best": float(fit.max()), "mean": float(fit.mean()),
               "median": float(np.median(fit)), "std": float(fit.std()),
               "size_mean": float(sizes.mean()), "size_max": int(sizes.max()),
               "height_mean": float(heights.mean()), "height_max": int(heights.max()),
               "best_so_far": float(self._best["fitness"]),
               "seconds": round(time.perf_counter() - p.started, 4)}
        self.logbook.record(**row)
        self._population = population
        self._generation = gen
        self._evaluations += len(p.invalid)
        self._python_random = p.python_random
        self._numpy_random = p.numpy_random
        self._pending = None
        return dict(row)
