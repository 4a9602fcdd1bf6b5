"""What a deployed run leaves behind: a JSON-lines run log and an estimated coverage.

Run log (``deploy-<strategy>-<YYYYmmdd-HHMMSS>.jsonl`` in the working folder), one JSON
object per line, written as the run goes (flushed every second of robot time, so a crash
loses at most that):

- ``{"kind": "header", ...}`` -- what ran, where, the start pose, the time it started;
- ``{"kind": "cycle", "t", "pose", "vel", "cmd", "sonar", "lights", "stall", "battery"}`` --
  every control cycle: robot time (s), pose estimate (m, m, rad), measured and commanded
  (v, w), sonar ranges (m), the light-sensor mask, stall flags, battery (V);
- ``{"kind": "summary", ...}`` -- why it ended, robot and wall time, distance, estimated
  coverage, overruns, and the metrics of ``gpvac simulate --json`` computed from the pose
  estimate (``gpvac.robot.metrics.estimate_metrics``: minutes_to_90 of the estimated
  coverage, overlap, path_length_m, rotation_rad, rotations; pose_error_m and
  pose_error_mean_m are null, since a robot does not know its true pose).

:class:`CoverageEstimate`: the robot's disc stamped at every estimated pose on the room's
reachable floor (the continuous world's fine raster, ``room_floor``), so it is comparable with the
simulator's true coverage but only as good as the pose estimate.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np


def _r(x, nd: int = 4):
    return round(float(x), nd)


class RunLog:
    """A JSON-lines run log (see the module docstring)."""

    def __init__(self, path: str | Path, header: dict):
        self.path = Path(path)
        from gpvac.outputs import open_stream

        self._f = open_stream(self.path, "run log")
        self._last_flush = -math.inf
        self.write({"kind": "header", "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"), **header})

    def write(self, record: dict) -> None:
        self._f.write(json.dumps(record, separators=(",", ":")) + "\n")

    def cycle(self, state, command) -> None:
        sonar = [None if not math.isfinite(r) else _r(r, 3) for r in np.asarray(state.sonar, dtype=float)]
        self.write({"kind": "cycle", "t": _r(state.time, 2), "pose": [_r(v) for v in state.pose],
                    "vel": [_r(state.v), _r(state.w)], "cmd": [_r(command.v), _r(command.w)],
                    "sonar": sonar, "lights": int(state.lights), "stall": [bool(s) for s in state.stall],
                    "battery": None if state.battery is None else _r(state.battery, 1)})
        if state.time - self._last_flush >= 1.0:
            self._f.flush()
            self._last_flush = state.time

    def close(self, summary: dict) -> None:
        if self._f.closed:
            return
        self.write({"kind": "summary", **summary})
        self._f.close()


def read_run_log(path: str | Path) -> list[dict]:
    """All records of a run log (for tests and analysis)."""
    with open(path, encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


class CoverageEstimate:
    """Fraction of the room's reachable floor swept by the disc at the estimated poses."""

    def __init__(self, room, body, start: int = 0):
        from gpvac.sim.continuous import room_floor

        floor = room_floor(room, body.radius, start)  # the world's raster, without a world
        self.floor = floor.floor.copy()  # row 0 = south, like the world frame
        self.res = floor.res
        self.start_pose = floor.start_pose  # where the robot of ``body`` stands at ``start``
        self.radius = body.radius
        self.swept = np.zeros_like(self.floor)
        self.total = max(int(self.floor.sum()), 1)
        self.count = 0
        n = int(math.ceil(self.radius / self.res)) + 1
        off = np.arange(-n, n + 1)
        self._di, self._dj = np.meshgrid(off, off, indexing="ij")
        self._last = None

    def add(self, x: float, y: float) -> None:
        if self._last is not None and math.hypot(x - self._last[0], y - self._last[1]) < 0.5 * self.res:
            return
        self._last = (x, y)
        i0, j0 = int(math.floor(y / self.res)), int(math.floor(x / self.res))
        ii, jj = i0 + self._di, j0 + self._dj
        cx, cy = (jj + 0.5) * self.res, (ii + 0.5) * self.res
        ny, nx = self.floor.shape
        inside = ((cx - x) ** 2 + (cy - y) ** 2 <= self.radius ** 2) & (ii >= 0) & (jj >= 0) & (ii < ny) & (jj < nx)
        ii, jj = ii[inside], jj[inside]
        new = self.floor[ii, jj] & ~self.swept[ii, jj]
        self.count += int(new.sum())
        self.swept[ii, jj] = True

    @property
    def coverage(self) -> float:
        return self.count / self.total
