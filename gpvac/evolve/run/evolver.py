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

Worlds (``[fitness] world``): ``grid`` and ``robot`` score everyone in that one world and
rank by that single fitness. ``staged`` asks twice per generation: first every new program
for its grid fitness, then (``pending_world == "robot"``) the best ``staged_k`` of the whole
generation by grid fitness that have no robot fitness yet; ``tell`` returns None after the
first. Selection, elitism and the hall of fame then rank lexicographically on (tier, value):
every robot-scored program (tier 1, ranked by its robot fitness) above every grid-only one
(tier 0, ranked by its grid fitness). A grid fitness and a robot fitness are never compared
as one quantity. The logbook's ``world`` column names where ``best``/``mean``/``median``/``std``
come from: under ``staged`` those are the grid fitness of the whole population, the
``robot_*`` columns the robot fitness of its robot-scored members, and ``best_so_far`` (and
``best``, best.json) the best robot fitness so far. A program's robot fitness is a pure
function of the program (fixed world seeds), so it is kept while the program survives.

Fitness memo: where a program's fitness is a pure function of its text (the robot world,
whose world seeds are fixed), ``ask`` leaves out the programs this Evolver has scored before
(a child identical to an earlier program; how often: docs/speed.md) and ``tell`` fills their
fitness in from the memo. The logbook's ``evals`` still counts every distinct new program of
the generation, so budgets, results and logbooks are those of a run without the memo; only
time is saved. The memo is not checkpointed: a resumed run scores its first repeats again and
gets the same floats. :attr:`memo_hits` counts the programs left out;
``Evolver(config, memo=False)`` scores every one (the benchmark and the test compare the two).
Under ``[fitness] robot_racing`` the memo is off: the fitness told then depends on the race's
threshold, and the race keeps the pure scores itself (:mod:`gpvac.evolve.evaluation.racing`).
"""

from __future__ import annotations

import heapq
import operator
import random
import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from deap import algorithms, base, tools

from gpvac.errors import CheckpointError
from gpvac.evolve.gp import nsga2
from gpvac.evolve.gp.batch_pick import select
from gpvac.evolve.gp.deap_types import fitness_gt
from gpvac.evolve.run.state import (RunState, python_state_from_json,  # noqa: F401 (re-exported)
                                    python_state_to_json)
from gpvac.evolve.gp.toolbox import build_toolbox
from gpvac.primitives import Program, parse_program
from gpvac.primitives.encode import ProgramBatch, program_texts

#: Logbook columns, in order. ``seconds`` is the only one that is not reproducible.
LOG_COLUMNS = ("gen", "evals", "best", "mean", "median", "std", "size_mean", "size_max",
               "height_mean", "height_max", "best_so_far", "world", "seconds")
#: A staged run's extra columns (before ``world``): robot evaluations of the generation, and
#: the best and mean robot fitness of the population's robot-scored members.
STAGED_COLUMNS = ("robot_evals", "robot_best", "robot_mean")


def log_columns(world: str = "grid") -> tuple[str, ...]:
    """The logbook columns of a run in ``world``."""
    if world != "staged":
        return LOG_COLUMNS
    k = LOG_COLUMNS.index("world")
    return LOG_COLUMNS[:k] + STAGED_COLUMNS + LOG_COLUMNS[k:]


class StagedFitness(base.Fitness):
    """A staged run's fitness: (tier, value); tier 1 = robot fitness, 0 = grid fitness only."""

    weights = (1.0, 1.0)
    __gt__ = fitness_gt


def _wvalues(ind):
    return ind.fitness.wvalues


#: The weights of a fitness to maximise (whose ``wvalues`` are its ``values``).
_UNIT = (1.0,)
#: Programs the fitness memo holds at most (a bound on its memory: texts of a few hundred bytes).
MEMO_LIMIT = 300_000


def _first_values(population) -> np.ndarray:
    """``[ind.fitness.values[0] for ind in population]`` as float64 (read from ``wvalues``
    where every fitness class weighs by 1.0, as the getter would divide by 1.0)."""
    if all(cls.weights == _UNIT for cls in {type(ind.fitness) for ind in population}):
        return np.array([ind.fitness.wvalues[0] for ind in population])
    return np.array([ind.fitness.values[0] for ind in population])


def _update_hall_of_fame(hof: tools.HallOfFame, population: list) -> None:
    """``hof.update(population)``, without the Python loop over those who cannot enter: the
    worst of a full hall of fame only gets better during an update, so whoever is not better
    than it now (compared as ``Fitness.__gt__`` does: their ``wvalues``) never enters."""
    if hof.maxsize and len(hof) >= hof.maxsize:
        worst = hof[-1].fitness.wvalues
        population = [ind for ind in population if ind.fitness.wvalues > worst]
    hof.update(population)


@dataclass
class _Pending:
    population: list
    programs: Sequence[Program]
    texts: list[str]                  # the asked programs' texts, in order (what tell gets values for)
    invalid: list
    python_random: tuple
    numpy_random: dict
    eval_seed: int
    started: float = field(default_factory=time.perf_counter)
    world: str = "grid"               # the world the asked programs are to be scored in
    grid_evals: int = 0               # staged: the grid stage's evaluations, once told
    remembered: dict = field(default_factory=dict)  # text -> fitness from the memo (not asked)


class Evolver:
    """One run's evolution: ``programs = ask()``; evaluate; ``tell(fitness)``; repeat until ``done``."""

    def __init__(self, config, state: RunState | None = None, *, memo: bool = True):
        self.config = config
        self.toolbox, self.deap_set = build_toolbox(config)
        self.pset = config.primitive_set
        self.world = config.fitness.world
        self.staged = self.world == "staged"
        self.nsga2 = config.selection.method == "nsga2"  # fitness = (fitness, collisions per minute)
        self._pending: _Pending | None = None
        self._memo: dict[str, object] = {}  # text -> fitness told earlier in this process
        # a robot fitness is a pure function of the program (fixed world seeds); a grid one is
        # not (turn_random and sensor noise draw from each generation's seed), staged keeps its own
        # under racing the fitness told depends on the race's threshold: the race keeps its own scores
        self._memo_on = memo and self.world == "robot" and not config.fitness.robot_racing
        self.memo_hits = 0
        self._hof = tools.HallOfFame(config.elitism.hall_of_fame, similar=operator.eq)
        self.logbook = tools.Logbook()
        self.logbook.header = list(log_columns(self.world))
        if state is None:
            seed = config.run.seed
            self._python_random = random.Random(seed).getstate()
            self._numpy_random = np.random.Generator(np.random.PCG64(seed)).bit_generator.state
            self._population: list = []
            self._generation = -1
            self._evaluations = 0
            self._robot_evaluations = 0
            self._best = None
            self._solved = None
        else:
            self._restore(state)

    # -- state ------------------------------------------------------------------------------
    @staticmethod
    def _set_staged(ind, grid: float, robot: float | None) -> None:
        if type(ind.fitness) is not StagedFitness:
            ind.fitness = StagedFitness()
        ind.grid, ind.robot = grid, robot
        ind.fitness.values = (0.0, grid) if robot is None else (1.0, robot)

    def _individual(self, entry: tuple):
        text = entry[0]
        ind = self.deap_set.to_tree(parse_program(text, self.pset))
        if self.staged:
            if len(entry) != 3:
                raise ValueError("a staged run's checkpoint entry is [text, grid, robot]")
            self._set_staged(ind, entry[1], entry[2])
        elif self.nsga2:
            if len(entry) != 3:
                raise ValueError("an nsga2 run's checkpoint entry is [text, fitness, collisions per minute]")
            nsga2.set_values(ind, entry[1:])
        else:
            if len(entry) != 2:
                raise ValueError(f"a {self.world} run's checkpoint entry is [text, fitness]")
            ind.fitness.values = (entry[1],)
        ind.text = text
        ind.tree_height = ind.height
        return ind

    def _entry(self, ind) -> tuple:
        if self.staged:
            return (ind.text, float(ind.grid), None if ind.robot is None else float(ind.robot))
        if self.nsga2:
            return (ind.text, *map(float, ind.fitness.values))
        return (ind.text, float(ind.fitness.values[0]))

    def _restore(self, state: RunState):
        try:
            self._population = [self._individual(e) for e in state.population]
            hof_items = [self._individual(e) for e in state.hall_of_fame]
        except Exception as err:  # ProgramError and friends: the texts do not fit this set
            raise CheckpointError(f"the checkpoint's programs do not parse for {self.pset.id} "
                                  f"(world = {self.world}): {err}") from None
        for ind in reversed(hof_items):  # inserting worst first rebuilds the same order
            self._hof.insert(ind)
        if self.nsga2 and self._population:  # the crowding distances the next tournaments read
            nsga2.assign_crowding(self._population)
        for row in state.logbook:
            self.logbook.record(**{"world": "grid", **row})  # rows written before worlds were grid
        self._python_random = python_state_from_json(state.python_random)
        self._numpy_random = state.numpy_random
        self._generation = state.generation
        self._evaluations = state.evaluations
        self._robot_evaluations = state.robot_evaluations
        self._best = dict(state.best) if state.best else None
        self._solved = state.solved_generation

    @property
    def state(self) -> RunState:
        """The last finished generation as a value (pending work is not part of it)."""
        return RunState(
            self._generation,
            tuple(self._entry(ind) for ind in self._population),
            tuple(self._entry(ind) for ind in self._hof),
            tuple(dict(r) for r in self.logbook),
            python_state_to_json(self._python_random), dict(self._numpy_random),
            self._evaluations, dict(self._best) if self._best else None, self._solved,
            self._robot_evaluations)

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
        """(program, fitness) best first; under staged the fitness is robot for robot-scored ones,
        under nsga2 the first objective."""
        k = 0 if self.nsga2 else -1
        return [(self.deap_set.to_program(ind), float(ind.fitness.values[k])) for ind in self._hof]

    def pareto_front(self) -> list[tuple[Program, float, float]]:
        """nsga2: the population's non-dominated programs (program, fitness, collisions per
        minute), best fitness first, distinct by text."""
        if not self.nsga2:
            raise RuntimeError("pareto_front() is for selection.method = \"nsga2\"")
        seen, out = set(), []
        for ind in nsga2.first_front(self._population):
            if ind.text not in seen:
                seen.add(ind.text)
                out.append((self.deap_set.to_program(ind), *map(float, ind.fitness.values)))
        return out

    @property
    def eval_seed(self) -> int:
        """The evaluation seed of the pending generation (call after ``ask``)."""
        if self._pending is None:
            raise RuntimeError("eval_seed is known only between ask() and tell()")
        return self._pending.eval_seed

    @property
    def pending_texts(self) -> list[str]:
        """The texts of the programs ``ask`` returned, in order."""
        if self._pending is None:
            raise RuntimeError("pending_texts is known only between ask() and tell()")
        return self._pending.texts

    def previous_fitness(self) -> np.ndarray:
        """The fitness of the last told generation's population (empty before generation 0)."""
        return np.array([ind.fitness.values[0] for ind in self._population if ind.fitness.valid],
                        dtype=np.float64)

    @property
    def pending_world(self) -> str:
        """Where the programs ``ask`` returned are to be scored: "grid" or "robot"."""
        if self._pending is None:
            raise RuntimeError("pending_world is known only between ask() and tell()")
        return self._pending.world

    # -- ask / tell -------------------------------------------------------------------------
    def _breed(self) -> list:
        tb, cfg = self.toolbox, self.config
        if self._generation < 0:
            return tb.population(n=cfg.population.size)
        if self.nsga2:  # parents and their offspring; tell keeps the best mu of both
            chosen = nsga2.parents(self._population, cfg.population.size)
            offspring = algorithms.varAnd(chosen, tb, cfg.variation.crossover_probability,
                                          cfg.variation.mutation_probability)
            return list(self._population) + offspring
        n_elites = cfg.elitism.elites
        # = tools.selBest (same order, ties kept stable), comparing wvalues tuples in C
        best = heapq.nlargest(n_elites, self._population, key=_wvalues) if n_elites else []
        elites = [tb.clone(ind) for ind in best]
        offspring = tb.select(self._population, cfg.population.size - n_elites)
        offspring = algorithms.varAnd(offspring, tb, cfg.variation.crossover_probability,
                                      cfg.variation.mutation_probability)
        return elites + offspring

    def ask(self) -> Sequence[Program]:
        """The distinct programs of the next generation that need a fitness (in ``pending_world``):
        a read-only sequence (a :class:`~gpvac.primitives.encode.ProgramBatch`, carrying their
        encoding) on the grid, a list of programs for a staged run's robot stage."""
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
        # grid sensor noise makes grid fitness vary per generation; a robot fitness never does
        everything = self.config.fitness.sensor_noise > 0 and self.world != "robot"
        invalid = [ind for ind in population if everything or not ind.fitness.valid]
        ds = self.deap_set
        encodes = hasattr(ds, "encode_with_heights") and bool(invalid)
        # the new trees (not yet described), where they are needed
        fresh = ([ind for ind in invalid if not (ind.fitness.valid and hasattr(ind, "text"))]
                 if self.staged or not encodes else [])
        batch = None
        if encodes:  # one encoding, texts in one pass
            batch, heights = ds.encode_with_heights(invalid)
            for ind, text, h in zip(invalid, program_texts(batch, self.pset), heights):
                ind.text, ind.tree_height = text, h  # = str(tree), its height (unchanged if known)
        else:
            for ind in fresh:
                _, ind.text, ind.tree_height = ds.describe(ind)
        if self.staged:  # a new tree has no robot fitness yet
            for ind in fresh:
                ind.robot = None
        memo = self._memo if self._memo_on else {}
        chosen, texts, seen, remembered = [], [], set(), {}
        for k, ind in enumerate(invalid):
            if ind.text not in seen:
                seen.add(ind.text)
                if ind.text in memo:
                    remembered[ind.text] = memo[ind.text]
                    continue
                texts.append(ind.text)
                chosen.append(k)
        if batch is not None:  # a ProgramBatch carries its encoding to the evaluator
            programs = ProgramBatch(self.pset, batch if len(chosen) == len(invalid) else select(batch, chosen))
        elif hasattr(ds, "program_batch"):
            programs = ds.program_batch([invalid[k] for k in chosen])
        else:
            programs = [ds.to_program(invalid[k]) for k in chosen]
        self._pending = _Pending(population, programs, texts, invalid, python_after,
                                 gen.bit_generator.state, eval_seed, started,
                                 world="robot" if self.world == "robot" else "grid",
                                 remembered=remembered)
        return programs

    def _robot_stage(self, p: _Pending) -> dict:
        """Staged, after the grid: ask for the best staged_k distinct programs by grid fitness
        that have no robot fitness yet. Returns the robot fitness already known, by text."""
        known = {ind.text: ind.robot for ind in p.population if ind.robot is not None}
        ranked = sorted(p.population, key=lambda ind: ind.grid, reverse=True)  # stable on ties
        chosen, programs, texts = set(), [], []
        for ind in ranked:
            if len(chosen) >= self.config.fitness.staged_k:
                break
            if ind.text in chosen:
                continue
            chosen.add(ind.text)
            if ind.text not in known:
                texts.append(ind.text)
                programs.append(self.deap_set.to_program(ind))
        p.grid_evals, p.world, p.programs, p.texts = len(p.invalid), "robot", programs, texts
        p.invalid = [ind for ind in p.population if ind.text in set(texts)]
        return known

    def tell(self, fitnesses: Sequence[float]) -> dict | None:
        """Finish the pending generation with one fitness per asked program; its logbook row.

        Under ``staged`` the first tell (grid fitness) returns None and the next ``ask``
        returns the programs to score on the robot."""
        p = self._pending
        if p is None:
            raise RuntimeError("tell() without a pending ask()")
        values = np.asarray(fitnesses, dtype=np.float64)
        values = values.reshape(len(values), -1) if self.nsga2 else values.ravel()
        if self.nsga2 and len(values) and values.shape[1] != len(nsga2.WEIGHTS):
            raise ValueError(f"tell() got {values.shape[1]} objectives per program; nsga2 takes "
                             f"{len(nsga2.WEIGHTS)} (fitness, collisions per minute)")
        if len(values) != len(p.texts):
            raise ValueError(f"tell() got {len(values)} fitness values for {len(p.texts)} programs")
        if not np.all(np.isfinite(values)):
            raise ValueError("tell() got a non-finite fitness")
        by_text = dict(zip(p.texts, values.tolist()))
        if self._memo_on and len(self._memo) < MEMO_LIMIT:
            self._memo.update(by_text)
        self.memo_hits += len(p.remembered)
        by_text.update(p.remembered)
        population = p.population
        if self.nsga2:
            for ind in p.invalid:
                nsga2.set_values(ind, by_text[ind.text])
            population = nsga2.survivors(population, self.config.population.size)
        if self.staged:
            if p.world == "grid":
                for ind in p.invalid:
                    ind.grid = by_text[ind.text]
                self._robot_stage(p)
                if p.programs:
                    return None
                by_text = {}
            known = {ind.text: ind.robot for ind in population if ind.robot is not None}
            known.update(by_text)
            for ind in population:
                self._set_staged(ind, ind.grid, known.get(ind.text))
            for i in reversed(range(len(self._hof))):  # a grid-only entry now robot-scored goes
                if self._hof[i].robot is None and self._hof[i].text in known:
                    self._hof.remove(i)
        elif self.nsga2:
            pass  # told above
        else:
            for ind in p.invalid:
                f = ind.fitness
                if f.weights == _UNIT:  # = f.values = (v,): the setter stores v * 1.0, which is v
                    f.wvalues = (by_text[ind.text],)
                else:
                    f.values = (by_text[ind.text],)
        _update_hall_of_fame(self._hof, population)
        gen = self._generation + 1
        sizes = np.fromiter(map(len, population), dtype=np.int64, count=len(population))
        heights = np.array([ind.tree_height for ind in population])
        if self.staged:
            fit = np.array([ind.grid for ind in population])
            scored = [ind for ind in population if ind.robot is not None]
            robot = np.array([ind.robot for ind in scored])
            top = scored[int(np.argmax(robot))]
            best_text, best_value = top.text, float(robot.max())
            evals = p.grid_evals
        else:
            fit = _first_values(population)
            k = int(np.argmax(fit))
            best_text, best_value = population[k].text, float(fit[k])
            evals = len(p.invalid)
        if self._best is None or best_value > self._best["fitness"]:
            self._best = {"program": best_text, "fitness": best_value, "generation": gen}
        target = self.config.run.target_fitness
        if self._solved is None and target is not None and self._best["fitness"] >= target:
            self._solved = gen
        row = {"gen": gen, "evals": evals, "best": float(fit.max()),
               "mean": float(fit.mean()), "median": float(np.median(fit)), "std": float(fit.std()),
               "size_mean": float(sizes.mean()), "size_max": int(sizes.max()),
               "height_mean": float(heights.mean()), "height_max": int(heights.max()),
               "best_so_far": float(self._best["fitness"])}
        if self.staged:
            row.update(robot_evals=len(p.texts), robot_best=best_value, robot_mean=float(robot.mean()))
            self._robot_evaluations += len(p.texts)
        row.update(world=self.world, seconds=round(time.perf_counter() - p.started, 4))
        self.logbook.record(**row)
        self._population = population
        self._generation = gen
        self._evaluations += evals
        self._python_random = p.python_random
        self._numpy_random = p.numpy_random
        self._pending = None
        return dict(row)
