"""vacuum-4 in the situated kernel: the numba twins of ``ProgramBehavior``'s vacuum-4 parts
(``gpvac.robot.strategies.evolved``, ``_program_maps.GridMaps``), pure over arrays and scalars.

``_kernel.run_program`` calls :func:`lane_target` where a ``lane_forward`` starts and steers
its drive onto the lane as goto_uncleaned's (it is a run, as ``forward_until_obstacle``, in
every other respect: the hook is the lines marked "vacuum-4" there). The map sensors ``if_cleaned_left`` / ``if_cleaned_right`` are three lines
of ``_steps._sense`` (a cleaned-map lookup one cell across, as ``if_cleaned_ahead`` is one
ahead); the walk reads them without stopping a flow, as ``ProgramBehavior`` does. The
meanings and their numbers are the primitive table's (``gpvac.primitives.vacuum``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from gpvac.primitives import vacuum as V
from gpvac.robot.situated._steps import _key, _map_get

LANE = V.LANE_FORWARD
RUN_CELLS = V.RUN_CELLS


@njit(cache=True)
def lane_target(px, py, h, cell, cleaned_map, margin):
    """``GridMaps.lane_target`` for the pose estimate (px, py) and the snapped heading ``h``:
    the centre of the lane's last cell -- from the robot's cell, one cell, and one more for
    each next cell not in the cleaned map, at most ``RUN_CELLS``."""
    dx = int(np.rint(math.cos(h)))
    dy = int(np.rint(math.sin(h)))
    kx = _key(px, cell)
    ky = _key(py, cell)
    n = 1
    while n < RUN_CELLS and not _map_get(cleaned_map, margin, kx + (n + 1) * dx, ky + (n + 1) * dy):
        n += 1
    return (kx + n * dx + 0.5) * cell, (ky + n * dy + 0.5) * cell
