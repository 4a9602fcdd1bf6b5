"""The ActivMedia Pioneer itself: what the rest of gpvac.robot needs to drive one.

- :mod:`~gpvac.robot.pioneer.p2os` -- the PSOS / P2OS / AROS serial protocol as a sans-I/O
  codec (framing, commands, packets, the handshake as a transition table)
- :mod:`~gpvac.robot.pioneer.models` -- ``pioneer1`` (default), ``p2dx``, ``p3dx``: conversion
  factors, sizes, limits, sonar poses, firmware commands
- :mod:`~gpvac.robot.pioneer.driver` -- :class:`Pioneer`, the driver over any pyserial URL
- :mod:`~gpvac.robot.pioneer.emulator` -- :class:`VirtualPioneer`, the same protocol served
  from the continuous world over a pty or TCP (its firmware model in ``_firmware.py``)

Names load on first use.
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "driver": ("Pioneer",),
    "emulator": ("VirtualPioneer",),
    "models": ("DEFAULT_MODEL", "MODELS", "P2DX", "P3DX", "PIONEER1", "RobotModel", "get_model",
        "model_for_subclass"),
    "_robot_state": ("SipState",),
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
