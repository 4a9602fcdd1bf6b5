"""Rooms, the numba grid simulator and the continuous world.

Public names load on first use, so ``import gpvac.sim`` stays cheap (numba loads only when
a simulator is touched).
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_EXPORTS = {
    "gpvac.sim.room": ("Room", "Pose", "HEADINGS"),
    "gpvac.sim.ascii_room": ("parse_ascii_room", "load_ascii_room", "format_ascii_room"),
    "gpvac.sim.rooms": ("load_room", "builtin_room_names"),
    "gpvac.sim.generate": ("generate_room",),
    "gpvac.sim.map_image": ("load_map_file",),
    "gpvac.sim.floor_plans": ("ipa_rooms",),
    "gpvac.sim.render": ("render_room_png",),
    "gpvac.sim.evaluate": ("FitnessCase", "cases_for", "GridEvaluator", "GridResults", "LawnEvaluator", "run_program",
        "fitness_values", "FITNESS_FUNCTIONS"),
}

#: A grid program runs until it has spent this many actions per reachable floor cell (the
#: default of every evaluation: ``[fitness] budget_factor``, ``gpvac run --budget``, compare's
#: ``grid_budget``).
DEFAULT_BUDGET_FACTOR = 2.5

__getattr__, __dir__, _names = lazy_names(__name__, _EXPORTS)
__all__ = ["DEFAULT_BUDGET_FACTOR", *_names]
