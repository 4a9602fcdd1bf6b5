"""Rooms, the numba grid simulator and the continuous world.

Public names load on first use, so ``import gpvac.sim`` stays cheap (numba loads only when
a simulator is touched).
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_EXPORTS = {
    "Room": "gpvac.sim.room", "Pose": "gpvac.sim.room", "HEADINGS": "gpvac.sim.room",
    "parse_ascii_room": "gpvac.sim.ascii_room", "load_ascii_room": "gpvac.sim.ascii_room",
    "format_ascii_room": "gpvac.sim.ascii_room",
    "load_room": "gpvac.sim.rooms", "builtin_room_names": "gpvac.sim.rooms",
    "generate_room": "gpvac.sim.generate",
    "load_map_file": "gpvac.sim.map_image", "ipa_rooms": "gpvac.sim.floor_plans",
    "render_room_png": "gpvac.sim.render",
    "FitnessCase": "gpvac.sim.evaluate", "cases_for": "gpvac.sim.evaluate",
    "GridEvaluator": "gpvac.sim.evaluate", "GridResults": "gpvac.sim.evaluate",
    "LawnEvaluator": "gpvac.sim.evaluate", "run_program": "gpvac.sim.evaluate",
    "fitness_values": "gpvac.sim.evaluate", "FITNESS_FUNCTIONS": "gpvac.sim.evaluate",
}

#: A grid program runs until it has spent this many actions per reachable floor cell (the
#: default of every evaluation: ``[fitness] budget_factor``, ``gpvac run --budget``, compare's
#: ``grid_budget``).
DEFAULT_BUDGET_FACTOR = 2.5

__getattr__, __dir__, _names = lazy_names(__name__, _EXPORTS)
__all__ = ["DEFAULT_BUDGET_FACTOR", *_names]
