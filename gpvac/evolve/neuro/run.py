"""Neuroevolution runs: CMA-ES over the weights of a network controller, with checkpoints.

Strategy: ask -> score on the training cases (the same rooms, world and fitness as a GP run
on the robot, ``[fitness] world = "robot"``) -> tell, one generation at a time. Generation 0
is the first CMA-ES generation, so ``[population] size`` x (``[run] generations`` + 1)
genomes are scored, the count a GP run of that size and length scores. After every
generation ``logbook.csv`` is rewritten; every ``[checkpoint] every`` generations (and at the
end, and on Ctrl-C or SIGTERM) ``network-GGGGGG.json`` is written atomically: JSON text that
holds the fitness values told so far, the best genome and a digest of the CMA-ES state. A
resume replays the fitness values into a fresh CMA-ES of the same seed (:mod:`.cmaes`), checks
the digest and goes on, so it ends with the same bytes as the uninterrupted run. At the end
``best.json`` holds the best genome (``"genome": {"kind": "network", ...}``) with its
per-room coverage; ``gpvac simulate``, ``compare`` and ``deploy`` run it.
"""

from __future__ import annotations

import json
import re
import sys
import time
from pathlib import Path

import numpy as np

from gpvac import __version__
from gpvac.errors import CheckpointError, ConfigError
from gpvac.evolve.config.run_config import EvolveConfig, config_from_dict, default_run_dir, load_config
from gpvac.evolve.evaluation.problem import Problem
from gpvac.evolve.neuro import cmaes
from gpvac.evolve.neuro.evaluation import NeuroPool, NeuroSpec
from gpvac.evolve.run.checkpoint import write_atomic
from gpvac.evolve.run.lock import run_lock
from gpvac.evolve.run.progress import Progress
from gpvac.evolve.run.state import RunOutcome
from gpvac.robot.network import NetworkShape
from gpvac.sim.continuous import PIONEER1_BODY

FORMAT = "gpvac-network-checkpoint"
VERSION = 1
NAME_RE = re.compile(r"^network-(\d{6,})\.json$")
CONFIG_FILE = "config.toml"
LOG_COLUMNS = ("gen", "evals", "best", "mean", "best_so_far", "sigma", "seconds")


#: What a network run returns: a run's outcome (no phase times).
NeuroOutcome = RunOutcome


def shape_of(config: EvolveConfig) -> NetworkShape:
    g = config.genome
    return NetworkShape.for_body(PIONEER1_BODY, g.hidden, g.recurrent)


def _spec(config: EvolveConfig, problem: Problem) -> NeuroSpec:
    return NeuroSpec(problem.spec.rooms, problem.spec.robot, shape_of(config))


def _echo(quiet: bool):
    return (lambda _m: None) if quiet else (lambda m: print(m, flush=True))


def checkpoint_name(generation: int) -> str:
    return f"network-{generation:06d}.json"


def list_checkpoints(run_dir: Path) -> list[Path]:
    """Network checkpoints of ``run_dir``, newest first."""
    found = [p for p in Path(run_dir).glob("network-*.json") if NAME_RE.match(p.name)]
    return sorted(found, key=lambda p: int(NAME_RE.match(p.name).group(1)), reverse=True)


class _State:
    """The run as a value: fitness told per generation, the best genome, the logbook."""

    def __init__(self):
        self.history: list[list[float]] = []
        self.best: dict | None = None
        self.logbook: list[dict] = []

    @property
    def generation(self) -> int:
        return len(self.history) - 1

    def record(self, genomes: np.ndarray, fitness: np.ndarray, sigma: float, seconds: float) -> dict:
        gen = len(self.history)
        self.history.append([float(f) for f in fitness])
        k = int(np.argmax(fitness))  # the first of equal bests
        if self.best is None or float(fitness[k]) > self.best["fitness"]:
            self.best = {"fitness": float(fitness[k]), "generation": gen, "weights": [float(x) for x in genomes[k]]}
        row = {"gen": gen, "evals": int(len(fitness)) * (gen + 1), "best": float(fitness[k]),
               "mean": float(np.mean(fitness)), "best_so_far": self.best["fitness"], "sigma": float(sigma),
               "seconds": round(seconds, 3)}
        self.logbook.append(row)
        return row


def _payload(state: _State, es, config: EvolveConfig, digest: str) -> dict:
    return {"format": FORMAT, "version": VERSION, "gpvac_version": __version__, "generation": state.generation,
            "config": config.identity(), "problem_digest": digest, "cma_digest": cmaes.state_digest(es),
            "history": state.history, "best": state.best,
            "logbook": [{k: v for k, v in row.items() if k != "seconds"} for row in state.logbook]}


def _save(run_dir: Path, state: _State, es, config: EvolveConfig, digest: str) -> Path:
    path = Path(run_dir) / checkpoint_name(state.generation)
    write_atomic(path, json.dumps(_payload(state, es, config, digest), separators=(",", ":")) + "\n")
    for old in list_checkpoints(run_dir)[config.checkpoint.keep:]:
        old.unlink(missing_ok=True)
    return path


def _logbook_text(rows) -> str:
    lines = [",".join(LOG_COLUMNS)]
    lines += [",".join(repr(r[c]) if isinstance(r[c], float) else str(r[c]) for c in LOG_COLUMNS if c != "seconds")
              + f",{r.get('seconds', 0.0)!r}" for r in rows]
    return "\n".join(lines) + "\n"


def write_config(run_dir: Path, config: EvolveConfig, note: str = "") -> None:
    header = (f"Resolved config of run {config.run.name!r}, written by gpvac {__version__}.\n"
              f"From: {config.source}" + (f"\n{note}" if note else "") +
              "\nStart it again with: gpvac evolve THIS_FILE --force")
    write_atomic(Path(run_dir) / CONFIG_FILE, config.toml_text(header))


def evolve_network(config: EvolveConfig, run_dir=None, *, force: bool = False, quiet: bool = False,
                   overrides=(), progress_bar: bool | None = None) -> NeuroOutcome:
    """Run a ``[genome] kind = "network"`` config from generation 0 into ``run_dir``."""
    run_dir = Path(run_dir) if run_dir is not None else default_run_dir(config)
    problem = Problem(config)  # room errors surface before anything is written
    if run_dir.exists() and not run_dir.is_dir():
        raise ConfigError(f"{run_dir}: exists and is not a folder")
    run_dir.mkdir(parents=True, exist_ok=True)
    with run_lock(run_dir):
        saved = run_dir / CONFIG_FILE
        if (saved.is_file() or list(run_dir.glob("checkpoint-*.json")) or list_checkpoints(run_dir)) and not force:
            if not holds_run(run_dir, config):
                raise ConfigError(f"{run_dir} holds a different run; use --force to overwrite it, give this "
                                  f"run another name (--set run.name=NAME) or folder (--out DIR), or "
                                  f"continue the old one with `gpvac resume {run_dir}`")
        for old in list_checkpoints(run_dir):
            old.unlink()
        overrides = list(overrides)
        write_config(run_dir, config, f"Overrides: {' '.join(overrides)}" if overrides else "")
        es = cmaes.new_strategy(shape_of(config).n_weights, config.genome.sigma, config.population.size,
                                config.run.seed)
        return _drive(es, _State(), config, problem, run_dir, quiet, progress_bar)


def holds_run(run_dir: Path, config: EvolveConfig) -> bool:
    """Whether ``run_dir``'s saved config decides the same results as ``config``."""
    try:
        return load_config(Path(run_dir) / CONFIG_FILE).identity() == config.identity()
    except (ConfigError, OSError):
        return False


def _read(path: Path) -> dict:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise CheckpointError(f"{path}: unreadable ({err})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT or data.get("version") != VERSION:
        raise CheckpointError(f"{path}: not a gpvac network checkpoint (format {FORMAT} version {VERSION})")
    return data


def resume_network(run_dir, *, generations: int | None = None, workers: int | None = None,
                   quiet: bool = False, overrides=(), progress_bar: bool | None = None) -> NeuroOutcome:
    """Continue a network run from its newest checkpoint (to ``generations`` if given); only
    ``[parallel]`` and ``[checkpoint]`` keys may change (``overrides``)."""
    import warnings

    run_dir = Path(run_dir)
    with run_lock(run_dir):
        local = load_config(run_dir / CONFIG_FILE)
        problems = []
        for path in list_checkpoints(run_dir):
            try:
                data = _read(path)
                config = config_from_dict(data["config"], str(path))
                if config.identity() != local.identity():
                    raise CheckpointError(f"{path}: its settings differ from {run_dir / CONFIG_FILE}; a resumed "
                                          f"run keeps every result-deciding setting")
                config = local
                for text in overrides:
                    section = text.split(".", 1)[0].strip()
                    if section not in ("parallel", "checkpoint"):
                        raise ConfigError(f"--set {text}: only [parallel] and [checkpoint] keys change on resume; "
                                          f"start a new run for other settings")
                    config = config_from_dict(config.to_dict(), config.source, [text])
                if workers is not None:
                    config = config.replace("parallel", workers=workers)
                if generations is not None:
                    if generations < data["generation"]:
                        raise ConfigError(f"--generations {generations}: the run already reached generation "
                                          f"{data['generation']}")
                    config = config.replace("run", generations=generations)
                problem = Problem(config)
                if problem.spec.digest != data["problem_digest"]:
                    raise CheckpointError(f"{path}: its rooms are not the ones this config loads now")
                es = cmaes.new_strategy(shape_of(config).n_weights, config.genome.sigma,
                                        config.population.size, config.run.seed)
                cmaes.replay(es, data["history"], data["cma_digest"], str(path))
            except CheckpointError as err:
                warnings.warn(f"skipping {err}; trying an older checkpoint", RuntimeWarning, stacklevel=2)
                problems.append(str(err))
                continue
            state = _State()
            state.history, state.best = data["history"], data["best"]
            state.logbook = data["logbook"]
            if generations is not None:
                write_config(run_dir, config, f"resume --generations {generations}")
            _echo(quiet)(f"resuming {run_dir} after generation {state.generation} ({path.name})")
            return _drive(es, state, config, problem, run_dir, quiet, progress_bar)
        raise CheckpointError(f"{run_dir}: no valid network checkpoint" + (": " + "; ".join(problems) if problems else
                                                                         " (network-*.json)"))


def _drive(es, state: _State, config: EvolveConfig, problem: Problem, run_dir: Path, quiet: bool,
           progress_bar) -> NeuroOutcome:
    spec = _spec(config, problem)
    pool = NeuroPool(spec, config.parallel.workers)
    total = config.run.generations
    progress = Progress(total, state.generation + 1, quiet=quiet, bar=progress_bar)
    digest = problem.spec.digest
    saved_gen = state.generation
    try:
        while state.generation < total:
            t0 = time.perf_counter()
            genomes = cmaes.ask(es)
            fitness = pool.map(genomes)
            cmaes.tell(es, genomes, fitness)
            row = state.record(genomes, fitness, es.sigma, time.perf_counter() - t0)
            write_atomic(run_dir / "logbook.csv", _logbook_text(state.logbook))
            if state.generation % config.checkpoint.every == 0 or state.generation == total:
                _save(run_dir, state, es, config, digest)
                saved_gen = state.generation
            progress.update({**row, "world": "robot", "size_mean": float(spec.shape.n_weights)})
    except KeyboardInterrupt:
        progress.close()
        if state.generation < 0:
            print("gpvac: interrupted before generation 0 finished; nothing to resume "
                  "(start again with gpvac evolve)", file=sys.stderr)
        else:
            if state.generation != saved_gen:
                _save(run_dir, state, es, config, digest)
            print(f"gpvac: interrupted after generation {state.generation}; checkpoint written. Continue with:\n"
                  f"  gpvac resume {run_dir}", file=sys.stderr, flush=True)
        return NeuroOutcome(run_dir, state.generation, state.best, interrupted=True)
    progress.close()
    if saved_gen != state.generation:
        _save(run_dir, state, es, config, digest)
    from gpvac.evolve.neuro.best import write_best

    table = write_best(run_dir, state, config, problem, spec)
    _echo(quiet)(table)
    _echo(quiet)(f"best fitness {state.best['fitness']:.6g} (generation {state.best['generation']}): "
                 f"{run_dir / 'best.json'}")
    return NeuroOutcome(run_dir, state.generation, state.best, table=table)


def is_network_run(run_dir) -> bool:
    """Whether ``run_dir`` holds a network run (its config.toml says so, or its checkpoints)."""
    run_dir = Path(run_dir)
    if list_checkpoints(run_dir):
        return True
    try:
        return load_config(run_dir / CONFIG_FILE).genome.kind == "network"
    except (ConfigError, OSError):
        return False
