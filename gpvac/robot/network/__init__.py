"""The network controller: a small feed-forward or recurrent network from the Pioneer's
sensors to its velocity command, the controller that neuroevolution evolves
(``[genome] kind = "network"`` in a run config, ``experiments/neuro.toml``).

- :mod:`.shape` -- the inputs, outputs, the weight layout, the genome and its checks
- :mod:`.kernels` -- numba: the forward pass and the drive loop in the continuous world
- :mod:`.behavior` -- :class:`NetworkBehavior`, the plain-Python twin through SimRobot
  (and what ``gpvac simulate``, ``compare`` and ``deploy`` run)
- :mod:`.drive` -- :class:`PreparedWorld`: one fresh world, many runs of the drive loop
  (``gpvac.evolve.neuro`` scores genomes on situated cases with it)

Names load on first use (gpvac._lazy).
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "shape": ("KIND", "N_OUTPUTS", "NetworkShape", "check_body", "check_weights", "genome_dict", "genome_from_dict", "initial_scale"),
    "behavior": ("NetworkBehavior", "features_py", "forward_py", "network_arbiter"),
    "drive": ("PreparedWorld", "cycles_for"),
}


__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
