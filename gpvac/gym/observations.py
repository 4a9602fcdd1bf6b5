"""The env's observation: a ``Dict`` space built from one RobotState.

Keys: ``sonar`` (m, one per transducer, the maximum range when nothing echoes), ``lights``
(the 8 light-module bits), ``bump`` (1 while a wheel is stalled), ``velocity`` (measured
speed m/s and turn rate rad/s), ``pose`` (the odometry estimate x, y in m, theta in rad; it
drifts, and is clipped to ``POSE_MARGIN`` metres around the room) and, with
``map_window = K > 0``, ``map``: a K x K window of the robot's own cleaned-cell map (the room
cells its pose estimate has passed through, 1) centred on the cell of the estimate, north up.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

#: How far (m) outside the room the pose estimate may wander before it is clipped.
POSE_MARGIN = 5.0


def room_extent(rooms) -> tuple[float, float]:
    """(width, height) in m that holds each of ``rooms``."""
    return (max(r.cols * r.cell_size for r in rooms), max(r.rows * r.cell_size for r in rooms))


def observation_space(body, extent: tuple[float, float], map_window: int) -> spaces.Dict:
    w, h = extent
    parts = {
        "sonar": spaces.Box(0.0, body.sonar_max_range, (len(body.sonar_poses),), np.float32),
        "lights": spaces.MultiBinary(len(body.light_poses)),
        "bump": spaces.MultiBinary(1),
        "velocity": spaces.Box(np.array([-body.max_speed, -body.max_rot_speed], np.float32),
                               np.array([body.max_speed, body.max_rot_speed], np.float32), dtype=np.float32),
        "pose": spaces.Box(np.array([-POSE_MARGIN, -POSE_MARGIN, -math.pi], np.float32),
                           np.array([w + POSE_MARGIN, h + POSE_MARGIN, math.pi], np.float32), dtype=np.float32),
    }
    if map_window:
        parts["map"] = spaces.Box(0, 1, (map_window, map_window), np.uint8)
    return spaces.Dict(parts)


class CellMap:
    """The robot's cleaned-cell map: the room cells its pose estimate has passed through."""

    def __init__(self, room, window: int):
        self.room = room
        self.window = window
        self.cells = np.zeros((room.rows, room.cols), dtype=np.uint8)

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        cs = self.room.cell_size
        return self.room.rows - 1 - int(math.floor(y / cs)), int(math.floor(x / cs))

    def mark(self, pose) -> None:
        r, c = self.cell_of(pose[0], pose[1])
        if 0 <= r < self.room.rows and 0 <= c < self.room.cols:
            self.cells[r, c] = 1

    def around(self, pose) -> np.ndarray:
        k = self.window
        r, c = self.cell_of(pose[0], pose[1])
        out = np.zeros((k, k), dtype=np.uint8)
        r0, c0 = r - k // 2, c - k // 2
        rs, cs = max(r0, 0), max(c0, 0)
        re, ce = min(r0 + k, self.room.rows), min(c0 + k, self.room.cols)
        if rs < re and cs < ce:
            out[rs - r0:re - r0, cs - c0:ce - c0] = self.cells[rs:re, cs:ce]
        return out


def observe(state, space: spaces.Dict, cell_map: CellMap | None) -> dict:
    """The observation of ``state`` (a RobotState), inside ``space``."""
    sonar = np.nan_to_num(np.asarray(state.sonar, dtype=np.float64), nan=state.sonar_max_range)
    n_l = space["lights"].n
    pose_box = space["pose"]
    vel_box = space["velocity"]
    obs = {
        "sonar": np.clip(sonar, 0.0, state.sonar_max_range).astype(np.float32),
        "lights": np.array([(int(state.lights) >> k) & 1 for k in range(n_l)], dtype=np.int8),
        "bump": np.array([1 if (state.stall[0] or state.stall[1]) else 0], dtype=np.int8),
        "velocity": np.clip(np.array([state.v, state.w], dtype=np.float32), vel_box.low, vel_box.high),
        "pose": np.clip(np.array(state.pose, dtype=np.float32), pose_box.low, pose_box.high),
    }
    if cell_map is not None:
        obs["map"] = cell_map.around(state.pose)
    return obs
