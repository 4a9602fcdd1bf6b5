"""Behaviors and the arbiter (Saphira/ARIA style).

Every control cycle each running behavior reads the robot's state and returns a
:class:`Desire` (a value and a strength on the channels it commands); one :class:`Arbiter`
resolves them into one command. :class:`PriorityArbiter` is ARIA's priority resolver,
:class:`FuzzyArbiter` Saphira's context-dependent blending.

Names load on first use (gpvac._lazy).
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "_arbiter": ("Arbiter", "Command", "FuzzyArbiter", "PriorityArbiter"),
    "_basic": ("CRUISE", "CREEP", "DECEL", "TURN_DECEL", "TURN_RATE", "Avoid", "DriveDistance", "Escape",
        "HoldHeading", "Settle", "TurnBy", "TurnTo", "Wander", "approach_speed", "turn_rate_for",
        "STOP_CLEARANCE", "HEADING_GAIN", "TURN_TOLERANCE", "StuckWatch", "stopping_speed"),
    "_behavior": ("Behavior",),
    "_desire": ("AVERAGING_CHANNELS", "CHANNELS", "NOTHING", "OVERRIDE_CHANNELS", "Desire", "Want", "clamp_strength"),
    "_resolve": ("fuzzy_blend", "resolve_fuzzy", "resolve_priority"),
    # what strategies build on: reading the sensors, steering helpers
    "_sensing": ("ECHO_FRACTION", "GRAZE_RANGE", "LIGHTS_LEFT", "LIGHTS_RIGHT", "LIGHTS_BACK", "LightMemory",
        "clearance_ahead", "clearance_side", "echo_points_world", "heading_error", "keep_off", "snap_heading",
        "sonar_pose_table", "wrap", "LIGHT_TURNED", "RECALL_KEEP", "RECALL_NEAR", "Recall", "light_point_table"),
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
