"""A position servo that stops on its target: the firmware's HEAD / DHEAD (and MOVE) controller.

The continuous world changes a velocity toward its command by at most ``accel * h`` in a
sub-step of ``h`` seconds and moves by the mean of the velocities at both ends of the
sub-step (see ``_kernels.advance``). A servo that picks its command once per 100 ms SIP cycle
from a braking curve ``sqrt(2 a e)`` cannot stop on target under that limit: it swings past
by several degrees and creeps back. A real Pioneer runs its servo loop far faster than its SIP
cycle. :func:`servo_speed` is that loop, run once per world sub-step (:data:`SERVO_STEP`),
and it plans its braking in the same discrete steps the world takes:

- It chooses the speed ``u1`` to reach by the end of the next step, as fast as the limits
  allow, but only so fast that after the step the robot can still brake to a stop, one
  ``accel * h`` decrement per step, without passing the target.
- The braking distance from speed ``u`` in steps of ``h`` is
  ``D(u) = h * (u/2 + m*u - a*h*m*(m+1)/2)`` with ``m = floor(u / (a*h))``: the exact sum
  of the trapezoids the world integrates, so the plan holds to rounding.
- It plans that braking at :data:`BRAKE_FRACTION` of the limit and keeps the rest in
  reserve for the encoders' scale error, so the robot stops short by a hair and creeps on.
- If even the hardest braking cannot stop in time (the target moved behind the robot), it
  brakes as hard as it can and comes back.

Nothing here changes how the world answers a plain velocity command; only a client's HEAD,
DHEAD or MOVE goes through this servo. Pure functions of floats: no state, no I/O.
"""

from __future__ import annotations

import math

#: The servo's control period (s): one world sub-step (``world.MAX_SUBSTEP``).
SERVO_STEP = 0.02
#: Below this error (rad or m) and at rest the servo holds still.
SERVO_DEADBAND = 1e-4
#: The servo plans to brake at this fraction of the acceleration limit. The encoders it
#: steers by see the wheels through a scale error of about 1 %, so a plan made at the full
#: limit could end a little past the target; the spare braking absorbs that.
BRAKE_FRACTION = 0.9


def braking_distance(speed: float, accel: float, step: float) -> float:
    """How far a robot at ``speed`` (>= 0) travels while braking at ``accel`` in steps of ``step``."""
    if speed <= 0.0:
        return 0.0
    dv = accel * step
    m = math.floor(speed / dv)
    return step * (0.5 * speed + m * speed - 0.5 * dv * m * (m + 1))


def servo_speed(error: float, speed: float, accel: float, max_speed: float,
                step: float = SERVO_STEP) -> float:
    """The velocity to command for the next ``step`` so the robot stops ``error`` ahead of it.

    ``error``: signed distance (rad or m) still to go; ``speed``: the current velocity in the
    same sign convention; ``accel``: the acceleration limit (> 0); ``max_speed``: the speed
    limit (>= 0). Returns a velocity the world can reach within one step.
    """
    if not (accel > 0 and step > 0):
        raise ValueError(f"servo_speed needs accel > 0 and step > 0, got accel={accel!r}, step={step!r}")
    sign = 1.0 if error >= 0 else -1.0
    dist, u0 = abs(error), sign * speed  # work in the direction of the target
    dv = accel * step
    if dist < SERVO_DEADBAND and abs(u0) <= dv:
        return 0.0
    lo, hi = u0 - dv, min(u0 + dv, max(0.0, max_speed))
    hi = max(hi, lo)  # above the limit already: slow down as fast as allowed

    brake = accel * BRAKE_FRACTION

    def reach(u1: float) -> float:  # how far this step and the planned braking after it go
        return 0.5 * (u0 + u1) * step + braking_distance(u1, brake, step)

    if reach(hi) <= dist:
        best = hi
    elif reach(lo) > dist:
        best = lo  # cannot stop in time: brake hardest
    else:
        best = _solve(reach, lo, hi, dist, u0, brake, step)
    return sign * best


def _solve(reach, lo: float, hi: float, dist: float, u0: float, brake: float, step: float) -> float:
    """The largest u1 in [lo, hi] with reach(u1) <= dist (reach is increasing and piecewise linear)."""
    dv = brake * step
    # u1 <= 0: no braking needed afterwards, reach = (u0 + u1) * step / 2
    if hi <= 0.0 or reach(0.0) > dist:
        return min(hi, max(lo, 2.0 * dist / step - u0))
    # u1 in [m*dv, (m+1)*dv): reach = step*u0/2 + step*u1*(1+m) - dv*step*m*(m+1)/2
    m = math.floor(hi / dv)
    while m >= 0:
        u1 = (dist - 0.5 * step * u0 + 0.5 * dv * step * m * (m + 1)) / (step * (1 + m))
        if u1 >= m * dv:  # the root lies in this piece (reach is continuous across pieces)
            return min(hi, max(lo, u1))
        m -= 1
    return max(lo, 0.0)
