"""Behaviors and the arbiter (Saphira/ARIA style).

Every control cycle each running behavior reads the robot's state and returns a
:class:`Desire` (a value and a strength on the channels it commands); one :class:`Arbiter`
resolves them into one command. :class:`PriorityArbiter` is ARIA's priority resolver,
:class:`FuzzyArbiter` Saphira's context-dependent blending.
"""

from gpvac.robot.behaviors._arbiter import Arbiter, Command, FuzzyArbiter, PriorityArbiter
from gpvac.robot.behaviors._basic import (CRUISE, Avoid, ConstantVelocity, DriveDistance, Escape,
                                          HoldHeading, Settle, Turn90Degrees, TurnBy, TurnTo,
                                          Wander, approach_speed, turn_rate_for)
from gpvac.robot.behaviors._behavior import Behavior, Parallel, Sequence, Timeout
from gpvac.robot.behaviors._desire import (AVERAGING_CHANNELS, CHANNELS, NOTHING, OVERRIDE_CHANNELS,
                                           Desire, Want, clamp_strength)
from gpvac.robot.behaviors._resolve import fuzzy_blend, resolve_fuzzy, resolve_priority

__all__ = [
    "Arbiter", "Command", "FuzzyArbiter", "PriorityArbiter",
    "CRUISE", "Avoid", "ConstantVelocity", "DriveDistance", "Escape", "HoldHeading", "Settle",
    "Turn90Degrees", "TurnBy", "TurnTo", "Wander", "approach_speed", "turn_rate_for",
    "Behavior", "Parallel", "Sequence", "Timeout",
    "AVERAGING_CHANNELS", "CHANNELS", "NOTHING", "OVERRIDE_CHANNELS", "Desire", "Want",
    "clamp_strength", "fuzzy_blend", "resolve_fuzzy", "resolve_priority",
]
