"""What a simulated robot world takes from the robot's side: the lighting its light modules
work under and the velocity command, clipped to the body's limits. The continuous world and
MuJoCo's world both inherit it (``self.body`` and ``self._cmd`` are theirs)."""

from __future__ import annotations

import math

from gpvac.sim.continuous._body import LIGHT_RANGES


class WorldFront:
    """The lighting setting (a key of ``LIGHT_RANGES``, checked), the light modules' range
    under it, and the (v, w) command."""

    @property
    def lighting(self) -> str:
        return self._lighting

    @lighting.setter
    def lighting(self, value: str) -> None:
        if value not in LIGHT_RANGES:
            raise ValueError(f"lighting must be one of {', '.join(map(repr, LIGHT_RANGES))}, got {value!r}")
        self._lighting = value

    @property
    def light_range(self) -> float:
        return LIGHT_RANGES[self._lighting]

    @property
    def command(self) -> tuple[float, float]:
        """The clipped (v, w) command in force."""
        return self._cmd

    def set_command(self, v: float, w: float) -> None:
        """Desired translational (m/s) and rotational (rad/s) velocity, clipped to the limits."""
        v, w = float(v), float(w)
        if not (math.isfinite(v) and math.isfinite(w)):
            raise ValueError(f"velocity command must be finite, got v={v!r}, w={w!r}")
        b = self.body
        self._cmd = (min(max(v, -b.max_speed), b.max_speed), min(max(w, -b.max_rot_speed), b.max_rot_speed))
