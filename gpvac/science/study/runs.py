"""The study's evolution runs: one normal run folder per (configuration, seed), run or resumed.

Each run is the study's evolution config with the study's overrides, its variant's, and the
study's own: ``run.seed`` (first_seed + k), ``run.name``, the training rooms as
``rooms.train`` and the validation rooms as ``rooms.held_out`` (reported by the run, never
used by it to choose anything), no generated rooms, and every checkpoint kept (the study
reads generation 0's population and each generation's best from them). A folder whose run
is finished is left alone; one with checkpoints is resumed; the driver refuses a folder that
holds a different run.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass
from pathlib import Path

from gpvac.errors import ConfigError, GpvacError

#: Checkpoints a study's run keeps (all of them, in practice).
KEEP_ALL = 1_000_000


@dataclass(frozen=True)
class RunPlan:
    variant: str
    index: int
    name: str
    config: object          # EvolveConfig
    folder: Path


def run_overrides(study, variant_overrides, index: int, name: str) -> list[str]:
    rooms = study.rooms
    return [*study.study.set, *variant_overrides,
            f"run.seed={study.study.first_seed + index}", f"run.name={name}",
            f"rooms.train={json.dumps(list(rooms.train))}", "rooms.generated=0",
            f"rooms.held_out={json.dumps(list(rooms.validation))}", "rooms.held_out_generated=0",
            "rooms.held_out_random_starts=0", "rooms.held_out_robot_minutes=0",
            "checkpoint.every=1", f"checkpoint.keep={KEEP_ALL}"]


def plan_runs(study, folder: Path) -> list[RunPlan]:
    """Every run of the study, configs checked (a bad override or room is refused here)."""
    from gpvac.evolve import load_config

    plans = []
    width = max(2, len(str(study.study.runs - 1)))
    for variant, overrides in study.variants:
        for k in range(study.study.runs):
            name = f"{variant}-run{k:0{width}d}"
            try:
                cfg = load_config(study.study.config, run_overrides(study, overrides, k, name))
            except GpvacError as err:
                raise ConfigError(f"{study.source}: [study] config {study.study.config} (variant {variant}): "
                                  f"{err}") from None
            check_run_config(study, cfg)
            plans.append(RunPlan(variant, k, name, cfg, folder / "runs" / name))
    return plans


def check_run_config(study, cfg) -> None:
    pset = cfg.primitive_set
    if pset.name != "vacuum":
        raise ConfigError(f"{study.source}: [study] config: a study evolves vacuum programs; "
                          f"{study.study.config} uses {pset.id}")
    if cfg.fitness.world == "staged":
        raise ConfigError(f"{study.source}: [study] config: world = \"staged\" is not supported in a study "
                          f"(its programs of record are picked on the robot); use world = \"robot\"")
    if cfg.fitness.world == "robot":
        check_start_poses(study, cfg.fitness.robot_starts)
    if study.controls.random_search and study.controls.random_search_racing and not cfg.fitness.robot_racing:
        raise ConfigError(f"{study.source}: [controls] random_search_racing = true scores random search as "
                          f"the runs race, and the runs do not ([fitness] robot_racing is off): set "
                          f"\"fitness.robot_racing=true\" in [study] set, or random_search_racing = false")


def check_start_poses(study, starts: int) -> None:
    """The robot must fit at every start pose the robot cases use (``robot_starts``; 0: all of
    a room's) in every training and validation room: checked before a run spends minutes, not
    when its validation cases are first built. ConfigError naming the room and the start."""
    for part in ("train", "validation"):
        for spec in getattr(study.rooms, part):
            start, why = _first_start_that_does_not_fit(spec, starts)
            if why:
                raise ConfigError(f"{study.source}: [rooms] {part}: room {spec!r} has no room for the robot "
                                  f"at start {start}, which fitness.robot_starts = {starts} uses ({why}); "
                                  f"draw another room or lower robot_starts")


@functools.lru_cache(maxsize=256)
def _first_start_that_does_not_fit(spec: str, starts: int) -> tuple[int, str]:
    """(start, why) for the first start pose of room ``spec`` that cannot hold the robot, or
    (-1, "") (also for an IPA room whose floor plans are absent: the run says so itself)."""
    from gpvac.errors import SimError
    from gpvac.paths import shared_maps_dir
    from gpvac.robot.interface import default_start_pose
    from gpvac.sim.rooms import load_room

    if spec.startswith("ipa:") and shared_maps_dir() is None:
        return -1, ""
    room = load_room(spec)
    for start in range(starts if starts else len(room.starts)):
        try:
            default_start_pose(room, start)
        except SimError as err:
            return start, str(err)
    return -1, ""


def run_finished(folder: Path, cfg) -> bool:
    from gpvac.evolve import list_checkpoints, read_checkpoint

    found = list_checkpoints(folder)
    if not found or not (folder / "best.json").is_file():
        return False
    state = read_checkpoint(found[0]).state
    return state.generation >= cfg.run.generations or state.solved_generation is not None


def do_run(plan: RunPlan, progress_bar: bool | None = None) -> str:
    """Run or resume one run; a line saying what happened."""
    from gpvac.evolve import evolve, list_checkpoints, resume

    if run_finished(plan.folder, plan.config):
        return f"{plan.name}: finished earlier"
    if list_checkpoints(plan.folder):
        out = resume(plan.folder, quiet=True, progress_bar=progress_bar)
        how = "resumed"
    else:
        out = evolve(plan.config, plan.folder, quiet=True, progress_bar=progress_bar)
        how = "ran"
    if out.interrupted:
        raise KeyboardInterrupt
    return f"{plan.name}: {how} to generation {out.generation}, best fitness {out.best['fitness']:.4f}"


def checkpoints_of(folder: Path) -> list:
    """Every checkpoint of a run folder, oldest first."""
    from gpvac.evolve import list_checkpoints, read_checkpoint

    return [read_checkpoint(p) for p in reversed(list_checkpoints(folder))]


def final_state(folder: Path):
    from gpvac.evolve import latest_checkpoint

    return latest_checkpoint(folder).state
