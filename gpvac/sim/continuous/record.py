"""What a world records of a run, read the same way from every world that keeps it (the
continuous world and MuJoCo's): the rasters in the pictures' orientation, coverage, its curve
and the true and odometry paths.

A world using :class:`RunRecord` keeps ``_map`` (a room floor with ``floor``, ``occ``,
``floor_cells`` and ``to_grid_rows``), ``_cleaned`` and ``_cleaned_count`` (the vacuumed fine
raster and its count on the reachable floor), ``_curve`` ((time, coverage) pairs) and
``_true_rows`` / ``_odom_rows`` ((x, y, theta) per control cycle).
"""

from __future__ import annotations

import numpy as np


class RunRecord:
    """The run's record, as read-only properties (copies: the world keeps its own)."""

    @property
    def reachable_floor(self) -> np.ndarray:
        """Fine raster (row 0 north) of the floor the robot can sweep from its start."""
        return self._map.to_grid_rows(self._map.floor).copy()

    @property
    def cleaned_raster(self) -> np.ndarray:
        """Fine raster (row 0 north) of every vacuumed fine cell."""
        return self._map.to_grid_rows(self._cleaned).copy()

    @property
    def obstacle_raster(self) -> np.ndarray:
        """Fine raster (row 0 north) of obstacles."""
        return self._map.to_grid_rows(self._map.occ).copy()

    @property
    def coverage(self) -> float:
        return self._cleaned_count / self._map.floor_cells

    @property
    def coverage_curve(self) -> list[tuple[float, float]]:
        return list(self._curve)

    @property
    def true_path(self) -> np.ndarray:
        return np.array(self._true_rows, dtype=float).reshape(-1, 3)

    @property
    def odom_path(self) -> np.ndarray:
        return np.array(self._odom_rows, dtype=float).reshape(-1, 3)
