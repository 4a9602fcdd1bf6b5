"""The study's controls, each at the evaluations evolution had.

- random search: for run k, as many random programs of the pool (the run's own ramped
  half-and-half initialisation, from a seed of its own) as run k evaluated, scored on the
  training rooms as evolution scores them; its best ``candidates`` go to validation. With
  ``[controls] random_search_racing`` it is raced as a racing run is
  (:mod:`gpvac.evolve.evaluation.racing`): the first chunk of ``RANDOM_CHUNK`` programs on
  every case, each later chunk on half the cases first and on the rest only for the programs
  at the previous chunk's ``1 - robot_racing_keep`` fitness quantile (the others keep their
  first-half mean). A program that goes on gets the same floats as without racing.
- the best of generation 0: run k's initial population, as its first checkpoint recorded it.
- one-primitive programs: each terminal of the pool alone (the executor repeats it).
- hand-written programs of the pool (experiments/programs/ or the files named).

Programs from another pool and unknown primitives are refused, naming the file or name.
"""

from __future__ import annotations

import hashlib
import json
import random
from pathlib import Path

import numpy as np

from gpvac.errors import ConfigError, GpvacError

#: Random programs scored per pool call (a progress step).
RANDOM_CHUNK = 400


def _seed(*words: int) -> int:
    return int(np.random.SeedSequence([int(w) for w in words]).generate_state(1)[0])


def random_programs(run_config, n: int, seed: int) -> list[str]:
    """``n`` random program texts of the run's pool, drawn as its generation 0 is (ramped
    half-and-half), with Python's ``random`` swapped to a seeded state and back."""
    from gpvac.evolve.gp.toolbox import build_toolbox

    tb, ds = build_toolbox(run_config)
    outside = random.getstate()
    random.seed(seed)
    try:
        trees = tb.population(n=n)
    finally:
        random.setstate(outside)
    return [str(ds.to_program(t)) for t in trees]


def random_search(run_config, evaluations: int, index: int, study_seed: int, path: Path, bar=None,
                  racing: bool = False) -> list:
    """[(text, training fitness)] of run ``index``'s random search, best first; cached in ``path``
    (``racing``: raced, see the module docstring; the cache knows which). A search stopped part
    way goes on from its last whole chunk (``<path stem>.partial.json``)."""
    from gpvac.evolve import EvaluationPool, Problem
    from gpvac.evolve.evaluation.racing import Racer, race_threshold
    from gpvac.evolve.run.checkpoint import write_atomic
    from gpvac.primitives import parse_program

    if path.is_file():
        data = json.loads(path.read_text())
        if data.get("evaluations") == evaluations and bool(data.get("racing", False)) == racing:
            return [tuple(e) for e in data["ranked"]]
    texts = random_programs(run_config, evaluations, _seed(study_seed, index, 0x5EA))
    distinct = list(dict.fromkeys(texts))
    problem = Problem(run_config)
    par = run_config.parallel
    world = "robot" if run_config.fitness.world == "robot" else "grid"
    racer = Racer(problem.spec.robot.n_cases(problem.train_rooms)) if racing else None
    partial = path.with_name(path.stem + ".partial.json")
    key = {"evaluations": evaluations, "racing": racing, "chunk": RANDOM_CHUNK,
           "programs": hashlib.sha256("\n".join(distinct).encode()).hexdigest()[:16]}
    values, previous = _resume_partial(partial, key, racer)
    path.parent.mkdir(parents=True, exist_ok=True)
    if bar is not None and values:
        bar.update(len(values))
    with EvaluationPool(problem.spec, par.workers, par.backend, par.address) as pool:
        for a in range(len(values), len(distinct), RANDOM_CHUNK):
            chunk = distinct[a:a + RANDOM_CHUNK]
            part = [parse_program(t, run_config.primitive_set) for t in chunk]
            if racer is not None:
                threshold = race_threshold(previous, run_config.fitness.robot_racing_keep)
                previous = racer.fitness(pool, part, chunk, threshold)
                values += previous.tolist()
            else:
                got = np.asarray(pool.evaluate(part, 0, world))
                values += (got[:, 0] if got.ndim == 2 else got).tolist()
            if a + RANDOM_CHUNK < len(distinct):  # a stop loses at most the chunk in progress
                write_atomic(partial, json.dumps({**key, "values": values, "counts": racer.counts if racer else None}))
            if bar is not None:
                bar.update(len(part))
    ranked = sorted(zip(distinct, values), key=lambda e: -e[1])
    saved = {"evaluations": evaluations, "distinct": len(distinct), "ranked": [list(e) for e in ranked[:200]]}
    if racer is not None:
        saved.update(racing=True, racing_counts=racer.counts)
    write_atomic(path, json.dumps(saved, indent=0))
    partial.unlink(missing_ok=True)
    return ranked[:200]


def _resume_partial(partial: Path, key: dict, racer) -> tuple[list[float], np.ndarray]:
    """(fitness values so far, the last chunk's values) from a random search stopped part way
    (``partial``, written after each chunk), with the racer's counters as they were; nothing
    when there is none or it is of another search. The programs are distinct, so the racer
    needs no memo of the programs before: a resumed search gives the floats of one that ran on."""
    if not partial.is_file():
        return [], np.zeros(0)
    data = json.loads(partial.read_text())
    if any(data.get(k) != v for k, v in key.items()):
        return [], np.zeros(0)
    values = [float(v) for v in data["values"]]
    if racer is not None:
        for k, v in data["counts"].items():
            setattr(racer, k, v)
    return values, np.asarray(values[-RANDOM_CHUNK:], dtype=np.float64)


def generation0(checkpoints) -> list:
    """[(text, fitness)] of a run's generation 0, best first (from its first checkpoint)."""
    first = checkpoints[0]
    if first.state.generation != 0:
        raise ConfigError(f"{first.path}: the run's generation 0 checkpoint is gone; a study run keeps them all")
    best = {}
    for e in first.state.population:
        best[e[0]] = max(best.get(e[0], -np.inf), float(e[1]))
    return sorted(best.items(), key=lambda e: -e[1])


def primitive_programs(pset, names, source: str) -> list[str]:
    """The one-primitive programs: every terminal of ``pset`` ("all") or those named."""
    terminals = [p.name for p in pset.primitives if p.arity == 0]
    if tuple(names) == ("all",):
        return terminals
    bad = [n for n in names if n not in terminals]
    if bad:
        from gpvac.configfile import nearest

        raise ConfigError(f"{source}: [controls] primitives: {bad[0]!r} is not a terminal of {pset.id}"
                          f"{nearest(bad[0], terminals)}")
    return list(names)


def hand_programs(pset, files, source: str) -> list[tuple[str, str]]:
    """[(file name, program text in ``pset``)] of the hand-written programs; "pool" = every
    program text file (.txt) of experiments/programs/ written in ``pset``'s primitives."""
    from gpvac.paths import programs_dir
    from gpvac.primitives import parse_program
    from gpvac.primitives.files import load_any_program

    out = []
    for entry in files:
        pool = entry == "pool"
        paths = sorted(programs_dir().glob("*.txt")) if pool else [Path(entry)]  # hand-written: the .json there are evolved
        for path in paths:
            try:
                program = load_any_program(path)
                text = str(parse_program(str(program), pset))
            except GpvacError as err:
                if pool:
                    continue  # another pool's program: not a control of this one
                raise ConfigError(f"{source}: [controls] programs: {path}: {err}; a control must be a "
                                  f"program of the study's pool {pset.id}") from None
            out.append((path.name, text))
    return out
