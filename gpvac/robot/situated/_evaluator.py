"""SituatedEvaluator: a batch of vacuum programs x situated cases in one call."""

from __future__ import annotations

import copy
from typing import NamedTuple, Sequence

import numpy as np

from gpvac.primitives import Node, Program, check_guard, get_primitive_set
from gpvac.primitives import vacuum as V
from gpvac.primitives.goto_plan import MAP_MARGIN, robot_free_map, robot_map_shape
from gpvac.primitives.encode import EncodedBatch, encode_programs
from gpvac.primitives.vacuum import ROBOT_CELL
from gpvac.robot import _localize_kernel as LK
from gpvac.robot.behaviors import CRUISE, light_point_table, sonar_pose_table
from gpvac.robot.interface import CYCLE
from gpvac.robot.situated import _kernel as KS
from gpvac.robot.situated._cases import SituatedCase, SituatedResults
from gpvac.robot.situated._reference import check_minutes, reference_run, world_options
from gpvac.robot.strategies import MAP_PROGRAM_LOCALIZER
from gpvac.sim.continuous import LIGHT_RANGES, ContinuousWorld

FIELDS = ("coverage", "auc", "collisions", "distance", "actions")
#: The kernels a situated evaluation compiles on a cold numba cache (a robot run's cold start
#: asks their cache index: gpvac.evolve.evaluation.worker_tasks.evaluation_kernels_cached).
SITUATED_KERNELS = (KS.run_program,)
#: The vacuum sets the kernel runs, oldest first (a batch decodes as the first that has its opcodes).
VACUUM_SETS = ("vacuum-1", "vacuum-2", "vacuum-3", "vacuum-4", "vacuum-5", "vacuum-6", "vacuum-7")
PLANNING_OPCODES = np.array(V.GOTO_OPCODES)
KNOWN_OPCODES = {p.opcode for i in VACUUM_SETS for p in get_primitive_set(i).primitives}


def program_params(flow: bool, predict: bool, map_shape, sonar_table, guard: str = "sonar",
                   light_points=None) -> KS.ProgramParams:
    """ProgramBehavior's defaults (``gpvac.robot.strategies.evolved``), its execution (``flow``;
    ``predict`` only with flow), a case's cell maps and the speed guard (``guard``, with
    ``light_points``: the robot's ``behaviors.light_point_table``), as the kernel takes them."""
    check_guard(guard)
    points = np.zeros((8, 2)) if light_points is None else np.ascontiguousarray(light_points, dtype=np.float64)
    return KS.ProgramParams(ROBOT_CELL, CRUISE, int(V.SETTLE_CYCLES), float(V.AHEAD_CLEARANCE),
                            float(V.SIDE_GAP), bool(flow), bool(flow and predict), int(MAP_MARGIN),
                            map_shape, sonar_table, guard == "full", points)


class CaseRecord(NamedTuple):
    """What the kernel takes of one case's world (frozen records; the arrays are the world's)."""

    world: object    # kernels.WorldArrays
    sensors: object  # kernels.SensorParams
    state: np.ndarray  # the world's state vector at the start
    cleaned: np.ndarray  # its vacuumed raster at the start (row 0 south)
    count: int
    nsub: int


class _Prepared:
    """One case's world, built once: its records, the robot's cell maps, the clock."""

    def __init__(self, case, lighting, noise):
        self.case = case
        self.world_options = dict(lighting=lighting, **world_options(noise))
        w = ContinuousWorld(case.room, seed=case.seed, start=case.start, **self.world_options)
        self.world = w
        self.record = CaseRecord(w.arrays(), w.sensors(), w.state_vector, w.cleaned_fine, w.cleaned_count,
                                 w.substeps(CYCLE))
        self.odometry_error = w.odometry_error
        self.wheel_base = w.body.wheel_base
        self.sonar_table = sonar_pose_table(w.body.sonar_poses)
        self.light_points = light_point_table(w.body.radius, w.sensors().light_range)
        cell = ROBOT_CELL
        self.map_shape = np.array(robot_map_shape(case.room, cell, MAP_MARGIN), dtype=np.int64)
        # goto_uncleaned's map of cells it may not enter (ProgramBehavior's GridMaps.obstacle)
        self.plan_obst = (~robot_free_map(case.room, cell, MAP_MARGIN)).astype(np.uint8).ravel()
        self.n_sonar = len(self.sonar_table)
        self.cone = LK.loc_cone(0.0, w.body.sonar_poses)  # the continuous world's sonar: single rays
        self._clock = None
        self._loc_map = None
        self._off = None

    def corrector(self, params: LK.LocParams | None) -> KS.Corrector:
        """A fresh pose corrector for one run with ``params`` (None: off), on this room's map."""
        if params is None:  # off: nothing is touched, so one record serves every run
            if self._off is None:
                self._off = KS.Corrector(False, _LOC_DEFAULT, _NO_MAP, LK.loc_state(self.n_sonar, _LOC_DEFAULT),
                                         self.cone, _no_log(self.n_sonar))
            return self._off
        if self._loc_map is None or self._loc_map[0] != params.scan:  # built once per room (and scan)
            self._loc_map = (params.scan, LK.loc_map(self.case.room, params.scan))
        return KS.Corrector(True, params, self._loc_map[1], LK.loc_state(self.n_sonar, params), self.cone,
                            np.zeros((LK.log_rows(self.n_sonar), 3)))

    @property
    def cleaned0(self) -> np.ndarray:
        return self.record.cleaned

    def clock(self, minutes, saturated: bool = False, window: int = 0) -> KS.Clock:
        """Robot time per cycle as SimRobot gives it, the number of cycles the loop runs, and
        the early stop (:data:`~gpvac.robot.situated._steps.Clock`)."""
        key = (minutes, saturated, window)
        if self._clock is None or self._clock[0] != key:
            duration = minutes * 60.0
            n = 0
            while round(n * CYCLE, 9) < duration - 1e-9:
                n += 1
            times = np.array([round(c * CYCLE, 9) for c in range(n + 1)])
            self._clock = (key, KS.Clock(times, n, self.record.nsub, CYCLE, bool(saturated), int(window)))
        return self._clock[1]

    def params(self, flow: bool, predict: bool, guard: str = "sonar") -> KS.ProgramParams:
        return program_params(flow, predict, self.map_shape, self.sonar_table, guard, self.light_points)

    def generators(self):
        """The odometry vector and the generators, drawn exactly as SimRobot and program_strategy do."""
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


#: The pose corrector's settings the kernel runs for a program (``gpvac simulate``'s, see
#: ``strategies.program_localizer_settings``): the defaults, and those of programs that plan on
#: the map (``goto_uncleaned``). Every situated case has a room, so position is on.
_LOC_DEFAULT = LK.corrector_params(True)
_LOC_MAP_PROGRAM = LK.corrector_params(True, **MAP_PROGRAM_LOCALIZER)
_NO_MAP = LK.loc_map(None, False)


def _no_log(n_sonar: int) -> np.ndarray:
    return np.zeros((LK.log_rows(n_sonar), 3))


def _run(prep: _Prepared, codes, ends, root, clock, params, out, loc=None) -> None:
    """One program on one case; ``loc`` the corrector's settings (None: none)."""
    odo, odo_rng, sonar_rng, esc_rng, turn_rng = prep.generators()
    rec = prep.record
    start = KS.StartState(rec.state, rec.cleaned.copy(), rec.count, odo)
    KS.run_program(codes, ends, root, rec.world, rec.sensors, start, clock, params,
                   KS.Generators(odo_rng, sonar_rng, esc_rng, turn_rng), prep.plan_obst.copy(), prep.corrector(loc),
                   out)


#: Early stop per case (``SituatedEvaluator(early_stop=...)``): none; once the case's
#: reachable floor is all vacuumed (exact: the coverage and its curve are those of the full
#: run); or that, or once ``stop_window`` seconds have vacuumed no new floor (the rest of the
#: curve filled in as if the coverage held: an approximation).
EARLY_STOPS = ("off", "saturated", "window")


def check_early_stop(early_stop: str, stop_window: float, minutes: float) -> tuple[bool, int]:
    """(stop at saturation, window in cycles) for the evaluator; ValueError names the fix."""
    if early_stop not in EARLY_STOPS:
        raise ValueError(f"early_stop must be one of {', '.join(map(repr, EARLY_STOPS))}, got {early_stop!r}")
    if early_stop != "window":
        return early_stop == "saturated", 0
    stop_window = float(stop_window)
    if not (stop_window > 0 and stop_window <= minutes * 60.0):
        raise ValueError(f"the early-stop window must be more than 0 s and at most the case's "
                         f"{minutes * 60.0:g} s, got {stop_window!r}")
    return True, max(1, int(round(stop_window / CYCLE)))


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

    ``early_stop`` (:data:`EARLY_STOPS`) ends a case early: ``"saturated"`` once all its
    floor is vacuumed (coverage and curve exact; ``collisions``, ``distance`` and ``actions``
    are then those at the stop), ``"window"`` also after ``stop_window`` seconds with no new
    floor (approximate). ``localize`` runs the sonar-line pose corrector inside the kernel, with
    the settings ``gpvac simulate`` gives each program (``MAP_PROGRAM_LOCALIZER`` for one
    that plans on the map, else the defaults): the twin of a SimRobot run with the corrector
    on. It is False by default (see the package docstring). ``flow`` is
    ``ProgramBehavior``'s execution (True: continuous forwards, no settle before a macro
    that needs no sonar; False: stop-and-go), ``predict`` its look-ahead (the next sensors
    read half a cell before a drive ends, for its end point). ``guard`` is the speed guard
    (``"sonar"`` or ``"full"``, see ``strategies.evolved.program_guard``); None (default) runs
    each program under its primitive set's own (an encoded batch, which has no set, under
    ``"sonar"``).
    """

    def __init__(self, cases: Sequence[SituatedCase], minutes: float = 10.0, lighting: str = "standard",
                 noise: bool = True, localize: bool = False, flow: bool = True, predict: bool = True,
                 early_stop: str = "off", stop_window: float = 60.0, guard: str | None = None):
        self.cases = list(cases)
        self.guard = None if guard is None else check_guard(guard)
        if not self.cases:
            raise ValueError("SituatedEvaluator needs at least one case")
        self.minutes = check_minutes(minutes)
        if lighting not in LIGHT_RANGES:
            raise ValueError(f"lighting must be one of {', '.join(map(repr, LIGHT_RANGES))}, got {lighting!r}")
        self.lighting = lighting
        self.noise = bool(noise)
        self.localize = bool(localize)
        self.flow = bool(flow)
        self.predict = bool(predict)
        self.early_stop = early_stop
        self._stop = check_early_stop(early_stop, stop_window, self.minutes)
        self.stop_window = float(stop_window)
        self._prepared = None

    def __getstate__(self):
        d = dict(self.__dict__)
        d["_prepared"] = None  # rebuilt lazily in each worker
        return d

    @property
    def prepared(self) -> list:
        """Each case's world and records, built on first use (and again in each worker)."""
        if self._prepared is None:
            self._prepared = [_Prepared(case, self.lighting, self.noise) for case in self.cases]
        return self._prepared

    def for_minutes(self, minutes: float) -> SituatedEvaluator:
        """The same evaluator for ``minutes`` simulated minutes, sharing the prepared cases (a
        room's rasters and maps, the costly part of a short run, are built once)."""
        other = copy.copy(self)
        other.minutes = check_minutes(minutes)
        other._stop = check_early_stop(self.early_stop, self.stop_window, other.minutes)
        other._prepared = self.prepared
        return other

    @property
    def n_cases(self) -> int:
        return len(self.cases)

    def evaluate(self, programs, cases: Sequence[int] | None = None) -> SituatedResults:
        """Every program on every case (or on the cases of index ``cases``, in that order):
        arrays (n_programs, n_cases). A case's results do not depend on which others run."""
        if not isinstance(programs, EncodedBatch):
            programs = list(programs)
        guards = self._guards(programs)
        batch = programs if isinstance(programs, EncodedBatch) else encode_programs(programs)
        self._check_codes(batch)
        which = range(self.n_cases) if cases is None else [int(j) for j in cases]
        if any(not 0 <= j < self.n_cases for j in which):
            raise ValueError(f"case indices must be in 0..{self.n_cases - 1}, got {list(cases)!r}")
        n, m = batch.n_programs, len(which)
        res = np.zeros((n, m, KS.N_RESULTS))
        codes = batch.codes.astype(np.int64)
        ends = batch.ends.astype(np.int64)
        locs = [None] * n
        if self.localize:  # gpvac simulate's corrector for each program (strategies.program_localizer_settings)
            locs = [_LOC_MAP_PROGRAM if np.isin(codes[batch.offsets[i]:batch.offsets[i + 1]], PLANNING_OPCODES).any()
                    else _LOC_DEFAULT for i in range(n)]
        prepared = self.prepared
        for j, case in enumerate(which):
            prep = prepared[case]
            params = {g: prep.params(self.flow, self.predict, g) for g in set(guards)}
            clock = prep.clock(self.minutes, *self._stop)
            for i in range(n):
                _run(prep, codes, ends, int(batch.offsets[i]), clock, params[guards[i]], res[i, j], locs[i])
        return SituatedResults(coverage=res[:, :, KS.R_COVERAGE], auc=res[:, :, KS.R_AUC],
                               collisions=res[:, :, KS.R_COLLISIONS].astype(np.int64),
                               distance=res[:, :, KS.R_DISTANCE],
                               actions=res[:, :, KS.R_ACTIONS].astype(np.int64), minutes=self.minutes,
                               cycles=res[:, :, KS.R_CYCLES].astype(np.int64))

    def _guards(self, programs) -> list[str]:
        """Each program's guard: the evaluator's, else its set's (an encoded batch has none:
        ``"sonar"``)."""
        if isinstance(programs, EncodedBatch):
            return [self.guard or "sonar"] * programs.n_programs
        return [self.guard or p.pset.guard for p in programs]

    def _check_codes(self, batch: EncodedBatch) -> None:
        bad = sorted(set(np.unique(batch.codes).tolist()) - KNOWN_OPCODES)
        if bad:
            raise ValueError(f"the situated kernel runs vacuum programs only; unknown opcodes {bad}")

    def evaluate_reference(self, programs) -> SituatedResults:
        """The same, through the Python twin (slow; what the kernel is tested against)."""
        if not isinstance(programs, EncodedBatch):
            programs = list(programs)
        guards = self._guards(programs)  # before decoding: a batch decodes as vacuum-1..4
        if isinstance(programs, EncodedBatch):
            programs = decode_batch(programs)
        n, m = len(programs), self.n_cases
        out = {f: np.zeros((n, m), dtype=np.int64 if f in ("collisions", "actions") else float) for f in FIELDS}
        for i, prog in enumerate(programs):
            for j, case in enumerate(self.cases):
                r = reference_run(prog, case, self.minutes, lighting=self.lighting, noise=self.noise,
                                  localize=self.localize, flow=self.flow, predict=self.predict, guard=guards[i])
                for f in FIELDS:
                    out[f][i, j] = r[f]
        return SituatedResults(minutes=self.minutes, **out)
