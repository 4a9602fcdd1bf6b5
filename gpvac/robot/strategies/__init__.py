"""The vacuuming strategies, each a composition of behaviors under one arbiter.

- ``north-south`` -- :mod:`~gpvac.robot.strategies.north_south` (the paper's; sensor-driven)
- ``concentric-squares`` -- :mod:`~gpvac.robot.strategies.concentric_squares` (the paper's;
  goals from the room map, needs a room)
- ``boustrophedon`` -- :mod:`~gpvac.robot.strategies.boustrophedon` (map-based coverage
  planner: cellular decomposition, lanes per cell; needs a room)
- ``random-bounce`` -- :mod:`~gpvac.robot.strategies.random_bounce` (Roomba-like baseline)
- a program file or ``best.json`` -- :mod:`~gpvac.robot.strategies.evolved`
- a network run's ``best.json`` (``"genome": {"kind": "network"}``) --
  :mod:`~gpvac.robot.strategies.network` (the evolved network alone; no pose corrector)

:func:`build_strategy` turns any of these into a :class:`Plan`: the arbiter plus the pose
corrector that suits it (North/South and programs without a room: heading only, from
wall lines; Concentric Squares, boustrophedon and programs with a room: heading and position against the
map; boustrophedon and programs that plan on the map (vacuum-3's ``goto_uncleaned``) also
re-anchor on walls they touch and correct wider errors (``boustrophedon.LOCALIZER``,
``MAP_PROGRAM_LOCALIZER``); random
bounce: none -- it uses no pose).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from gpvac.errors import GpvacError

STRATEGY_NAMES = ("north-south", "concentric-squares", "concentric-squares-fuzzy", "boustrophedon",
                  "random-bounce")


@dataclass
class Plan:
    """What to run: ``arbiter`` (its behaviors), ``localizer`` (or None), a one-line label."""

    name: str
    arbiter: object
    localizer: object | None
    label: str
    main: object = None  # the strategy's main behavior, for progress and tests


def build_strategy(what, *, room=None, start_pose=None, start: int = 0, seed: int = 0,
                   localize: bool = True) -> Plan:
    """A :class:`Plan` for ``what``: a strategy name, a program / best.json path, or a
    :class:`gpvac.primitives.Program`.

    ``start_pose`` (room frame) is where the robot starts; Concentric Squares needs ``room``.
    """
    from gpvac.primitives import Program
    from gpvac.robot.localize import Localizer

    if isinstance(what, Program):
        return _program_plan(what, "program", room, seed, localize)

    key = str(what).strip().lower().replace("_", "-")
    if key in ("north-south", "northsouth", "ns"):
        from gpvac.robot.strategies.north_south import north_south

        arb = north_south()
        loc = Localizer(None) if localize else None
        return Plan("north-south", arb, loc, "North/South (the paper's, sensor-driven)", arb.behaviors[-1][0])
    if key in ("concentric-squares", "concentric", "cs", "concentric-squares-fuzzy", "cs-fuzzy"):
        fuzzy = key.endswith("fuzzy")
        if room is None:
            raise GpvacError("concentric-squares lays its goals out from the room map: give --room ROOM")
        from gpvac.robot.interface import default_start_pose
        from gpvac.robot.strategies.concentric_squares import concentric_squares

        pose = start_pose if start_pose is not None else default_start_pose(room, start)
        arb = concentric_squares(room, pose[:2], start=start, seed=seed, arbiter="fuzzy" if fuzzy else "priority")
        loc = Localizer(room) if localize else None
        if fuzzy:
            return Plan("concentric-squares-fuzzy", arb, loc,
                        "Concentric Squares, behaviors blended by Saphira's fuzzy arbiter", arb.track)
        return Plan("concentric-squares", arb, loc, "Concentric Squares (the paper's, goals from the map)",
                    arb.track)
    if key in ("boustrophedon", "bcd"):
        if room is None:
            raise GpvacError("boustrophedon plans its lanes from the room map: give --room ROOM")
        from gpvac.robot.interface import default_start_pose
        from gpvac.errors import SimError
        from gpvac.robot.strategies.boustrophedon import LOCALIZER, boustrophedon

        try:
            pose = start_pose if start_pose is not None else default_start_pose(room, start)
        except SimError as err:
            raise GpvacError(f"boustrophedon in room {room.name!r}: the map has no reachable floor "
                             f"({err})") from None
        arb = boustrophedon(room, pose[:2], start=start, seed=seed)
        loc = Localizer(room, **LOCALIZER) if localize else None
        return Plan("boustrophedon", arb, loc, "boustrophedon (map-based: cell decomposition, lanes per cell)",
                    arb.track)
    if key in ("random-bounce", "random", "bounce"):
        from gpvac.robot.strategies.random_bounce import random_bounce

        arb = random_bounce(seed)
        return Plan("random-bounce", arb, None, "random bounce (Roomba-like baseline)", arb.behaviors[-1][0])
    path = Path(str(what))
    if path.suffix.lower() in (".txt", ".json") or path.is_file():
        from gpvac.primitives.files import load_any_program
        from gpvac.robot.strategies.network import network_genome, network_plan

        network = network_genome(path)
        if network is not None:
            return network_plan(path, *network)

        return _program_plan(load_any_program(path), f"program {path.name}", room, seed, localize)
    raise GpvacError(f"unknown strategy {what!r}: use one of {', '.join(STRATEGY_NAMES)}, "
                     f"or a program file / best.json path")


#: The pose corrector's settings for programs that plan on the map (``goto_uncleaned``):
#: corrections within 20 degrees and 0.35 m, and re-anchoring on walls that a front light
#: touches (``contact``); boustrophedon's own (its ``LOCALIZER``) adds scan matching.
MAP_PROGRAM_LOCALIZER = {"axis_tolerance": math.radians(20), "max_offset": 0.35, "contact": True}


def program_localizer_settings(program, room) -> dict:
    """The pose corrector's keywords for ``program`` in ``room`` (None: no map):
    :data:`MAP_PROGRAM_LOCALIZER` when the program plans on the map (``goto_uncleaned``), else
    the defaults (position only with a room). ``gpvac simulate`` and the situated kernel
    (``SituatedEvaluator(localize=True)``) both take them from here."""
    from gpvac.robot.strategies.evolved import plans_on_map

    return dict(MAP_PROGRAM_LOCALIZER) if room is not None and plans_on_map(program) else {}


def _program_plan(program, name: str, room, seed: int, localize: bool) -> Plan:
    """A program's plan: ``program_strategy``'s arbiter and its pose corrector
    (:func:`program_localizer_settings`)."""
    from gpvac.robot.localize import Localizer
    from gpvac.robot.strategies.evolved import program_strategy

    arb = program_strategy(program, seed=seed, room=room)
    loc = None
    if localize:
        loc = Localizer(room, **program_localizer_settings(program, room))
    return Plan(name, arb, loc, f"{name} ({program.pset.id}, {len(program)} nodes)", arb.behaviors[-1][0])


__all__ = ["Plan", "STRATEGY_NAMES", "build_strategy", "program_localizer_settings"]
