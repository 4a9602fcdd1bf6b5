"""Checks a checkpoint must pass before a run continues from it.

Reading a checkpoint (:func:`gpvac.evolve.run.checkpoint.read_checkpoint`) proves it is complete
JSON; this proves it is *true*:

* its population has the config's size;
* its Python and numpy random states are states those generators accept;
* its programs parse (the Evolver refuses them otherwise);
* **re-scored**, every program of its population and hall of fame, and its best program, has
  exactly the fitness it records (robot fitness: the hall of fame and the best, see
  :func:`check_fitness`). Fitness is a pure function of the rooms, the program and,
  with sensor noise, the generation's evaluation seed, which a checkpoint does not keep: with
  noise on, only finiteness is checked. An edited fitness (+0.123, NaN) is caught here, so a
  wrong number can never reach best.json and a resumed run stays the run left alone.
"""

from __future__ import annotations

import math
import random

import numpy as np

from gpvac.errors import CheckpointError
from gpvac.evolve.run.evolver import python_state_from_json

#: Largest difference between a recorded and a re-scored fitness still taken as equal.
TOLERANCE = 1e-12


def check_shape(ck, config) -> None:
    state, path = ck.state, ck.path
    size = config.population.size
    if state.generation >= 0 and len(state.population) != size:
        raise CheckpointError(f"{path}: holds {len(state.population)} programs but the config's "
                              f"[population] size is {size}")
    try:
        random.Random().setstate(python_state_from_json(state.python_random))
    except (TypeError, ValueError, OverflowError) as err:
        raise CheckpointError(f"{path}: its Python random state is malformed ({err})") from None
    try:
        np.random.Generator(np.random.PCG64(0)).bit_generator.state = state.numpy_random
    except (TypeError, ValueError, KeyError, OverflowError) as err:
        raise CheckpointError(f"{path}: its numpy random state is malformed ({err!r})") from None


def _add(found: dict, text: str, fit: float, path, raced: bool = False) -> None:
    if not math.isfinite(fit):
        raise CheckpointError(f"{path}: records a fitness of {fit} for a program")
    if raced:  # under racing one program may hold its full fitness and its first-half mean
        values = found.setdefault(text, set())
        values.add(fit)
        if len(values) > 2:
            raise CheckpointError(f"{path}: records {len(values)} fitness values for one program "
                                  f"({', '.join(map(repr, sorted(values)))}); a raced program has at most two")
        return
    if text in found and abs(found[text] - fit) > TOLERANCE:
        raise CheckpointError(f"{path}: records two fitness values for one program "
                              f"({found[text]!r} and {fit!r})")
    found[text] = fit


def recorded_fitness(ck, world: str = "grid", raced: bool = False) -> tuple[dict, dict, set[str]]:
    """What the checkpoint records: (program text -> grid fitness, text -> robot fitness, the
    texts of its hall of fame and best). Entries are (text, fitness) in the run's world, or
    under staged (text, grid, robot or None); the best record holds a robot fitness unless the
    world is grid. Conflicting values for one program are refused; with ``raced`` (a robot run
    under ``robot_racing``) the robot values are sets, of at most two values each."""
    state, path = ck.state, ck.path
    grid: dict[str, float] = {}
    robot: dict[str, float] = {}
    top: set[str] = set()
    single = grid if world == "grid" else robot
    for k, entry in enumerate(list(state.population) + list(state.hall_of_fame)):
        text = entry[0]
        if k >= len(state.population):
            top.add(text)
        if len(entry) == 2:
            _add(single, text, entry[1], path, raced)
        else:
            _add(grid, text, entry[1], path)
            if entry[2] is not None:
                _add(robot, text, entry[2], path)
    if state.best:
        try:
            text, fit = str(state.best["program"]), float(state.best["fitness"])
        except (KeyError, TypeError, ValueError):
            raise CheckpointError(f"{path}: its 'best' record is malformed") from None
        _add(single if world != "staged" else robot, text, fit, path, raced)
        top.add(text)
    return grid, robot, top


def check_fitness(ck, evolver, pool, config) -> None:
    """Re-score the checkpoint's programs; CheckpointError naming the first that disagrees.

    Grid fitness is re-scored for the whole population and hall of fame (unless sensor noise
    makes it depend on the generation's seed). Robot fitness never depends on the generation,
    but a robot run is costly, so it is re-scored for the hall of fame and the best program --
    the numbers that reach best.json -- and checked finite for the rest."""
    world = config.fitness.world
    if config.selection.method == "nsga2":
        _check_pareto(ck, pool, config)
        return
    grid, robot, top = recorded_fitness(ck, world, raced=world == "robot" and config.fitness.robot_racing)
    if config.fitness.sensor_noise == 0:
        _rescore(ck, pool, config, grid, "grid")
    _rescore(ck, pool, config, {t: v for t, v in robot.items() if t in top}, "robot")


def _rescore(ck, pool, config, found: dict, world: str) -> None:
    if not found:
        return
    from gpvac.primitives import parse_program

    texts = list(found)
    try:
        programs = [parse_program(t, config.primitive_set) for t in texts]
    except Exception as err:  # noqa: BLE001 - any parse failure means the checkpoint is bad
        raise CheckpointError(f"{ck.path}: a program does not parse for {config.primitive_set.id}: {err}") from None
    if world == "robot" and config.fitness.robot_racing:  # a raced program may hold its first-half mean
        scores, halves = _raced_scores(pool, programs)
    else:
        scores = pool.evaluate(programs, 0, world)
        halves = scores
    for text, score, half in zip(texts, scores, halves):
        values = found[text] if isinstance(found[text], set) else {found[text]}
        for recorded in values:
            if abs(float(score) - recorded) <= TOLERANCE or abs(float(half) - recorded) <= TOLERANCE:
                continue
            raise CheckpointError(f"{ck.path}: records {world} fitness {recorded!r} for a program that "
                                  f"scores {float(score)!r} (the checkpoint was edited or belongs to other "
                                  f"rooms): {text[:60]}{'...' if len(text) > 60 else ''}")


def _raced_scores(pool, programs) -> tuple[np.ndarray, np.ndarray]:
    """(full fitness, first-half mean) of each program, as a race scores them
    (:mod:`gpvac.evolve.evaluation.racing`)."""
    from gpvac.evolve.evaluation.racing import Racer

    n_cases = pool.spec.robot.n_cases([r.unpack() for r in pool.spec.rooms])
    rows, full = Racer(n_cases).split(pool.evaluate(programs, 0, "robot", cases=tuple(range(n_cases))))
    return full, np.array([row.mean() for row in rows])


def _check_pareto(ck, pool, config) -> None:
    """nsga2: entries are (text, fitness, collisions per minute); both objectives of the hall
    of fame are re-scored on the robot, every value is checked finite."""
    from gpvac.primitives import parse_program

    state, path = ck.state, ck.path
    found: dict[str, tuple[float, float]] = {}
    for entry in list(state.population) + list(state.hall_of_fame):
        if len(entry) != 3 or entry[2] is None or not all(math.isfinite(v) for v in entry[1:]):
            raise CheckpointError(f"{path}: an nsga2 entry must be [text, fitness, collisions per minute], "
                                  f"finite; got {list(entry)[:3]!r}")
        if entry[0] in found and found[entry[0]] != tuple(entry[1:]):
            raise CheckpointError(f"{path}: records two objective pairs for one program")
        found[entry[0]] = tuple(entry[1:])
    texts = list(dict.fromkeys(e[0] for e in state.hall_of_fame))
    if not texts:
        return
    scores = np.asarray(pool.evaluate([parse_program(t, config.primitive_set) for t in texts], 0, "robot"))
    for text, score in zip(texts, scores.reshape(len(texts), -1)):
        recorded = found[text]
        if not all(abs(float(a) - b) <= TOLERANCE for a, b in zip(score, recorded)):
            raise CheckpointError(f"{path}: records objectives {recorded!r} for a program that scores "
                                  f"{tuple(map(float, score))!r} (the checkpoint was edited or belongs to "
                                  f"other rooms): {text[:60]}{'...' if len(text) > 60 else ''}")
