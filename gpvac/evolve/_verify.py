"""Checks a checkpoint must pass before a run continues from it.

Reading a checkpoint (:func:`gpvac.evolve.checkpoint.read_checkpoint`) proves it is complete
JSON; this proves it is *true*:

* its population has the config's size;
* its Python and numpy random states are states those generators accept;
* its programs parse (the Evolver refuses them otherwise);
* **re-scored**, every program of its population and hall of fame, and its best program, has
  exactly the fitness it records. Fitness is a pure function of the rooms, the program and,
  with sensor noise, the generation's evaluation seed, which a checkpoint does not keep: with
  noise on, only finiteness is checked. An edited fitness (+0.123, NaN) is caught here, so a
  wrong number can never reach best.json and a resumed run stays the run left alone.
"""

from __future__ import annotations

import math
import random

import numpy as np

from gpvac.errors import CheckpointError
from gpvac.evolve.evolver import python_state_from_json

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


def recorded_fitness(ck) -> dict[str, float]:
    """Program text -> the fitness the checkpoint records for it (conflicts refused)."""
    state, path = ck.state, ck.path
    found: dict[str, float] = {}
    items = list(state.population) + list(state.hall_of_fame)
    if state.best:
        try:
            items.append((str(state.best["program"]), float(state.best["fitness"])))
        except (KeyError, TypeError, ValueError):
            raise CheckpointError(f"{path}: its 'best' record is malformed") from None
    for text, fit in items:
        if not math.isfinite(fit):
            raise CheckpointError(f"{path}: records a fitness of {fit} for a program")
        if text in found and abs(found[text] - fit) > TOLERANCE:
            raise CheckpointError(f"{path}: records two fitness values for one program "
                                  f"({found[text]!r} and {fit!r})")
        found[text] = fit
    return found


def check_fitness(ck, evolver, pool, config) -> None:
    """Re-score the checkpoint's programs; CheckpointError naming the first that disagrees."""
    found = recorded_fitness(ck)
    if not found or config.fitness.sensor_noise > 0:
        return
    from gpvac.primitives import parse_program

    texts = list(found)
    try:
        programs = [parse_program(t, config.primitive_set) for t in texts]
    except Exception as err:  # noqa: BLE001 - any parse failure means the checkpoint is bad
        raise CheckpointError(f"{ck.path}: a program does not parse for {config.primitive_set.id}: {err}") from None
    scores = pool.evaluate(programs, 0)
    for text, recorded, score in zip(texts, (found[t] for t in texts), scores):
        if not abs(float(score) - recorded) <= TOLERANCE:
            raise CheckpointError(f"{ck.path}: records fitness {recorded!r} for a program that scores "
                                  f"{float(score)!r} (the checkpoint was edited or belongs to other rooms): "
                                  f"{text[:60]}{'...' if len(text) > 60 else ''}")
