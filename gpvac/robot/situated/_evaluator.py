"""SituatedEvaluator: a batch of vacuum programs x situated cases in one call."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from gpvac.primitives import Node, Program, get_primitive_set
from gpvac.primitives import vacuum as V
from gpvac.primitives.goto_plan import MAP_MARGIN, robot_free_map, robot_map_shape
from gpvac.primitives.encode import EncodedBatch, encode_programs
from gpvac.sim.continuous import LIGHT_RANGES
from gpvac.robot.situated._cases import SituatedCase, SituatedResults
from gpvac.robot.situated._reference import check_minutes, reference_run, world_options
from gpvac.sim.continuous import kernels as KW
from gpvac.robot.situated import _kernel as KS

FIELDS = ("coverage", "auc", "collisions", "distance", "actions")
#: The vacuum sets the kernel runs, oldest first (a batch decodes as the first that has its opcodes).
VACUUM_SETS = ("vacuum-1", "vacuum-2", "vacuum-3", "vacuum-4")
KNOWN_OPCODES = {p.opcode for p in get_primitive_set(VACUUM_SETS[-1]).primitives}
#: ProgramBehavior's defaults, in the kernel's parameter order (cell, speed, settle, ahead, side,
#: flow: 0 stop-and-go, 1 flow, 2 flow with predict)
PROGRAM_PARAMS = (V.ROBOT_CELL, 0.30, V.SETTLE_CYCLES, V.AHEAD_CLEARANCE, V.SIDE_GAP, 2)


class _Prepared:
    """One case's world, built once: rasters, start, body vectors, sensor tables."""

    def __init__(self, case, lighting, noise):
        from gpvac.robot.behaviors import sonar_pose_table
        from gpvac.sim.continuous import ContinuousWorld
        from gpvac.sim.continuous.world import MAX_SUBSTEP

        w = ContinuousWorld(case.room, seed=case.seed, start=case.start, lighting=lighting,
                            **world_options(noise))
        self.case = case
        self.world = w
        m = w._map
        self.occ, self.floor, self.res, self.floor_cells = m.occ, m.floor, w.resolution, m.floor_cells
        self.safe = KW.safe_raster(m.occ, w.resolution, w.body.radius)
        self.occp = KW.pad_raster(m.occ)
        self.rows = KW.row_counts(m.occ)
        self.cleaned0 = w._cleaned.copy()
        self.count0 = int(w._cleaned_count)
        s = w._state
        self.start = np.array([s[0], s[1], s[2]])
        self.body = w._body_vec
        b = w.body
        self.odometry_error = w.odometry_error
        self.wheel_base = b.wheel_base
        self.sonar_poses = w._sonar_poses
        self.sonar_table = sonar_pose_table(b.sonar_poses)
        self.light_poses = w._light_poses
        self.sonar_max = b.sonar_max_range
        self.sonar_min_rel = b.sonar_min_reliable
        self.sonar_noise = w.sonar_noise
        self.light_range = w.light_range
        self.dt = 0.1
        self.nsub = max(1, int(math.ceil(self.dt / MAX_SUBSTEP - 1e-9)))
        cell = PROGRAM_PARAMS[0]
        self.map_shape = np.array(robot_map_shape(case.room, cell, MAP_MARGIN), dtype=np.int64)
        # goto_uncleaned's map of cells it may not enter (ProgramBehavior's GridMaps.obstacle)
        self.plan_obst = (~robot_free_map(case.room, cell, MAP_MARGIN)).astype(np.uint8).ravel()
        self._times = None

    def times(self, minutes):
        """Robot time per cycle as SimRobot gives it, and the number of cycles the loop runs."""
        if self._times is None or self._times[0] != minutes:
            duration = minutes * 60.0
            n = 0
            while round(n * 0.1, 9) < duration - 1e-9:
                n += 1
            self._times = (minutes, np.array([round(c * 0.1, 9) for c in range(n + 1)]), n)
        return self._times[1], self._times[2]

    def generators(self):
        """The world's and Escape's generators, drawn exactly as SimRobot and program_strategy do."""
        seed = self.case.seed
        odo_seq, sonar_seq = np.random.SeedSequence(seed).spawn(2)
        odo_rng = np.random.default_rng(odo_seq)
        sonar_rng = np.random.default_rng(sonar_seq)
        scale_sd, random_sd, heading_sd = self.odometry_error
        e, hd = odo_rng.standard_normal(2) * (scale_sd, heading_sd)
        half = hd * self.wheel_base / 2
        odo = np.array([(1 + e) * (1 - half), (1 + e) * (1 + half), random_sd])
        esc_rng = np.random.default_rng(np.random.SeedSequence([seed, 0xE5]))
        return odo, odo_rng, sonar_rng, esc_rng, V.turn_random_generator(seed)


def _prepare(case, lighting, noise) -> _Prepared:
    return _Prepared(case, lighting, noise)


def _run(prep: _Prepared, codes, ends, root, minutes, params, out) -> None:
    times, n = prep.times(minutes)
    odo, odo_rng, sonar_rng, esc_rng, turn_rng = prep.generators()
    KS.run_program(codes, ends, root, prep.occ, prep.occp, prep.safe, prep.rows, prep.floor, prep.res, prep.cleaned0.copy(), prep.count0,
                   prep.floor_cells, prep.start, prep.body, odo, prep.sonar_poses, prep.sonar_table,
                   prep.light_poses, prep.sonar_max, prep.sonar_min_rel, prep.sonar_noise,
                   prep.light_range, times, n, prep.nsub, prep.dt, params, prep.map_shape, MAP_MARGIN,
                   odo_rng, sonar_rng, esc_rng, turn_rng, prep.plan_obst.copy(), out)


def decode_batch(batch: EncodedBatch, pset_id: str | None = None) -> list[Program]:
    """The programs of an encoded batch, as Program objects of ``pset_id`` (default: the
    oldest vacuum set that has all the batch's opcodes)."""
    if pset_id is None:
        used = set(np.unique(batch.codes).tolist())
        pset_id = next((i for i in VACUUM_SETS if used <= {p.opcode for p in get_primitive_set(i).primitives}),
                       VACUUM_SETS[-1])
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
    dead-reckoning correction (see the package docstring for what that costs); with True,
    ``evaluate`` runs the Python twin with the localizer (slow). ``flow`` is
    ``ProgramBehavior``'s execution (True: continuous forwards, no settle before a macro
    that needs no sonar; False: stop-and-go), ``predict`` its look-ahead (the next sensors
    read half a cell before a drive ends, for its end point).
    """

    def __init__(self, cases: Sequence[SituatedCase], minutes: float = 10.0, lighting: str = "standard",
                 noise: bool = True, localize: bool = False, flow: bool = True, predict: bool = True):
        self.cases = list(cases)
        if not self.cases:
            raise ValueError("SituatedEvaluator needs at least one case")
        self.minutes = check_minutes(minutes)
        if lighting not in LIGHT_RANGES:
            raise ValueError(f"lighting must be one of {', '.join(map(repr, LIGHT_RANGES))}, got {lighting!r}")
        self.lighting = lighting
        self.noise = bool(noise)
        self.localize = bool(localize)
        self.flow = bool(flow)
        self.params = np.array(PROGRAM_PARAMS, dtype=float)
        self.predict = bool(predict)
        self.params[KS.P_FLOW] = (2.0 if self.predict else 1.0) if self.flow else 0.0
        self._prepared = None

    def __getstate__(self):
        d = dict(self.__dict__)
        d["_prepared"] = None  # rebuilt lazily in each worker
        return d

    @property
    def n_cases(self) -> int:
        return len(self.cases)

    def evaluate(self, programs) -> SituatedResults:
        """Every program on every case: arrays (n_programs, n_cases)."""
        if self.localize:
            return self.evaluate_reference(programs)
        batch = programs if isinstance(programs, EncodedBatch) else encode_programs(list(programs))
        self._check_codes(batch)
        if self._prepared is None:
            self._prepared = [_prepare(case, self.lighting, self.noise) for case in self.cases]
        n, m = batch.n_programs, self.n_cases
        res = np.zeros((n, m, KS.N_RESULTS))
        codes = batch.codes.astype(np.int64)
        ends = batch.ends.astype(np.int64)
        for j, prep in enumerate(self._prepared):
            for i in range(n):
                _run(prep, codes, ends, int(batch.offsets[i]), self.minutes, self.params, res[i, j])
        return SituatedResults(coverage=res[:, :, KS.R_COVERAGE], auc=res[:, :, KS.R_AUC],
                               collisions=res[:, :, KS.R_COLLISIONS].astype(np.int64),
                               distance=res[:, :, KS.R_DISTANCE],
                               actions=res[:, :, KS.R_ACTIONS].astype(np.int64), minutes=self.minutes)

    def _check_codes(self, batch: EncodedBatch) -> None:
        bad = sorted(set(np.unique(batch.codes).tolist()) - KNOWN_OPCODES)
        if bad:
            raise ValueError(f"the situated kernel runs vacuum programs only; unknown opcodes {bad}")

    def evaluate_reference(self, programs) -> SituatedResults:
        """The same, through the Python twin (slow; what the kernel is tested against)."""
        if isinstance(programs, EncodedBatch):
            programs = decode_batch(programs)
        programs = list(programs)
        n, m = len(programs), self.n_cases
        out = {f: np.zeros((n, m), dtype=np.int64 if f in ("collisions", "actions") else float) for f in FIELDS}
        for i, prog in enumerate(programs):
            for j, case in enumerate(self.cases):
                r = reference_run(prog, case, self.minutes, lighting=self.lighting, noise=self.noise,
                                  localize=self.localize, flow=self.flow, predict=self.predict)
                for f in FIELDS:
                    out[f][i, j] = r[f]
        return SituatedResults(minutes=self.minutes, **out)
