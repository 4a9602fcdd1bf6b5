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
    "load_map_file": "gpvac.sim.map_image", "ipa_rooms": "gpvac.sim.map_image",
    "render_room_png": "gpvac.sim.render",
    "FitnessCase": "gpvac.sim.evaluate", "cases_for": "gpvac.sim.evaluate",
    "GridEvaluator": "gpvac.sim.evaluate", "GridResults": "gpvac.sim.evaluate",
    "LawnEvaluator": "gpvac.sim.evaluate", "run_program": "gpvac.sim.evaluate",
    "fitness_values": "gpvac.sim.evaluate", "FITNESS_FUNCTIONS": "gpvac.sim.evaluate",
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _EXPORTS)
