"""Whole runs: ``evolve`` a config into a run folder, ``resume`` a run folder.

Strategy: ask -> evaluate (pool) -> tell, one generation at a time; after every generation
``logbook.csv`` is rewritten, and every ``checkpoint.every`` generations (and at the end) a
checkpoint is written atomically. Ctrl-C writes a checkpoint of the last finished generation
and says how to resume. At the end the folder gets ``best.json``, ``fitness.png`` and route
pictures, and the comparison table is printed.

The run folder holds one run: ``config.toml`` (the resolved config) decides which. Starting a
run with the same result-deciding settings in it starts it afresh (the same seed gives the
same run); a different run is refused unless ``force``.
"""

from __future__ import annotations

import sys
import time
import warnings
from pathlib import Path
from typing import Callable, Iterable

from gpvac import __version__
from gpvac.configfile import flat_keys
from gpvac.errors import CheckpointError, ConfigError, ProgramError
from gpvac.evolve.run import manifest as _runfiles, report, verify as _verify
from gpvac.evolve.run.lock import run_lock
from gpvac.evolve.run.state import RunOutcome
from gpvac.evolve.run.progress import Progress
from gpvac.evolve.run.warmup import warm_variation
from gpvac.evolve.run.checkpoint import list_checkpoints, readable_checkpoints, save_checkpoint, write_atomic
from gpvac.evolve.config.run_config import EvolveConfig, config_from_dict, default_run_dir, load_config
from gpvac.evolve.run.evolver import Evolver
from gpvac.evolve.run.front import FRONT_FILES, write_front
from gpvac.evolve.evaluation.worker_processes import start_config_workers, stop_workers
from gpvac.evolve.evaluation.pool import EvaluationPool
from gpvac.evolve.evaluation.problem import Problem
from gpvac.evolve.evaluation.racing import RacedFitness, Racer, race_threshold
from gpvac.outputs import make_folder
from gpvac.primitives import parse_program

CONFIG_FILE = "config.toml"
OUTPUT_FILES = ("logbook.csv", "best.json", "fitness.png", CONFIG_FILE)


#: Seconds per phase of a generation, summed over generations 1.. (``RunOutcome.phases``):
#: variation (ask: selection, variation, encoding and describing the new trees), encode (the
#: encoded batch cut into chunks and sent to the workers), bookkeeping
#: (writing the previous generation's files, overlapped with evaluation), evaluation (the
#: rest of the wait for the workers), tell (statistics, hall of fame).
PHASES = ("variation", "encode", "bookkeeping", "evaluation", "tell")


def config_differences(a: EvolveConfig, b: EvolveConfig) -> list[str]:
    """``key: a -> b`` for every result-deciding key that differs."""
    fa, fb = flat_keys(a.identity()), flat_keys(b.identity())
    return [f"{k}: {fa.get(k)!r} -> {fb.get(k)!r}" for k in sorted(set(fa) | set(fb)) if fa.get(k) != fb.get(k)]


def _clear_run_files(run_dir: Path) -> None:
    """Remove what earlier runs wrote here, and only that (see gpvac.evolve.run.manifest)."""
    _runfiles.clear(run_dir)


def run_file_names(problem: Problem | None) -> list[str]:
    """The files a run of ``problem`` writes besides its checkpoints."""
    rooms = problem.held_out_rooms if problem is not None and problem.kind == "vacuum" else ()
    front = FRONT_FILES if problem is not None and problem.config.selection.method == "nsga2" else ()
    return [*OUTPUT_FILES, *(f"best_{report._safe(room.name)}.png" for room in rooms), *front]


def _record_run_files(run_dir: Path, problem: Problem) -> None:
    """Record, before writing any, the names of the files this run will write."""
    _runfiles.record(run_dir, run_file_names(problem))


def prepare_run_dir(config: EvolveConfig, run_dir: Path, force: bool = False,
                    problem: Problem | None = None) -> int | None:
    """Make ``run_dir`` ready for a fresh run of ``config``; refuse to overwrite another run,
    and (even with ``force``) any file there that gpvac did not write.

    Returns the newest checkpointed generation of the run it replaces (None if none)."""
    run_dir = Path(run_dir)
    if run_dir.exists() and not run_dir.is_dir():
        raise ConfigError(f"{run_dir}: exists and is not a folder")
    if run_dir.is_dir():
        _runfiles.check_config_is_ours(run_dir)
        _runfiles.check_replaceable(run_dir, run_file_names(problem))
        saved = run_dir / CONFIG_FILE
        holds_run = saved.is_file() or bool(list_checkpoints(run_dir))
        if holds_run and not force:
            try:
                other = load_config(saved)
                diff = config_differences(other, config)
            except (ConfigError, ProgramError) as err:
                diff = [f"its {CONFIG_FILE} does not load ({err})"]
            if diff:
                raise ConfigError(
                    f"{run_dir} holds a different run ({'; '.join(diff[:6])}"
                    f"{'; ...' if len(diff) > 6 else ''}). Use --force to overwrite it, give this run "
                    f"another name (--set run.name=NAME) or folder (--out DIR), or continue the old one "
                    f"with `gpvac resume {run_dir}`")
        if holds_run:
            found = list_checkpoints(run_dir)
            replaced = int(found[0].stem.split("-")[1]) if found else None
            _clear_run_files(run_dir)
            return replaced
    make_folder(run_dir, "run folder")
    return None


def write_config(run_dir: Path, config: EvolveConfig, note: str = "") -> None:
    header = (f"Resolved config of run {config.run.name!r}, written by gpvac {__version__}.\n"
              f"From: {config.source}" + (f"\n{note}" if note else "") +
              "\nStart it again with: gpvac evolve THIS_FILE --force")
    write_atomic(Path(run_dir) / CONFIG_FILE, config.toml_text(header))


def _start_workers(config: EvolveConfig):
    return start_config_workers(config)


def _echo(quiet: bool) -> Callable[[str], None]:
    return (lambda _msg: None) if quiet else (lambda msg: print(msg, flush=True))


def _is_interrupt(err: BaseException) -> bool:
    """Ctrl-C (or SIGTERM, which ``gpvac evolve`` turns into it): a KeyboardInterrupt, or the
    SystemError that a numba-compiled call raises when the interrupt lands in Python code it
    calls back into (its unpickling of constants), with the interrupt as its cause."""
    while err is not None:
        if isinstance(err, KeyboardInterrupt):
            return True
        err = err.__cause__ or err.__context__
    return False


def evolve(config: EvolveConfig, run_dir: str | Path | None = None, *, force: bool = False,
           quiet: bool = False, overrides: Iterable[str] = (), progress_bar: bool | None = None) -> RunOutcome:
    """Run ``config`` from generation 0 into ``run_dir`` (default ``<output>/<name>``)."""
    run_dir = Path(run_dir) if run_dir is not None else default_run_dir(config)
    started = _start_workers(config)  # they start while the rooms load and generation 0 is bred
    try:
        problem = Problem(config)  # room errors surface before anything is written
        if run_dir.exists() and not run_dir.is_dir():
            raise ConfigError(f"{run_dir}: exists and is not a folder")
        make_folder(run_dir, "run folder")
        with run_lock(run_dir):
            replaced = prepare_run_dir(config, run_dir, force, problem)
            if replaced is not None:
                _echo(quiet)(f"note: {run_dir} held a run up to generation {replaced}; starting afresh "
                             f"(`gpvac resume {run_dir}` continues a run instead)")
            _record_run_files(run_dir, problem)
            overrides = list(overrides)
            write_config(run_dir, config, f"Overrides: {' '.join(overrides)}" if overrides else "")
            return _drive(Evolver(config), config, problem, run_dir, quiet, progress_bar)
    except BaseException:
        stop_workers(started)  # a refused or failed run does not wait for them to load
        raise


def _checkpoint_config(ck, run_dir: Path) -> EvolveConfig:
    try:
        config = config_from_dict(ck.config, source=str(ck.path))
    except ConfigError as err:
        raise CheckpointError(f"{ck.path}: its config no longer loads in gpvac {__version__}: {err}") from None
    if config.primitive_set.id != ck.primitive_set:
        raise CheckpointError(f"{ck.path}: written for primitive set {ck.primitive_set}, but its config "
                              f"now resolves to {config.primitive_set.id}; resume it with the gpvac version "
                              f"that wrote it ({ck.gpvac_version or 'unknown'})")
    saved = Path(run_dir) / CONFIG_FILE
    if saved.is_file():
        try:
            local = load_config(saved)
        except (ConfigError, ProgramError) as err:
            raise CheckpointError(f"{saved}: does not load ({err}); fix it or delete it to resume from "
                                  f"the checkpoint's own config") from None
        diff = config_differences(config, local)
        if diff:
            raise CheckpointError(
                f"cannot resume {run_dir}: {CONFIG_FILE} differs from checkpoint {ck.path.name} in "
                f"{'; '.join(diff[:6])}. A resumed run must keep the primitive set and every other "
                f"result-deciding setting; start a new run for the new settings (gpvac evolve {saved} --force)")
        # settings that do not change results (workers, checkpoint interval) come from config.toml
        data = config.to_dict()
        local_data = local.to_dict()
        data["parallel"], data["checkpoint"] = local_data["parallel"], local_data["checkpoint"]
        config = config_from_dict(data, source=str(saved))
    return config


def _resume_overrides(config: EvolveConfig, overrides: Iterable[str]) -> EvolveConfig:
    """``--set`` on resume: only keys that do not change results (workers, checkpoints)."""
    from gpvac.evolve.config.run_config import parse_override

    for text in overrides:
        changed = config_from_dict(config.to_dict(), config.source, [text])  # unknown keys, bad values
        section, name, _ = parse_override(text)
        if section in ("parallel", "checkpoint") or (section, name) == ("rooms", "held_out_robot_minutes"):
            config = changed
            continue
        current = config.to_dict().get(section, {}).get(name)
        shown = f" (this run has {section}.{name} = {current!r})" if current is not None else ""
        raise ConfigError(f"--set {text}: cannot change {section}.{name} when resuming: it decides the "
                          f"run's results{shown}. Only [parallel] and [checkpoint] keys change on "
                          f"resume (--generations extends a run); for new settings start a new run: "
                          f"gpvac evolve CONFIG --set {text} --set run.name=NEW_NAME")
    return config


def resume(run_dir: str | Path, *, generations: int | None = None, workers: int | None = None,
           quiet: bool = False, progress_bar: bool | None = None,
           overrides: Iterable[str] = ()) -> RunOutcome:
    """Continue a run from its newest valid checkpoint (to ``generations`` if given).

    A checkpoint is valid when it reads, its random states and programs load, and its
    programs re-score to the fitness it records (:mod:`gpvac.evolve.run.verify`); an invalid one
    is skipped with a warning for the next older. Only one process at a time works on a run
    folder (:mod:`gpvac.evolve.run.lock`). ``overrides`` (``--set``) may change only keys that do
    not decide results."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise CheckpointError(f"{run_dir}: no such run folder")
    if not list_checkpoints(run_dir):  # before the lock: a folder that is no run gets no file
        raise CheckpointError(f"{run_dir}: no checkpoint-*.json here; is it a run folder "
                              f"(checkpoints/<run name>)?")
    with run_lock(run_dir):
        overrides = list(overrides)
        ck, config, problem, evolver = _valid_checkpoint(run_dir, generations, workers, overrides)
        _runfiles.check_replaceable(run_dir, run_file_names(problem))
        note = [f"resume --set {' --set '.join(overrides)}"] if overrides else []
        if generations is not None:
            note.append(f"resume --generations {generations}")
        _record_run_files(run_dir, problem)
        if note:
            write_config(run_dir, config, "; ".join(note))
        _echo(quiet)(f"resuming {run_dir} after generation {ck.state.generation} ({ck.path.name})")
        return _drive(evolver, config, problem, run_dir, quiet, progress_bar)


def _resume_config(ck, run_dir: Path, generations: int | None, workers: int | None,
                   overrides: list[str] = ()):
    config = _checkpoint_config(ck, run_dir)
    config = _resume_overrides(config, overrides)
    if generations is not None:
        if generations < ck.state.generation:
            raise ConfigError(f"--generations {generations}: the run already reached generation "
                              f"{ck.state.generation}")
        config = config.replace("run", generations=generations)
    if workers is not None:
        config = config.replace("parallel", workers=workers)
    started = _start_workers(config)
    try:
        problem = Problem(config)
        if problem.spec.digest != ck.problem_digest:
            raise CheckpointError(f"cannot resume {run_dir}: its rooms are not the ones the checkpoint was "
                                  f"evolved on (a room file or the room generator changed)")
    except BaseException:
        stop_workers(started)
        raise
    return config, problem


def _valid_checkpoint(run_dir: Path, generations: int | None, workers: int | None,
                      overrides: list[str] = ()):
    """(checkpoint, config, problem, evolver) of the newest checkpoint that proves valid."""
    problems: list[str] = []
    for ck in readable_checkpoints(run_dir, problems):
        path = ck.path
        config, problem = _resume_config(ck, run_dir, generations, workers, overrides)  # folder-wide: no fallback
        try:
            _verify.check_shape(ck, config)
            evolver = Evolver(config, ck.state)
            par = config.parallel
            with EvaluationPool(problem.spec, par.workers, par.backend, par.address) as pool:
                _verify.check_fitness(ck, evolver, pool, config)
        except CheckpointError as err:
            message = str(err) if str(path) in str(err) else f"{path}: {err}"
            warnings.warn(f"skipping {message}; trying an older checkpoint", RuntimeWarning, stacklevel=3)
            problems.append(message)
            continue
        return ck, config, problem, evolver
    raise CheckpointError(f"{run_dir}: no valid checkpoint: " + "; ".join(problems))


def _save(run_dir: Path, evolver: Evolver, config: EvolveConfig, problem: Problem) -> Path:
    return save_checkpoint(run_dir, evolver.state, config, problem.spec.digest, keep=config.checkpoint.keep)


def _drive(evolver: Evolver, config: EvolveConfig, problem: Problem, run_dir: Path, quiet: bool,
           progress_bar: bool | None) -> RunOutcome:
    """The generation loop. The files of generation g (logbook.csv, its checkpoint) are written
    while the workers evaluate generation g + 1, so bookkeeping costs no generation time."""
    echo = _echo(quiet)
    progress = Progress(config.run.generations, evolver.generation + 1, quiet=quiet, bar=progress_bar)
    every = config.checkpoint.every
    saved = {"gen": evolver.generation}
    phases = dict.fromkeys(PHASES, 0.0)
    phases["bookkeeping_exposed"] = 0.0
    phases["generations"] = 0
    par = config.parallel

    def write_files():
        report.write_logbook_csv(run_dir / "logbook.csv", evolver.logbook)
        gen = evolver.generation
        if gen != saved["gen"] and (gen % every == 0 or evolver.done):
            _save(run_dir, evolver, config, problem)
            saved["gen"] = gen

    files_due = False
    first = True
    racer = Racer(problem.spec.robot.n_cases(problem.train_rooms)) if config.fitness.robot_racing else None
    try:
        with EvaluationPool(problem.spec, par.workers, par.backend, par.address) as pool:
            while not evolver.done:
                t0 = time.perf_counter()
                programs = evolver.ask()
                t1 = time.perf_counter()
                if racer is not None:  # two rounds through the pool (the files are written between)
                    threshold = race_threshold(evolver.previous_fitness(), config.fitness.robot_racing_keep)
                    pending = RacedFitness(racer, pool, programs, evolver.pending_texts, threshold)
                else:
                    pending = pool.submit(programs, evolver.eval_seed, evolver.pending_world)
                t2 = time.perf_counter()
                if first and pool.cold_start:  # the workers compile the evaluation; we, the variation
                    pool.warm_report(robot=config.rooms.held_out_robot_minutes > 0)
                    warm_variation(config)
                if files_due:  # the previous generation's files, while the workers evaluate
                    write_files()
                    files_due = False
                t3 = time.perf_counter()
                fitness = pending.result()
                t4 = time.perf_counter()
                row = evolver.tell(fitness)
                if row is None:  # staged: the grid is told, the robot stage comes next
                    continue
                files_due = True
                t5 = time.perf_counter()
                if not first:  # the first generation of a drive also starts the workers
                    for name, dt in zip(PHASES, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4)):
                        phases[name] += dt
                    if t4 - t3 < 2e-4:  # fitness was ready before the files were: count them as exposed
                        phases["bookkeeping_exposed"] += t3 - t2
                    phases["generations"] += 1
                first = False
                progress.update(row)
            if files_due:
                write_files()
                files_due = False
    except (KeyboardInterrupt, SystemError) as err:
        if not _is_interrupt(err):
            raise
        progress.close()
        gen = evolver.generation
        if gen < 0:
            print("gpvac: interrupted before generation 0 finished; nothing to resume "
                  "(start again with gpvac evolve)", file=sys.stderr)
        else:
            if gen != saved["gen"]:
                _save(run_dir, evolver, config, problem)
            report.write_logbook_csv(run_dir / "logbook.csv", evolver.logbook)
            print(f"gpvac: interrupted after generation {gen}; checkpoint written. Continue with:\n"
                  f"  gpvac resume {run_dir}", file=sys.stderr, flush=True)
        return RunOutcome(Path(run_dir), gen, evolver.best, interrupted=True, phases=phases)
    progress.close()
    if saved["gen"] != evolver.generation:
        _save(run_dir, evolver, config, problem)
    if racer is not None:
        echo(racer.summary())
    outcome = finish(run_dir, evolver, config, problem, echo)
    outcome.phases = phases
    outcome.racing = racer.counts if racer is not None else None
    return outcome


def finish(run_dir: Path, evolver: Evolver, config: EvolveConfig, problem: Problem,
           echo: Callable[[str], None]) -> RunOutcome:
    """Write best.json, fitness.png, the route pictures; print the comparison table."""
    state = evolver.state
    report.write_logbook_csv(run_dir / "logbook.csv", state.logbook)
    best = parse_program(state.best["program"], config.primitive_set)
    # the best is scored once: its held-out runs give both best.json's numbers and the pictures
    runs = problem.room_runs(best, problem.held_out_rooms, config.run.seed) if problem.kind == "vacuum" else None
    record = report.best_record(state, config, problem, held_out_runs=runs)
    report.write_best_json(run_dir / "best.json", record)
    report.plot_fitness(run_dir / "fitness.png", state.logbook, title=config.run.name)
    pictures = report.coverage_pictures(run_dir, problem, runs)
    written = [run_dir / "best.json", run_dir / "fitness.png", *pictures]
    if evolver.nsga2:  # the last generation's Pareto front
        write_front(run_dir, evolver, config.run.name)
        written += [run_dir / name for name in FRONT_FILES]
    _runfiles.record_written(run_dir, written)
    table = report.comparison_table(problem, best, record)
    echo(table)
    echo(f"best fitness {record['fitness']:.6g} (generation {record['generation_found']}): "
         f"{run_dir / 'best.json'}")
    return RunOutcome(Path(run_dir), state.generation, state.best, table=table)
