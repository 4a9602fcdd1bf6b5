"""The control loop: one cycle per robot state update, behaviors -> arbiter -> robot.

Strategy: the loop is clocked by the robot itself (``robot.wait_state()`` returns once per
SIP, or once per simulated 100 ms for SimRobot), so it runs unchanged on an emulator that
goes faster than real time. Each cycle it times three epochs (waiting for the state,
behaviors + arbiter, sending) like a watchdog; when behaviors + send take longer than the
robot's cycle the cycle counts as an overrun and is logged with its epochs. Whatever ends
the run -- the time is up, every behavior finished, ``should_stop()``, Ctrl-C or an error --
the arbiter's behaviors are ended and the robot is told to stop.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

log = logging.getLogger("gpvac.robot.control")


@dataclass
class LoopStats:
    """What one run of the loop did (``reason``: time, done, stopped, interrupted, error)."""

    cycles: int = 0
    robot_time: float = 0.0
    wall_time: float = 0.0
    distance: float = 0.0
    overruns: int = 0
    reason: str = ""
    epochs_max: dict = field(default_factory=lambda: {"wait": 0.0, "behaviors": 0.0, "send": 0.0})

    @property
    def speedup(self) -> float:
        return self.robot_time / self.wall_time if self.wall_time > 0 else math.inf


def run_loop(robot, arbiter, *, duration: float | None = None, on_cycle=None, should_stop=None,
             localizer=None, catch_interrupt: bool = True) -> LoopStats:
    """Run ``arbiter``'s behaviors on ``robot`` for ``duration`` seconds of robot time.

    ``on_cycle(state, command)`` is called after each command is sent (for logs and progress);
    ``should_stop()`` is polled once a cycle. ``localizer`` (a
    :class:`gpvac.robot.localize.Localizer`) corrects each state's pose estimate first. Ctrl-C ends the run with ``reason="interrupted"``
    (re-raised when ``catch_interrupt`` is False). The robot is always stopped at the end.
    """
    stats = LoopStats()
    t_wall = time.perf_counter()
    t0 = None
    last_xy = None
    try:
        while True:
            a = time.perf_counter()
            state = robot.wait_state()
            if localizer is not None:
                state = localizer.correct(state)
            b = time.perf_counter()
            if t0 is None:
                t0 = state.time
            stats.robot_time = state.time - t0
            if last_xy is not None:
                stats.distance += math.hypot(state.pose[0] - last_xy[0], state.pose[1] - last_xy[1])
            last_xy = state.pose[:2]
            if duration is not None and stats.robot_time >= duration - 1e-9:
                stats.reason = "time"
                break
            if should_stop is not None and should_stop():
                stats.reason = "stopped"
                break
            command = arbiter.step(state)
            c = time.perf_counter()
            robot.command(command.v, command.w)
            d = time.perf_counter()
            stats.cycles += 1
            ep = stats.epochs_max
            ep["wait"] = max(ep["wait"], b - a)
            ep["behaviors"] = max(ep["behaviors"], c - b)
            ep["send"] = max(ep["send"], d - c)
            if d - b > robot.cycle_time:
                stats.overruns += 1
                (log.warning if getattr(robot, "realtime", True) else log.debug)("control cycle %d overran %.0f ms: behaviors %.1f ms, send %.1f ms",
                            stats.cycles, robot.cycle_time * 1000, (c - b) * 1000, (d - c) * 1000)
            if on_cycle is not None:
                on_cycle(state, command)
            if len(arbiter) == 0:
                stats.reason = "done"
                break
    except KeyboardInterrupt:
        stats.reason = "interrupted"
        if not catch_interrupt:
            raise
    except BaseException:
        stats.reason = "error"
        raise
    finally:
        try:
            arbiter.stop()
        finally:
            robot.stop()
            stats.wall_time = time.perf_counter() - t_wall
    return stats
