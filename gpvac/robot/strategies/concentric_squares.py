"""Concentric Squares (the seed paper's second strategy): goals laid out from the room map.

The goals (see :mod:`gpvac.robot.strategies._layout`) are the corners of concentric
rectangles one robot width apart, so the straight lines between successive goals sweep the
room. Four behaviors, resolved by priority:

- **Avoid** (100): slows and turns away from an obstacle ahead before touching it (sonar and
  the front light modules: an obstacle a light sees is that light's range ahead, less what
  the robot drove since it came on; and what sonar and lights saw in the last 2 s nearby).
- **Straight** (60): turns the robot back onto the line from the last goal to the current one
  (strength grows with the distance off the line).
- **Seek** (50): turns toward the current goal, drives on (turning in place at corners) and
  moves on to the next goal when the current one is reached or passed.
- **Wander** (10): the default; cruise with a slowly varying random turn.

After an obstacle (Avoid active), Straight and Seek stay quiet until the robot has been free of
it for ``free_time`` seconds, so the sequence is the paper's: slow and turn away, wander until
free, then resume the line -- beyond the obstacle, so the space behind it is not neglected.
Uses the pose estimate (odometry, corrected by :mod:`gpvac.robot.localize` when enabled).
``concentric-squares-fuzzy`` runs the same behaviors under Saphira's fuzzy blending instead
of ARIA's priorities (see :func:`concentric_squares`).

Departures from the paper's text (one line each):

1. Goals: the map's structure is cut into rectangles, each swept by an inward spiral, joined by shortest paths; free-standing furniture is left to the behaviors (:mod:`._layout`).
2. Escape (110, not in the paper) backs off and turns after repeated wheel stalls, where nothing was seen.
3. Avoid remembers nearby sonar echoes and lit light modules for 2 s (:class:`~gpvac.robot.behaviors._sensing.Recall`): the sonar loses echoes within a foot and nothing looks at the front diagonals, so without it the robot turned beside an obstacle and drove into it.
4. A goal not reached in time (three times the straight-line time plus 20 s) is given up; at the end the spiral runs back out and in again until the time is up.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.body import LANE
from gpvac.robot.behaviors import CRUISE, Avoid, Behavior, Desire, Escape, FuzzyArbiter, PriorityArbiter, Wander
from gpvac.robot.behaviors import turn_rate_for
from gpvac.robot.behaviors import wrap
from gpvac.robot.strategies._layout import INSET, concentric_goals


class GoalTrack:
    """The shared goal list: the current goal, the previous one, and moving on."""

    def __init__(self, goals, start_xy, reach: float = 0.15, slack: float = 20.0, cruise: float = CRUISE,
                 repeat: bool = True):
        self.goals = [tuple(map(float, g)) for g in goals]
        self.repeat = repeat and len(self.goals) > 1
        self.laps = 0
        self.index = 0
        self.previous = tuple(map(float, start_xy))
        self.reach = reach
        self.slack = slack
        self.cruise = cruise
        self.deadline = math.inf
        self.skipped = 0

    @property
    def done(self) -> bool:
        return self.index >= len(self.goals)

    @property
    def goal(self) -> tuple[float, float] | None:
        return None if self.done else self.goals[self.index]

    def _arm(self, now: float, here) -> None:
        if not self.done:
            self.deadline = now + 3.0 * math.dist(here, self.goal) / self.cruise + self.slack

    def advance(self, now: float, here) -> None:
        self.previous = self.goal
        self.index += 1
        if self.done and self.repeat:  # run the spiral back out, and in again, ...
            self.goals.reverse()
            self.index = 1
            self.laps += 1
        self._arm(now, here)

    def check(self, now: float, here) -> None:
        """Move on when the goal is reached, passed along the line, or overdue."""
        if self.done:
            return
        if self.deadline == math.inf:
            self._arm(now, here)
        gx, gy = self.goal
        px, py = self.previous
        sx, sy = gx - px, gy - py
        seg = math.hypot(sx, sy)
        passed = seg > 1e-6 and ((here[0] - px) * sx + (here[1] - py) * sy) / seg > seg + 0.05
        if math.dist(here, (gx, gy)) < self.reach or passed:
            self.advance(now, here)
        elif now > self.deadline:
            self.skipped += 1
            self.advance(now, here)


class _Quiet:
    """Shared obstacle context: True while the robot is not yet free of the last obstacle."""

    def __init__(self, avoid: Avoid, free_time: float):
        self.avoid, self.free_time = avoid, free_time

    def factor(self, now: float) -> float:
        since = now - self.avoid.last_active_time
        if since >= self.free_time:
            return 1.0
        return 0.0


class Seek(Behavior):
    """Turn toward the current goal and drive on; turn in place when facing far off."""

    def __init__(self, track: GoalTrack, quiet: _Quiet, cruise: float = CRUISE):
        self.track, self.quiet, self.cruise = track, quiet, cruise

    def update(self, state) -> Desire:
        x, y, th = state.pose
        self.track.check(state.time, (x, y))
        goal = self.track.goal
        if goal is None:
            return Desire(speed=0.0, turn=0.0)
        k = self.quiet.factor(state.time)
        if k <= 0:
            return Desire()
        err = wrap(math.atan2(goal[1] - y, goal[0] - x) - th)
        dist = math.dist((x, y), goal)
        speed = self.cruise * max(0.0, math.cos(err)) ** 4 if abs(err) < 1.0 else 0.0
        speed = min(speed, max(0.08, 0.8 * dist))
        return Desire(speed=(speed, k), turn=(turn_rate_for(err), k))

    def is_finished(self) -> bool:
        return self.track.done


class _InContext(Behavior):
    """``inner`` with the strengths of its speed and turn wants scaled by ``context(state)``
    in [0, 1] (Saphira's context of activity, for the fuzzy arbiter)."""

    def __init__(self, inner: Behavior, context):
        self.inner, self.context = inner, context
        self.name = inner.label

    def initialize(self, state) -> None:
        self.inner.initialize(state)

    def update(self, state) -> Desire:
        d = self.inner.update(state)
        c = self.context(state)
        scaled = {ch: (None if (w := d.get(ch)) is None else (w.value, w.strength * c, w.spread))
                  for ch in ("speed", "turn")}
        return Desire(speed=scaled["speed"], turn=scaled["turn"], max_speed=d.max_speed, max_turn=d.max_turn)

    def is_finished(self) -> bool:
        return self.inner.is_finished()

    def end(self, interrupted: bool) -> None:
        self.inner.end(interrupted)


class Straight(Behavior):
    """Turn back toward the line between the previous goal and the current one."""

    def __init__(self, track: GoalTrack, quiet: _Quiet, full_at: float = 0.25, lookahead: float = 0.5):
        self.track, self.quiet, self.full_at, self.lookahead = track, quiet, full_at, lookahead

    def update(self, state) -> Desire:
        goal = self.track.goal
        if goal is None:
            return Desire()
        x, y, th = state.pose
        px, py = self.track.previous
        sx, sy = goal[0] - px, goal[1] - py
        seg = math.hypot(sx, sy)
        if seg < 1e-6:
            return Desire()
        ux, uy = sx / seg, sy / seg
        cross = (x - px) * (-uy) + (y - py) * ux  # + = left of the line
        line_heading = math.atan2(uy, ux)
        err = wrap(line_heading - th)
        if abs(err) > 1.0:  # facing away from the line's direction: leave it to Seek
            return Desire()
        want = wrap(line_heading - math.atan2(cross, self.lookahead))
        strength = min(abs(cross) / self.full_at, 1.0) * self.quiet.factor(state.time)
        if strength <= 0:
            return Desire()
        return Desire(turn=(turn_rate_for(wrap(want - th)), strength))


def concentric_squares(room, start_xy, *, start: int = 0, seed: int = 0, lane: float = LANE,
                       inset: float = INSET, cruise: float = CRUISE, free_time: float = 2.0,
                       goals=None, arbiter: str = "priority", recall: bool = True):
    """The arbiter for Concentric Squares in ``room`` starting at ``start_xy`` (room frame).

    ``arbiter``: ``"priority"`` (ARIA's priorities, as listed in the module doc) or ``"fuzzy"``
    (Saphira's context-dependent blending: the same behaviors, each want weighted by its
    context -- Escape's when it is active; Avoid's turn by its own urgency; Straight and Seek
    by "free of obstacles" times "Avoid not turning"; Wander by "not free yet" times
    "Avoid not turning" -- and blended by :class:`~gpvac.robot.behaviors.FuzzyArbiter`).
    ``recall=False`` turns Avoid's short memory off (the build before it, for comparison)."""
    if arbiter not in ("priority", "fuzzy"):
        raise ValueError(f"arbiter must be 'priority' or 'fuzzy', got {arbiter!r}")
    if goals is None:
        goals = concentric_goals(room, start_xy, start, lane, inset)
    track = GoalTrack(goals, start_xy, cruise=cruise)
    avoid = Avoid(cruise=cruise, lights=True, bumps=True, recall=recall)
    quiet = _Quiet(avoid, free_time)
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0xC5]))
    escape = Escape(rng)
    seek = Seek(track, quiet, cruise)
    straight = Straight(track, quiet)
    wander = Wander(rng, speed=cruise * 0.8, turn_sd=0.25)
    if arbiter == "priority":
        arb = PriorityArbiter([(escape, 110), (avoid, 100), (straight, 60), (seek, 50), (wander, 10)])
    else:
        def calm(state):
            return 0.0 if escape.active else 1.0 - avoid.level

        arb = FuzzyArbiter([(escape, 0), (_InContext(avoid, lambda s: 0.0 if escape.active else 1.0), 0),
                            (_InContext(straight, calm), 0), (_InContext(seek, calm), 0),
                            (_InContext(wander, lambda s: calm(s) * (1.0 - quiet.factor(s.time))), 0)])
    arb.track = track
    return arb
