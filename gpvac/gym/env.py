"""VacuumEnv (``gpvac/Vacuum-v0``): the simulated Pioneer vacuuming a room, for any RL library.

Description
    The robot of ``gpvac simulate``: :class:`gpvac.robot.SimRobot` (the continuous world:
    differential drive, sonar with noise and close-range dropouts, light modules, odometry
    drift, the vacuum's swept floor), stepped one 100 ms control cycle at a time, and the
    behaviors of ``gpvac.robot.behaviors`` for the discrete macros. Nothing is re-implemented.
Actions
    ``action_mode="continuous"`` (default): Box (speed m/s, turn rate rad/s) within the
    model's limits, clipped; ``"discrete"``: the vacuum macros (:mod:`gpvac.gym.actions`).
Observation
    A Dict (:mod:`gpvac.gym.observations`): sonar, lights, bump, velocity, pose estimate and
    optionally a window of the robot's cleaned-cell map; :func:`flat_env` flattens it.
Reward
    Newly vacuumed floor in the step (m2, true coverage x reachable area) less
    ``collision_penalty`` per new collision (a wheel newly stalled).
Termination / truncation
    ``terminated`` once the coverage of the reachable floor reaches ``done_coverage``;
    ``truncated`` once ``minutes`` of robot time have passed.
Reset
    ``reset(seed=S)`` draws the room (from ``rooms``), its start pose and the world seed from
    the env's generator, so the same S gives the same episode. ``options`` may fix any of them:
    ``{"room": name or index, "start": index, "world_seed": int}``; a start index outside the
    room's start poses, or one where the robot does not fit, is refused. A drawn start where
    the robot does not fit gives way to the room's next start that fits (``info["start"]``
    says which).
Info
    ``coverage``, ``swept_m2``, ``collisions``, ``distance_m``, ``time_s``, ``room``, ``start``,
    ``world_seed``, ``cycles`` (control cycles this step).
Registered rooms
    Any room gpvac loads (built-in names, files, ``gen:`` and ``ipa:`` specs); default
    ``living_room``. An unknown room is refused when the env is made. The pose box of the
    observation spans the largest room (or ``pose_extent``, width and height in m).
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from gpvac.errors import GpvacError
from gpvac.gym.actions import ACTION_MODES, MACRO_CYCLES, MACROS, macro_behavior
from gpvac.gym.observations import CellMap, observation_space, observe, room_extent
from gpvac.robot.situated import MAX_MINUTES


def _load_rooms(rooms):
    from gpvac.sim.rooms import load_room

    if isinstance(rooms, str):
        rooms = (rooms,)
    rooms = tuple(rooms)
    if not rooms:
        raise GpvacError("gpvac/Vacuum-v0: rooms is empty; name at least one, e.g. rooms=[\"living_room\"]")
    out = []
    for spec in rooms:
        if hasattr(spec, "grid"):  # a Room already
            out.append(spec)
            continue
        try:
            out.append(load_room(spec))
        except (GpvacError, ValueError, OSError) as err:
            raise GpvacError(f"gpvac/Vacuum-v0: rooms: {spec!r}: {err}") from None
    return out


class VacuumEnv(gym.Env):
    """See the module docstring."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, rooms=("living_room",), *, action_mode: str = "continuous", minutes: float = 10.0,
                 collision_penalty: float = 0.05, done_coverage: float = 0.98, map_window: int = 0,
                 model: str = "pioneer1", lighting: str = "standard", render_mode: str | None = None,
                 pose_extent: tuple[float, float] | None = None):
        from gpvac.robot.pioneer.models import get_model

        if action_mode not in ACTION_MODES:
            raise GpvacError(f"gpvac/Vacuum-v0: action_mode = {action_mode!r}; use one of {', '.join(ACTION_MODES)}")
        if not (math.isfinite(minutes) and 0 < minutes <= MAX_MINUTES):
            raise GpvacError(f"gpvac/Vacuum-v0: minutes = {minutes!r}; use a time limit in (0, {MAX_MINUTES}] minutes")
        if not (math.isfinite(collision_penalty) and collision_penalty >= 0):
            raise GpvacError(f"gpvac/Vacuum-v0: collision_penalty = {collision_penalty!r}; use m2 >= 0 per collision")
        if not 0 < done_coverage <= 1:
            raise GpvacError(f"gpvac/Vacuum-v0: done_coverage = {done_coverage!r}; use a fraction in (0, 1]")
        if int(map_window) != map_window or not 0 <= map_window <= 64:
            raise GpvacError(f"gpvac/Vacuum-v0: map_window = {map_window!r}; use 0 (none) or a width of 1..64 cells")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise GpvacError(f"gpvac/Vacuum-v0: render_mode = {render_mode!r}; use \"rgb_array\" or None")
        self.rooms = _load_rooms(rooms)
        self.body = get_model(model).body()
        self.model = model
        self.lighting = lighting
        self.action_mode = action_mode
        self.minutes = float(minutes)
        self.collision_penalty = float(collision_penalty)
        self.done_coverage = float(done_coverage)
        self.map_window = int(map_window)
        self.render_mode = render_mode
        b = self.body
        if action_mode == "continuous":
            self.action_space = spaces.Box(np.array([-b.max_speed, -b.max_rot_speed], np.float32),
                                           np.array([b.max_speed, b.max_rot_speed], np.float32), dtype=np.float32)
        else:
            self.action_space = spaces.Discrete(len(MACROS))
        # one space for every room: the pose box spans the widest and the tallest room (or
        # pose_extent, which vector_env sets so that envs in different rooms share one space)
        extent = room_extent(self.rooms)
        if pose_extent is not None:
            extent = (max(extent[0], float(pose_extent[0])), max(extent[1], float(pose_extent[1])))
        self.observation_space = observation_space(b, extent, self.map_window)
        self._robot = None

    # ------------------------------------------------------------------ episodes
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        from gpvac.robot.behaviors import Escape, PriorityArbiter

        options = dict(options or {})
        unknown = sorted(set(options) - {"room", "start", "world_seed"})
        if unknown:
            raise ValueError(f"gpvac/Vacuum-v0 reset: unknown option(s) {', '.join(unknown)}; "
                             f"use room, start, world_seed")
        rng = self.np_random
        k = self._room_index(options.get("room")) if "room" in options else int(rng.integers(len(self.rooms)))
        room = self.rooms[k]
        start = int(rng.integers(len(room.starts)))
        if "start" in options:
            start = options["start"]
            if isinstance(start, bool) or not isinstance(start, (int, np.integer)) or not 0 <= start < len(room.starts):
                raise ValueError(f"gpvac/Vacuum-v0 reset: start = {start!r}; room {room.name!r} has start poses "
                                 f"0..{len(room.starts) - 1}")
        world_seed = int(rng.integers(2**31 - 1))
        if "world_seed" in options:
            world_seed = int(options["world_seed"])
        self._robot, start = self._place(room, int(start), world_seed, drawn="start" not in options)
        w = self._robot.world
        self._room, self._start, self._world_seed = room, int(start), world_seed
        self._area = float(w.reachable_floor.sum()) * w.resolution ** 2
        self._coverage = w.coverage
        self._collisions = 0
        self._escape = PriorityArbiter([(Escape(np.random.default_rng([world_seed, 0xE5])), 110)])
        self._map = CellMap(room, self.map_window) if self.map_window else None
        self._state = self._robot.wait_state()
        self._mark()
        return self._obs(), self._info(0)

    def _place(self, room, start: int, world_seed: int, drawn: bool):
        """(robot, start): the robot at ``start``; a drawn start where the robot does not fit gives
        way to the room's next start that fits (in order, so the same seed gives the same episode)."""
        from gpvac.errors import SimError
        from gpvac.robot.interface import SimRobot

        n = len(room.starts)
        tried = []
        for k in range(n if drawn else 1):
            at = (start + k) % n
            try:
                return SimRobot(room, seed=world_seed, start=at, body=self.body, lighting=self.lighting), at
            except SimError as err:
                tried.append(str(err))
        if not drawn:
            raise ValueError(f"gpvac/Vacuum-v0 reset: start = {start} in room {room.name!r}: {tried[0]}")
        raise GpvacError(f"gpvac/Vacuum-v0: room {room.name!r} has no start pose where the robot fits "
                         f"({len(tried)} tried; the first: {tried[0]})")

    def _room_index(self, which) -> int:
        names = [r.name for r in self.rooms]
        if isinstance(which, str):
            if which not in names:
                raise ValueError(f"gpvac/Vacuum-v0 reset: room {which!r} is not one of this env's rooms "
                                 f"({', '.join(names)})")
            return names.index(which)
        if isinstance(which, bool) or not isinstance(which, (int, np.integer)) or not 0 <= which < len(names):
            raise ValueError(f"gpvac/Vacuum-v0 reset: room = {which!r}; use a name or an index 0..{len(names) - 1}")
        return int(which)

    def step(self, action):
        if self._robot is None:
            raise RuntimeError("gpvac/Vacuum-v0: call reset() before step()")
        if self.action_mode == "continuous":
            a = np.asarray(action, dtype=np.float64).reshape(-1)
            if a.shape != (2,) or not np.all(np.isfinite(a)):
                raise ValueError(f"gpvac/Vacuum-v0: a continuous action is (speed, turn rate), two finite "
                                 f"numbers; got {action!r}")
            lo, hi = self.action_space.low, self.action_space.high
            self._cycle(float(min(max(a[0], lo[0]), hi[0])), float(min(max(a[1], lo[1]), hi[1])))
            cycles = 1
        else:
            cycles = self._macro(action)
        w = self._robot.world
        coverage, collisions = w.coverage, w.collisions
        reward = (coverage - self._coverage) * self._area - self.collision_penalty * (collisions - self._collisions)
        self._coverage, self._collisions = coverage, collisions
        terminated = coverage >= self.done_coverage
        truncated = not terminated and self._state.time >= self.minutes * 60.0 - 1e-9
        return self._obs(), float(reward), bool(terminated), bool(truncated), self._info(cycles)

    def _cycle(self, v: float, w: float) -> None:
        """One 100 ms control cycle under command (v, w); Escape (when it fires) overrides it."""
        cmd = self._escape.step(self._state)
        if cmd.resolved.speed is not None or cmd.resolved.turn is not None:
            v, w = cmd.v, cmd.w
        self._robot.command(v, w)
        self._state = self._robot.wait_state()
        self._mark()

    def _macro(self, action) -> int:
        if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)) \
                and not (isinstance(action, np.ndarray) and action.shape == () and action.dtype.kind in "iu"):
            raise ValueError(f"gpvac/Vacuum-v0: a discrete action is an index 0..{len(MACROS) - 1} "
                             f"({', '.join(MACROS)}); got {action!r}")
        index = int(action)
        if not 0 <= index < len(MACROS):
            raise ValueError(f"gpvac/Vacuum-v0: action {index} is outside 0..{len(MACROS) - 1} ({', '.join(MACROS)})")
        from gpvac.robot.behaviors import PriorityArbiter

        behavior = macro_behavior(index)
        arbiter = PriorityArbiter([(behavior, 50)])
        limit = self.minutes * 60.0 - 1e-9
        cycles = 0
        while cycles < MACRO_CYCLES and self._state.time < limit:
            finished = len(arbiter) == 0
            if finished:
                break
            cmd = arbiter.step(self._state)
            self._cycle(cmd.v, cmd.w)
            cycles += 1
            if self._robot.world.coverage >= self.done_coverage:
                break
        arbiter.stop()
        return cycles

    def _mark(self) -> None:
        if self._map is not None:
            self._map.mark(self._state.pose)

    def _obs(self) -> dict:
        return observe(self._state, self.observation_space, self._map)

    def _info(self, cycles: int) -> dict:
        w = self._robot.world
        return {"coverage": w.coverage, "swept_m2": w.coverage * self._area, "collisions": w.collisions,
                "distance_m": w.distance, "time_s": self._state.time, "room": self._room.name,
                "start": self._start, "world_seed": self._world_seed, "cycles": cycles}

    # ------------------------------------------------------------------ pictures
    def render(self):
        if self.render_mode != "rgb_array" or self._robot is None:
            return None
        from gpvac.gym.picture import world_picture

        return world_picture(self._robot.world)

    def close(self):
        if self._robot is not None:
            self._robot.close()
            self._robot = None
