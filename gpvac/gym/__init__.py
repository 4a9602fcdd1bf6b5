"""A Gymnasium environment of the simulated Pioneer, ``gpvac/Vacuum-v0`` (issue 25).

Importing this package registers the id, so ``gymnasium.make("gpvac/Vacuum-v0", rooms=[...])``
works after ``import gpvac.gym`` (or, without it, ``gymnasium.make("gpvac.gym:gpvac/Vacuum-v0")``).

- :class:`VacuumEnv` (:mod:`.env`) -- the env: see its module docstring for the spaces,
  reward, termination and reset options
- :func:`flat_env` -- the env with its Dict observation flattened to one float vector
- :func:`vector_env` -- several rooms at once (``gymnasium.vector.SyncVectorEnv``, or
  ``AsyncVectorEnv`` with ``asynchronous=True``), env i in room i modulo the room list

Needs the ``gym`` extra: ``pip install 'gpvac[gym]'``.
"""

from __future__ import annotations

import gymnasium as gym

from gpvac.gym.actions import ACTION_MODES, MACROS
from gpvac.gym.env import VacuumEnv

ENV_ID = "gpvac/Vacuum-v0"

if ENV_ID not in gym.registry:
    gym.register(ENV_ID, entry_point="gpvac.gym.env:VacuumEnv")


def flat_env(**kwargs) -> gym.Env:
    """:class:`VacuumEnv` (``kwargs``) with its observation flattened to one float vector."""
    from gymnasium.wrappers import FlattenObservation

    return FlattenObservation(VacuumEnv(**kwargs))


def vector_env(rooms=("living_room",), num_envs: int | None = None, *, asynchronous: bool = False,
               flat: bool = False, **kwargs):
    """``num_envs`` envs (default: one per room), env i in room ``rooms[i % len(rooms)]``."""
    from gymnasium.vector import AsyncVectorEnv, SyncVectorEnv

    rooms = (rooms,) if isinstance(rooms, str) else tuple(rooms)
    n = len(rooms) if num_envs is None else int(num_envs)
    if n < 1:
        raise ValueError(f"num_envs must be at least 1, got {num_envs!r}")
    from gpvac.gym.env import _load_rooms
    from gpvac.gym.observations import room_extent

    loaded = _load_rooms(rooms)  # an unknown room is refused here, before any env starts
    kwargs.setdefault("pose_extent", room_extent(loaded))
    make = flat_env if flat else VacuumEnv

    def factory(i):
        return lambda: make(rooms=(loaded[i % len(loaded)],), **kwargs)

    fns = [factory(i) for i in range(n)]
    return AsyncVectorEnv(fns) if asynchronous else SyncVectorEnv(fns)


__all__ = ["ACTION_MODES", "ENV_ID", "MACROS", "VacuumEnv", "flat_env", "vector_env"]
