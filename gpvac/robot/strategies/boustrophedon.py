"""Boustrophedon: a map-based coverage planner, the strong modern baseline.

The data passes one way through three modules: the planning geometry
(:mod:`~gpvac.robot.strategies._boustrophedon_space`: the c-space of the known map, its
boustrophedon cells (Choset & Pignon, as the IPA coverage-planning benchmark's boustrophedon
explorer does) and their lanes one robot width apart), the route through it
(:mod:`~gpvac.robot.strategies._boustrophedon_route`: each cell swept back and forth,
north-south or east-west where that is markedly quicker, cells visited nearest-first and
joined by shortest paths; the floor those lanes would leave even if driven exactly, corners
and steps of the cells' edges, visited nearest-first after them), and the drive (this
module). It is executed like every other strategy: behaviors under one priority arbiter,
through the same control loop, on SimRobot, the emulator or a Pioneer:

- **Escape** (110): backs off and turns after repeated wheel stalls.
- **Avoid** (100): slows for obstacles ahead (sonar and light sensors), stopping ``STOP_AT``
  (3 cm) short of them.
- **FollowPath** (50): goal seeking along the waypoints: turns in place toward the next one
  when facing far off it, otherwise drives on, steering back onto the line between the
  waypoints (but never toward a side whose light modules are lit, and gently away from it,
  ``LIT_AWAY``: the estimate may be off toward that wall) and slowing to stop at each turn. A waypoint counts when reached (within
  ``reach``, ``REACH`` = 5 cm), passed along its line, or given up (overdue, blocked ahead for 4 s, or the
  wheels stalled on the way: the map or the estimate is off there). When the straight way to
  the next waypoint is not clear on the map (after a give-up, or on the leftover pass) it goes
  round by a shortest path; a way round that fails is tried again, up to ``tries`` times.
  Held in place for ``stuck`` seconds (an obstacle between it and its waypoint that the map
  does not show where the estimate puts it), it backs off 0.12 m and gives the waypoint up;
  stuck at the same spot a third time, it backs off 0.30 m and leaves the waypoints within
  0.8 m of it for later.
- **The leftover pass.** FollowPath keeps the floor it believes it has swept (a 0.20 m disc
  at each pose estimate, :class:`SweptMap`); when the list is done, the plan's router gives
  waypoints over what is left (nearest first), and only when nothing is left is the plan run
  again backwards.

Uses the pose estimate (odometry corrected against the map by :mod:`gpvac.robot.localize`),
with :data:`LOCALIZER`'s settings: a heading within 20 degrees of a wall's is corrected (its
many turns in place leave it up to 12 degrees off, beyond the default 6), a position up to
0.5 m off, a front light coming on at a map face re-anchors the position along the heading,
and the sonar echoes of the last 3 s are matched against the map (``scan``, shift and turn
within 0.15 rad): door frames, corners and furniture ends fix the position along a lane,
which wall lines alone do not (a corridor's walls fix only the position across it), and a
heading knocked off by a collision comes back without a long wall in view. With the estimate
that close to the truth, the lanes keep only 2 cm from the obstacles.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.body import LANE, RADIUS, TURN_RATE
from gpvac.robot.behaviors import CRUISE, Avoid, Behavior, Desire, Escape, PriorityArbiter
from gpvac.robot.behaviors import STOP_CLEARANCE, clearance_side, stopping_speed, turn_rate_for
from gpvac.robot.behaviors import GRAZE_RANGE, LIGHTS_BACK, LIGHTS_LEFT, LIGHTS_RIGHT, LightMemory, wrap
from gpvac.robot.strategies._boustrophedon_route import plan

#: A waypoint counts as reached this close (m), and Avoid stops this far (m) short of what is
#: ahead: a lane ends a few centimetres from the wall it runs into, so no strip is left along
#: the walls the lanes run into.
REACH = 0.05
STOP_AT = 0.03
#: While a side light module is lit (a wall or furniture within its range beside the robot:
#: the estimate may be off toward it), FollowPath's heading error is held at least this far
#: (rad) away from that side: gently enough that a lane along a wall (1 cm off it by the plan)
#: is driven without the heading leaving ``face`` of the lane, which would stop the robot to
#: turn back in place.
LIT_AWAY = 0.1
#: Under half light a side module is lit a foot from every wall swept along, which says
#: nothing of a graze (as in ``keep_off``); a side sonar gap under this (m) says it instead.
SONAR_GRAZE = 0.05
#: The localizer's settings for this strategy (see the module doc).
LOCALIZER = {"axis_tolerance": math.radians(20), "max_offset": 0.5, "contact": True, "scan": True,
             "scan_turn": 0.15}


class FollowPath(Behavior):
    """Drive through ``waypoints`` in order (see the module docstring)."""

    def __init__(self, waypoints, start_xy, cruise: float = CRUISE, reach: float = 0.12,
                 face: float = 0.35, slack: float = 12.0, repeat: bool = True, line_gain: float = 1.5,
                 router=None, stuck: float = 5.0, tries: int = 3, swept_radius: float = 0.20):
        self.router = router
        self.lights = LightMemory()
        self.plan = [tuple(map(float, g)) for g in waypoints]
        self.goals = list(self.plan)
        self.detour: list[tuple[float, float]] = []  # the way round to goals[index]
        self.previous = tuple(map(float, start_xy))
        self.index = 0
        self.cruise = cruise
        self.reach = reach
        self.face = face
        self.slack = slack
        self.repeat = repeat and len(self.goals) > 1
        self.line_gain = line_gain
        self.stuck = stuck
        self.tries = tries
        self.deadline = math.inf
        self.skipped = 0
        self.stucks = 0
        self.laps = 0
        self.passes = 0  # passes over the leftovers of the estimated swept map
        self._blocked = 0
        self._stalls = 0  # stall cycles on the way to this waypoint: it cannot be reached
        self._tries = 0  # routes tried to goals[index]
        self._anchor = None  # (x, y, time) where the robot last made progress
        self._backing = None  # (x, y, time, how far, again) of a back-off after being stuck
        self._stuck_at: list[tuple[float, float]] = []  # where the robot was stuck lately
        self.swept = None if router is None else SweptMap(router.floor.shape, router.res, swept_radius)

    @property
    def done(self) -> bool:
        return self.index >= len(self.goals)

    @property
    def goal(self):
        """The point driven to now (the next point of a detour, or the next waypoint)."""
        if self.done:
            return None
        return self.detour[0] if self.detour else self.goals[self.index]

    def _arm(self, now: float, here) -> None:
        self._blocked = 0
        self._stalls = 0
        if not self.done:
            d = math.dist(here, self.goal)
            self.deadline = now + 2.5 * d / self.cruise + self.slack

    def _next_goal(self, here) -> None:
        """On to the next waypoint; at the end, over the leftovers or the plan backwards."""
        self.index += 1
        self._tries = 0
        if not self.done:
            return
        more = [] if self.swept is None else self.router.leftovers(self.swept.mask, here)
        if more:
            self.goals, self.index = more, 0
            self.passes += 1
        elif self.repeat:
            self.goals, self.index = self.plan[::-1], 0
            self.plan = self.goals
            self.laps += 1

    def _route(self, now: float, here) -> None:
        """Go round when the straight way from ``here`` to the waypoint is not clear on the map."""
        self.detour = []
        if self.router is not None and not self.done and not self.router.clear(here, self.goal):
            self.detour = self.router.route(here, self.goal)[:-1]
            self._tries += 1
        self._arm(now, here)

    def _give_up(self, now: float, here) -> None:
        self.skipped += 1
        if not (self.detour and self._tries < self.tries):
            self._next_goal(here)  # else: another way round to the same waypoint
        self.previous = here
        self._route(now, here)

    def update(self, state) -> Desire:
        x, y, th = state.pose
        here = (x, y)
        if self.swept is not None:
            self.swept.mark(x, y)
        self._stalls += any(state.stall)
        if self.deadline == math.inf:
            self._route(state.time, here)
        for _ in range(8):  # waypoints reached (or passed) this cycle; a few at most
            if self.done:
                break
            gx, gy = self.goal
            px, py = self.previous
            sx, sy = gx - px, gy - py
            seg = math.hypot(sx, sy)
            passed = seg > 1e-6 and ((x - px) * sx + (y - py) * sy) / seg > seg + 0.03
            if math.dist(here, (gx, gy)) < self.reach or passed:
                self.previous = (gx, gy)
                if self.swept is not None:
                    self.swept.mark(gx, gy)
                if self.detour:
                    self.detour.pop(0)
                    self._arm(state.time, here)
                else:
                    self._next_goal(here)
                    self._route(state.time, here)
            elif state.time > self.deadline or self._blocked > 40 or self._stalls >= 3:
                self._give_up(state.time, here)
                break
            else:
                break
        if self.done:
            return Desire(speed=0.0, turn=0.0)
        # no progress for `stuck` seconds (held between an obstacle and the way to the
        # waypoint): back off, give the waypoint up and go on from where the robot is
        if self._anchor is None or math.dist(here, self._anchor[:2]) > 0.08:
            self._anchor = (x, y, state.time)
        elif self._backing is None and state.time - self._anchor[2] > self.stuck:
            self.stucks += 1
            again = sum(math.dist(here, p) < 0.3 for p in self._stuck_at)
            self._stuck_at = self._stuck_at[-5:] + [here]
            self._backing = (x, y, state.time, 0.12 if again < 2 else 0.30, again >= 2)
        if self._backing is not None:
            bx, by, bt, back, again = self._backing
            if (math.dist(here, (bx, by)) < back and state.time - bt < 1.0 + 10 * back
                    and not state.lights & LIGHTS_BACK):
                return Desire(speed=-0.10, turn=0.0)
            self._backing = None
            self._anchor = (x, y, state.time)
            if again:
                # stuck here for the third time: the map and the estimate disagree here; leave
                # the waypoints near it for later (the leftover pass)
                self.detour = []
                while (self.index < len(self.goals) - 1
                       and math.dist((bx, by), self.goals[self.index]) < 0.8):
                    self.index += 1
                self._stuck_at = []
            self._give_up(state.time, here)
            if self.done:
                return Desire(speed=0.0, turn=0.0)
        gx, gy = self.goal
        px, py = self.previous
        dist = math.dist(here, (gx, gy))
        err = wrap(math.atan2(gy - y, gx - x) - th)
        if abs(err) > self.face:
            self._blocked = 0
            return Desire(speed=0.0, turn=turn_rate_for(err))
        # steer back onto the line previous -> goal
        sx, sy = gx - px, gy - py
        seg = math.hypot(sx, sy)
        if seg > 1e-6:
            cross = ((x - px) * (-sy) + (y - py) * sx) / seg  # + = left of the line
            want = wrap(math.atan2(sy, sx) - math.atan2(self.line_gain * cross, 0.5))
            if abs(wrap(want - th)) < 1.2:
                err = wrap(want - th)
        # a wall grazing one side (a light module there lit under standard light; the side
        # sonar's gap under half light): the estimate is off toward it, so never steer further
        # into it
        if state.light_range <= GRAZE_RANGE:
            left, right = state.lights & LIGHTS_LEFT, state.lights & LIGHTS_RIGHT
        else:  # half light: the side sonar's gap says it instead
            left, right = clearance_side(state, 1) < SONAR_GRAZE, clearance_side(state, -1) < SONAR_GRAZE
        if left and err > -LIT_AWAY:
            err = -LIT_AWAY
        elif right and err < LIT_AWAY:
            err = LIT_AWAY
        speed = min(self.cruise, stopping_speed(dist, self.cruise)) * max(0.0, math.cos(err)) ** 2
        if self.lights.clearance(state) <= STOP_CLEARANCE + 0.01 or any(state.stall):
            self._blocked += 1  # something the map does not show (or a pose error) in the way
        else:
            self._blocked = 0
        return Desire(speed=speed, turn=max(-TURN_RATE, min(TURN_RATE, turn_rate_for(err) if abs(err) > 0.1 else 2.5 * err)))

    def is_finished(self) -> bool:
        return self.done


class SweptMap:
    """The floor the robot believes it has swept: a disc of ``radius`` at each pose estimate."""

    def __init__(self, shape, res: float, radius: float):
        self.mask = np.zeros(shape, dtype=bool)
        self.res = res
        n = int(math.ceil(radius / res))
        di, dj = np.mgrid[-n:n + 1, -n:n + 1]
        keep = (di * di + dj * dj) * res * res <= radius * radius
        self._di, self._dj = di[keep], dj[keep]
        self._last = None

    def mark_line(self, a, b, step: float = 0.02) -> None:
        """Mark the discs along the straight way from ``a`` to ``b``."""
        n = max(1, int(math.ceil(math.dist(a, b) / step)))
        for k in range(n + 1):
            self.mark(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n)

    def mark(self, x: float, y: float) -> None:
        if self._last is not None and math.dist(self._last, (x, y)) < 0.02:
            return
        self._last = (x, y)
        i = self._di + int(y / self.res)
        j = self._dj + int(x / self.res)
        ok = (i >= 0) & (j >= 0) & (i < self.mask.shape[0]) & (j < self.mask.shape[1])
        self.mask[i[ok], j[ok]] = True


def boustrophedon(room, start_xy, *, start: int = 0, seed: int = 0, cruise: float = CRUISE,
                  lane: float = LANE, radius: float = RADIUS, waypoints=None) -> PriorityArbiter:
    """The arbiter for the boustrophedon planner in ``room`` from ``start_xy`` (room frame).

    Raises :class:`gpvac.errors.GpvacError` when the map has no floor the robot can reach."""
    router = None
    if waypoints is None:
        waypoints, router = plan(room, start_xy, start=start, radius=radius, lane=lane, router=True)
        # the floor the lanes would leave even if driven exactly: visited after them
        ideal = SweptMap(router.floor.shape, router.res, 0.20)
        for a, b in zip(waypoints[:-1], waypoints[1:]):
            ideal.mark_line(a, b)
        waypoints = waypoints + router.leftovers(ideal.mask, waypoints[-1])
    follow = FollowPath(waypoints, start_xy, cruise=cruise, router=router, reach=REACH)
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0xB0]))
    arb = PriorityArbiter([(Escape(rng), 110), (Avoid(turn=False, cruise=cruise, lights=True, bumps=True,
                                                           stop_clearance=STOP_AT), 100), (follow, 50)])
    arb.track = follow
    return arb
