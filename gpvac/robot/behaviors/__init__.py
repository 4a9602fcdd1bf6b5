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
    "Arbiter": "_arbiter", "Command": "_arbiter", "FuzzyArbiter": "_arbiter",
    "PriorityArbiter": "_arbiter",
    "CRUISE": "_basic", "CREEP": "_basic", "DECEL": "_basic", "TURN_DECEL": "_basic",
    "TURN_RATE": "_basic", "Avoid": "_basic", "DriveDistance": "_basic",
    "Escape": "_basic", "HoldHeading": "_basic", "Settle": "_basic",
    "TurnBy": "_basic", "TurnTo": "_basic", "Wander": "_basic", "approach_speed": "_basic",
    "turn_rate_for": "_basic",
    "Behavior": "_behavior",
    "AVERAGING_CHANNELS": "_desire", "CHANNELS": "_desire", "NOTHING": "_desire",
    "OVERRIDE_CHANNELS": "_desire", "Desire": "_desire", "Want": "_desire",
    "clamp_strength": "_desire",
    "fuzzy_blend": "_resolve", "resolve_fuzzy": "_resolve", "resolve_priority": "_resolve",
    # what strategies build on: reading the sensors, steering helpers
    "ECHO_FRACTION": "_sensing", "GRAZE_RANGE": "_sensing", "LIGHTS_LEFT": "_sensing", "LIGHTS_RIGHT": "_sensing",
    "LIGHTS_BACK": "_sensing",
    "LightMemory": "_sensing", "clearance_ahead": "_sensing", "clearance_side": "_sensing",
    "echo_points_world": "_sensing", "heading_error": "_sensing", "keep_off": "_sensing",
    "snap_heading": "_sensing", "sonar_pose_table": "_sensing", "wrap": "_sensing",
    "STOP_CLEARANCE": "_basic", "HEADING_GAIN": "_basic", "TURN_TOLERANCE": "_basic", "StuckWatch": "_basic", "stopping_speed": "_basic",
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
