"""``experiments/compare.toml`` -> a checked :class:`CompareConfig`.

The file has one section, ``[compare]``; every key is declared once below with its check,
and values are checked by the same code as the evolution configs (gpvac.configfile), so
an unknown key, a wrong type or an out-of-range value is a ConfigError naming the file, the
key, the value and the nearest valid key. Room and program paths are resolved against the
config file's folder.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

from gpvac.configfile import check_value, key, nearest, read_toml, resolve_room
from gpvac.errors import ConfigError
from gpvac.robot.simulation import DEFAULT_WORLD, WORLDS
from gpvac.robot.situated import MAX_MINUTES
from gpvac.sim import DEFAULT_BUDGET_FACTOR

SECTION = "compare"
DEFAULT_STRATEGIES = ("north-south", "concentric-squares", "boustrophedon", "random-bounce")
#: Lighting settings a sweep may name (gpvac.sim.continuous._body.LIGHT_RANGES).
LIGHTINGS = ("standard", "half")
#: The largest odometry-error multiple a sweep may ask for.
MAX_ODOMETRY_FACTOR = 20.0
DEFAULT_ROOMS = ("empty_rectangle", "living_room", "l_shaped")


@dataclass(frozen=True)
class CompareConfig:
    strategies: tuple = key(DEFAULT_STRATEGIES, "Strategy names and program files / best.json paths.")
    rooms: tuple = key(DEFAULT_ROOMS, "Built-in names, room files, gen:KIND:SEED, ipa:MAP#room=K.")
    minutes: float = key(20.0, "Simulated minutes per run.", low=0.01, high=MAX_MINUTES)
    seeds: int = key(3, "Seeds per strategy and room (seeds first_seed .. first_seed + seeds - 1).",
                     low=1, high=10_000)
    first_seed: int = key(0, "The first seed.", low=0, high=2**31 - 1)
    start: int = key(0, "Start pose number in every room (the first, with starts > 1).", low=0)
    starts: int = key(1, "Start poses per room: start .. start + starts - 1 (a dimension, like seeds).",
                      low=1, high=1000)
    odometry_error: tuple = key((1.0,), "Odometry-error sweep: multiples of the world's default error "
                                "(scale 1 %, random 5 mm per sqrt m, heading 0.002 rad/m); 0 = perfect "
                                f"odometry, at most {MAX_ODOMETRY_FACTOR:g}.")
    lighting: tuple = key(("standard",), "Lighting sweep: standard and/or half (the light sensors' range).",
                          items=LIGHTINGS)
    world: str = key(DEFAULT_WORLD, "The simulated world: continuous (gpvac's own, SimRobot) or mujoco (the "
                     "Pioneer in MuJoCo; the optional extra, no odometry_error sweep).", choices=WORLDS)
    marks: tuple = key((5.0, 10.0), "Minutes at which coverage is also reported (list of numbers).")
    workers: int = key(2, "Processes running the (strategy, room, seed) jobs.", low=1, high=256)
    grid_programs: tuple = key((), "Programs for --grid (default: experiments/programs/*.txt).")
    grid_budget: float = key(DEFAULT_BUDGET_FACTOR, "--grid: action budget as a multiple of the reachable cells.",
                             low=0.01, high=1000.0)
    source: str = "<defaults>"

    def replace(self, **changes) -> "CompareConfig":
        """A copy with some keys changed, checked like file values (source kept)."""
        data = {f.name: getattr(self, f.name) for f in _key_fields()}
        data.update({k: (list(v) if isinstance(v, tuple) else v) for k, v in changes.items()})
        return compare_config_from_dict({SECTION: data}, self.source, checked_paths=True)


def _key_fields() -> list[dataclasses.Field]:
    return [f for f in dataclasses.fields(CompareConfig) if f.name != "source"]


def _check_marks(where: str, value) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)):
        raise ConfigError(f"{where}: marks = {value!r}: expected a list of minutes, e.g. marks = [5, 10]")
    out = []
    for x in value:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) or x <= 0:
            raise ConfigError(f"{where}: marks: every item must be a positive number of minutes, got {x!r}")
        out.append(float(x))
    return tuple(sorted(set(out)))


def _check_factors(where: str, value) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or not value:
        raise ConfigError(f"{where}: odometry_error = {value!r}: expected a non-empty list of multiples of the "
                          f"default odometry error, e.g. odometry_error = [0, 1, 2, 4]")
    out = []
    for x in value:
        if (isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x)
                or not 0 <= x <= MAX_ODOMETRY_FACTOR):
            raise ConfigError(f"{where}: odometry_error: every item must be a number from 0 to "
                              f"{MAX_ODOMETRY_FACTOR:g} (a multiple of the default error), got {x!r}")
        out.append(float(x))
    return tuple(dict.fromkeys(out))


def _is_path(text: str) -> bool:
    return "/" in text or Path(text).suffix.lower() in (".txt", ".json")


def compare_config_from_dict(data: dict, source: str = "<dict>", base: Path | None = None,
                             checked_paths: bool = False) -> CompareConfig:
    """Check ``{"compare": {...}}`` (as TOML gives it)."""
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: expected a [compare] section")
    for name in data:
        if name != SECTION:
            raise ConfigError(f"{source}: unknown section or key {name!r}: everything goes in [compare]"
                              f"{nearest(name, [SECTION])}")
    values = data.get(SECTION, {})
    if not isinstance(values, dict):
        raise ConfigError(f"{source}: compare must be a section ([compare])")
    fields = {f.name: f for f in _key_fields()}
    where = f"{source}: [{SECTION}]"
    out = {}
    for name, value in values.items():
        if name not in fields:
            raise ConfigError(f"{where} unknown key {name!r}{nearest(name, fields)}")
        if name == "marks":
            out[name] = _check_marks(where, value)
        elif name == "odometry_error":
            out[name] = _check_factors(where, value)
        else:
            out[name] = check_value(where, CompareConfig, name, value)
    for name in ("strategies", "rooms", "lighting"):
        if name in out and not out[name]:
            raise ConfigError(f"{where} {name} is empty: name at least one")
    if not checked_paths:
        if "rooms" in out:
            out["rooms"] = tuple(resolve_room(r, base) for r in out["rooms"])
        for name in ("strategies", "grid_programs"):
            if name in out:
                out[name] = tuple(str((base / s).resolve()) if base is not None and _is_path(s)
                                  and not Path(s).is_absolute() else s for s in out[name])
    return CompareConfig(**out, source=source)


def load_compare_config(path: str | Path) -> CompareConfig:
    """Read and check a comparison config (TOML, one [compare] section)."""
    path = Path(path)
    data = read_toml(path, "comparison config")
    return compare_config_from_dict(data, str(path), base=path.resolve().parent)
