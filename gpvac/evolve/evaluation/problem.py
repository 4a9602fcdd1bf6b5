"""The fitness problem of a run: training and held-out cases, and a picklable evaluation spec.

Strategy: the parent process loads the rooms once (built-in names, files, ``gen:`` specs,
seeded generated rooms, seeded random starts) and packs them into an :class:`EvalSpec`: room
grids as packed bits plus start poses, a few kilobytes. Workers receive the spec with every
chunk, build their evaluator from it once (cached by the spec's digest) and never touch a
room file, so the same spec runs on a remote dask worker. Evaluation is a pure function of
(spec, programs, seed): the same programs give the same fitness in any split.
"""

from __future__ import annotations

import copy
import hashlib
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from gpvac.errors import ConfigError, GpvacError
from gpvac.primitives import Program
from gpvac.primitives.encode import EncodedBatch, encode_programs
from gpvac.sim import DEFAULT_BUDGET_FACTOR
from gpvac.sim.room import Pose, Room

TRAIN, HELD_OUT = 0, 1


@dataclass(frozen=True)
class PackedRoom:
    name: str
    rows: int
    cols: int
    bits: bytes
    starts: tuple[tuple[int, int, int], ...]
    cell_size: float

    @classmethod
    def pack(cls, room: Room) -> "PackedRoom":
        return cls(room.name, room.rows, room.cols, np.packbits(room.grid.ravel()).tobytes(),
                   tuple((p.row, p.col, p.heading) for p in room.starts), float(room.cell_size))

    def unpack(self) -> Room:
        grid = np.unpackbits(np.frombuffer(self.bits, dtype=np.uint8))[: self.rows * self.cols]
        return Room(self.name, grid.reshape(self.rows, self.cols).astype(bool),
                    tuple(Pose(*s) for s in self.starts), self.cell_size, source=self.name)


@dataclass(frozen=True)
class RobotSpec:
    """Fitness on the simulated Pioneer (``[fitness] world = "robot"`` or ``"staged"``).

    The cases are the training rooms x their first ``starts`` start poses (0: all) x ``seeds``
    world seeds derived from ``base_seed`` (fixed for the whole run, so a program's robot
    fitness is a pure function of the program). Fitness is the mean over cases of final
    coverage or its area under the curve, less ``bump_penalty`` per collision per minute.
    With ``objectives = 2`` (``selection.method = "nsga2"``) a program's fitness is that and
    its collisions per simulated minute (mean over cases), in two columns.
    """

    minutes: float
    seeds: int
    starts: int
    noise: bool
    function: str
    bump_penalty: float
    base_seed: int
    early_stop: str = "off"     # SituatedEvaluator's early stop
    stop_window: float = 60.0
    objectives: int = 1         # 2 with selection.method = "nsga2": fitness and collisions per minute
    localize: bool = False      # the pose corrector in the kernel ([fitness] robot_localize)
    guard: str = "sonar"        # the speed guard: the primitive set's (vacuum-5: "full")

    def __repr__(self) -> str:  # without the defaults of later keys: a run's digest is what it was
        text = (f"RobotSpec(minutes={self.minutes!r}, seeds={self.seeds!r}, starts={self.starts!r}, "
                f"noise={self.noise!r}, function={self.function!r}, bump_penalty={self.bump_penalty!r}, "
                f"base_seed={self.base_seed!r}")
        if self.early_stop != "off":
            text += f", early_stop={self.early_stop!r}, stop_window={self.stop_window!r}"
        if self.objectives != 1:
            text += f", objectives={self.objectives!r}"
        if self.localize:
            text += ", localize=True"
        if self.guard != "sonar":
            text += f", guard={self.guard!r}"
        return text + ")"

    def cases(self, rooms: Sequence[Room]) -> list:
        from gpvac.robot.situated import situated_cases

        return situated_cases(rooms, self.seeds, self.starts or None, base_seed=self.base_seed)

    def n_cases(self, rooms: Sequence[Room]) -> int:
        """How many cases :meth:`cases` gives for ``rooms`` (cases are cheap: no world is built)."""
        return len(self.cases(rooms))


@dataclass(frozen=True)
class EvalSpec:
    """Everything a worker needs to turn encoded programs into fitness values."""

    kind: str                         # "vacuum" or "lawnmower"
    rooms: tuple[PackedRoom, ...] = ()
    budget_factor: float = DEFAULT_BUDGET_FACTOR
    noise: float = 0.0
    function: str = "coverage"
    bump_penalty: float = 0.0
    lawn: tuple[int, int, int, int] = (8, 8, 100, 100)
    robot: RobotSpec | None = None    # set for world = "robot" / "staged"

    def __post_init__(self):
        text = repr(self)
        if self.robot is None:  # a grid run's digest is what it was before the robot existed
            text = text.replace(", robot=None)", ")")
        text = text.replace(", objectives=1)", ")")  # and a single-objective robot run's too
        object.__setattr__(self, "digest", hashlib.sha256(text.encode()).hexdigest()[:16])

    def build(self) -> "SpecScorer":
        return SpecScorer(self)


WORLDS = ("grid", "robot")


class SpecScorer:
    """The evaluator a spec describes: ``fitness(batch, seed, world)`` -> float64 (n_programs,).

    ``world`` is ``"grid"`` (the cell simulator; ``seed`` drives its sensor noise) or
    ``"robot"`` (the situated evaluator, built on first use; its world seeds are the spec's).
    With ``cases`` (robot only; indices into the spec's robot cases) it is each of those cases'
    score instead, (n_programs, len(cases)), whose mean over all cases is the fitness (racing)."""

    def __init__(self, spec: EvalSpec):
        from gpvac.sim.evaluate import GridEvaluator, LawnEvaluator, cases_for

        self.spec = spec
        self._robot = None
        if spec.kind == "vacuum":
            self.rooms = [r.unpack() for r in spec.rooms]
            self.grid = GridEvaluator(cases_for(self.rooms), budget_factor=spec.budget_factor,
                                      noise=spec.noise)
            self.lawn = None
        else:
            rows, cols, moves, turns = spec.lawn
            self.lawn = LawnEvaluator(rows, cols, moves, turns)
            self.grid = None

    def robot(self):
        """The situated evaluator of the spec's robot cases (built once)."""
        if self._robot is None:
            r = self.spec.robot
            if r is None or self.grid is None:
                raise ValueError("this evaluation spec has no robot fitness ([fitness] world = \"grid\")")
            from gpvac.robot.situated import SituatedEvaluator

            self._robot = SituatedEvaluator(r.cases(self.rooms), minutes=r.minutes, noise=r.noise,
                                            early_stop=r.early_stop, stop_window=r.stop_window,
                                            localize=r.localize, guard=r.guard)
        return self._robot

    def fitness(self, batch: EncodedBatch, seed: int = 0, world: str = "grid", cases=None) -> np.ndarray:
        if world not in WORLDS:
            raise ValueError(f"world must be one of {WORLDS}, got {world!r}")
        if cases is not None:
            if world != "robot" or self.spec.robot.objectives != 1:
                raise ValueError("per-case scores are for single-objective robot fitness only")
            r = self.spec.robot
            return self.robot().evaluate(batch, cases).case_scores(r.function, r.bump_penalty)
        if world == "robot":
            r = self.spec.robot
            results = self.robot().evaluate(batch)
            value = np.asarray(results.fitness(r.function, r.bump_penalty), dtype=np.float64)
            if r.objectives == 1:
                return value
            return np.column_stack([value, collisions_per_minute(results)])
        if self.lawn is not None:
            return self.lawn.evaluate(batch)[:, 0].astype(np.float64)
        grid = copy.copy(self.grid)  # a cached evaluator may be shared by threads: never mutate it
        grid.seed = int(seed) & 0xFFFFFFFF
        results = grid.evaluate(batch)
        return np.asarray(results.fitness(self.spec.function, self.spec.bump_penalty), dtype=np.float64)


def collisions_per_minute(results) -> np.ndarray:
    """(n_programs,) collisions per simulated minute of situated results, mean over cases."""
    per_case = results.collisions / results.minutes if results.minutes > 0 else results.collisions
    return np.asarray(per_case, dtype=np.float64).mean(axis=1)


def _derived_seed(*words: int) -> int:
    return int(np.random.SeedSequence([int(w) for w in words]).generate_state(1)[0]) % 1_000_000


#: Memory per fitness case (a start pose of a room): the pose, its packed form, its slot in
#: the evaluator's arrays and fitness tables (bytes); the random-starts guard multiplies by it.
BYTES_PER_CASE = 256


def _check_start_memory(config) -> None:
    from gpvac.inputs import check_memory

    r = config.rooms
    for key, n, count in (("random_starts", r.random_starts, len(room_specs(config, TRAIN))),
                          ("held_out_random_starts", r.held_out_random_starts, len(room_specs(config, HELD_OUT)))):
        check_memory(float(n) * count * BYTES_PER_CASE,
                     f"{config.source}: [rooms] {key} = {n} (x {count} rooms)",
                     "use fewer random starts (each is also one more simulation per program)", ConfigError)


def _with_random_starts(room: Room, n: int, seed: int, which: int, index: int) -> Room:
    if n <= 0:
        return room
    rng = np.random.default_rng([seed, which, index, 7])
    return room.with_starts(tuple(room.starts) + tuple(room.random_starts(n, rng)))


def _load(spec: str) -> Room:
    from gpvac.sim.rooms import load_room

    return load_room(spec)


def _unique_names(rooms: list[Room]) -> list[Room]:
    seen: dict[str, int] = {}
    out = []
    for room in rooms:
        k = seen.get(room.name, 0)
        seen[room.name] = k + 1
        out.append(room if k == 0 else Room(f"{room.name}~{k + 1}", room.grid, room.starts,
                                             room.cell_size, room.source))
    return out


def room_specs(config, which: int) -> list[str]:
    """The room specs of the training (0) or held-out (1) set, generated ones included."""
    r = config.rooms
    listed, count = (r.train, r.generated) if which == TRAIN else (r.held_out, r.held_out_generated)
    kinds = r.generated_kinds or ("home",)
    generated = [f"gen:{kinds[k % len(kinds)]}:{_derived_seed(r.seed, which, k)}" for k in range(count)]
    return list(listed) + generated


class Problem:
    """Training and held-out rooms of a config, and the evaluation spec workers use."""

    def __init__(self, config):
        self.config = config
        fit = config.fitness
        self.kind = config.primitive_set.name
        self.train_rooms: list[Room] = []
        self.held_out_rooms: list[Room] = []
        self._evaluators: dict = {}
        if self.kind == "vacuum":
            r = config.rooms
            _check_start_memory(config)
            for which, n_starts, target in ((TRAIN, r.random_starts, self.train_rooms),
                                            (HELD_OUT, r.held_out_random_starts, self.held_out_rooms)):
                for k, spec in enumerate(room_specs(config, which)):
                    try:
                        room = _load(spec)
                    except (GpvacError, ValueError) as err:
                        part = "train" if which == TRAIN else "held_out"
                        raise ConfigError(f"{config.source}: [rooms] {part}: {err}") from None
                    target.append(_with_random_starts(room, n_starts, r.seed, which, k))
            self.train_rooms = _unique_names(self.train_rooms)
            self.held_out_rooms = _unique_names(self.held_out_rooms)
            robot = None
            if fit.world != "grid":
                robot = RobotSpec(fit.robot_minutes, fit.robot_seeds, fit.robot_starts, fit.robot_noise,
                                  fit.function, fit.robot_bump_penalty, r.seed, fit.robot_early_stop,
                                  fit.robot_early_stop_window, 2 if config.selection.method == "nsga2" else 1,
                                  fit.robot_localize, config.primitive_set.guard)
            self.spec = EvalSpec("vacuum", tuple(PackedRoom.pack(x) for x in self.train_rooms),
                                 fit.budget_factor, fit.sensor_noise, fit.function, fit.bump_penalty,
                                 robot=robot)
        else:
            lawn = config.lawn
            self.spec = EvalSpec("lawnmower", lawn=(lawn.rows, lawn.cols, lawn.max_moves, lawn.max_turns))

    @property
    def n_train_cases(self) -> int:
        return sum(len(r.starts) for r in self.train_rooms)

    def evaluator(self) -> SpecScorer:
        return self.spec.build()

    def report(self, program: Program, seed: int = 0, held_out_runs: dict | None = None) -> dict:
        """Per-room coverage (vacuum) or mowing counts (lawnmower) of one program; the held-out
        rooms' from ``held_out_runs`` (:meth:`room_runs`) when given, so nothing runs twice."""
        if self.kind == "lawnmower":
            from gpvac.sim.evaluate import LawnEvaluator

            lawn = self.config.lawn
            mowed, moves, turns = (int(v) for v in
                                   LawnEvaluator(lawn.rows, lawn.cols, lawn.max_moves, lawn.max_turns)
                                   .evaluate([program])[0])
            return {"lawn": {"rows": lawn.rows, "cols": lawn.cols, "squares": lawn.rows * lawn.cols,
                             "mowed": mowed, "moves": moves, "turns": turns}}
        held_out = (self.room_coverage(program, self.held_out_rooms, seed) if held_out_runs is None
                    else runs_coverage(held_out_runs))
        return {"training": self.room_coverage(program, self.train_rooms, seed), "held_out": held_out}

    def room_coverage(self, program: Program, rooms: Sequence[Room], seed: int = 0) -> dict:
        """{room: {"coverage": mean over its starts, "starts": [...], "bumps": mean}}."""
        return self.room_coverages([program], rooms, seed)[0]

    def room_coverages(self, programs: Sequence[Program], rooms: Sequence[Room], seed: int = 0) -> list[dict]:
        """:meth:`room_coverage` of several programs, scored in one batch (under the spec's
        evaluation parameters, as in training)."""
        from gpvac.sim.evaluate import GridEvaluator, cases_for

        if not rooms:
            return [{} for _ in programs]
        spec = self.spec
        key = (spec.digest, tuple(id(r) for r in rooms), int(seed))
        ev = self._evaluators.get(key)
        if ev is None:  # kept: the end-of-run report scores several programs on the same rooms
            ev = self._evaluators[key] = GridEvaluator(cases_for(rooms), budget_factor=spec.budget_factor,
                                                       noise=spec.noise, seed=seed)
        res = ev.evaluate(encode_programs(list(programs)))
        outs = []
        for cov, bumps in zip(res.coverage, res.bumps):
            out, j = {}, 0
            for room in rooms:
                n = len(room.starts)
                out[room.name] = _room_entry(cov[j:j + n], bumps[j:j + n])
                j += n
            outs.append(out)
        return outs

    def room_runs(self, program: Program, rooms: Sequence[Room], seed: int = 0) -> dict:
        """{room: [RunResult per start]}: every case of ``rooms`` run once with its path
        (:func:`gpvac.sim.evaluate.run_program`), under the spec's evaluation parameters and the
        case seeds :meth:`room_coverages` uses, so the counts are the ones it gives."""
        from gpvac.sim.evaluate import run_program

        spec = self.spec
        out, j = {}, 0
        for room in rooms:
            out[room.name] = [run_program(program, room, k, budget_factor=spec.budget_factor, noise=spec.noise,
                                          seed=seed, case_index=j + k) for k in range(len(room.starts))]
            j += len(room.starts)
        return out


def _room_entry(coverage: np.ndarray, bumps: np.ndarray) -> dict:
    """One room's entry in :meth:`Problem.room_coverage` from its per-start numbers."""
    return {"coverage": round(float(coverage.mean()), 6), "starts": [round(float(v), 6) for v in coverage],
            "bumps": round(float(bumps.mean()), 3)}


def runs_coverage(runs: dict) -> dict:
    """:meth:`Problem.room_coverage` of :meth:`Problem.room_runs`' results."""
    out = {}
    for name, results in runs.items():
        cleaned = np.array([r.cells_cleaned for r in results], dtype=np.int64)
        reachable = np.array([r.reachable_cells for r in results], dtype=np.int64)
        out[name] = _room_entry(cleaned / reachable, np.array([r.bumps for r in results], dtype=np.int64))
    return out


def mean_coverage(per_room: dict) -> float | None:
    """Mean over rooms of their mean coverage (None when there are no rooms)."""
    if not per_room:
        return None
    return float(np.mean([v["coverage"] for v in per_room.values()]))
