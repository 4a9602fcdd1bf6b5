"""A study config (``experiments/study*.toml``) -> a checked :class:`StudyConfig`.

Sections (every key declared once below, checked by :mod:`gpvac.configfile`):

- ``[study]``: the evolution config (relative to the study file), ``set`` overrides applied to
  it, optional ``[study.variants]`` (a name -> a list of more overrides, one configuration
  each), the number of independent runs and the first seed.
- ``[rooms]``: three disjoint room sets. ``train`` is the fitness, ``validation`` picks each
  run's program of record and the study's, ``test`` is only reported. A room in two sets, an
  empty test set and fewer than 2 runs are refused.
- ``[validation]``: how many of a run's best programs are scored on the validation rooms, and
  the collision budget (collisions per simulated minute) a program of record must keep.
- ``[controls]``: random search, the best of generation 0, one-primitive programs, hand-written
  programs of the pool (default: every program file of experiments/programs/ in the pool).
- ``[test]``: SimRobot on the test rooms (minutes, seeds, marks) and the hand strategies.
- ``[peers.NAME]`` (optional, any number): a peer method, another evolution config with a
  network genome (``config``, its own ``set``, ``runs``; :mod:`.peers`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

from gpvac.configfile import check_value, key, nearest, read_toml, resolve_room
from gpvac.errors import ConfigError

HAND_STRATEGIES = ("boustrophedon", "north-south", "concentric-squares", "random-bounce")


@dataclass(frozen=True)
class StudySection:
    name: str = key("", "Study name: its folder is <output>/<name> (default: the file's stem).")
    config: str = key("", "The evolution config every run starts from (relative to this file).")
    set: tuple = key((), "Overrides of the evolution config, as gpvac evolve --set takes them.", items=str)
    runs: int = key(10, "Independent runs per configuration (seeds first_seed, first_seed + 1, ...).",
                    low=2, high=10_000)
    first_seed: int = key(1, "run.seed of the first run.", low=0, high=2**31 - 1)
    output: str = key("checkpoints", "Folder that holds the study folder (relative to the working directory).")


@dataclass(frozen=True)
class RoomSets:
    train: tuple = key((), "Training rooms: the fitness cases.", items=str)
    validation: tuple = key((), "Validation rooms: pick each run's program of record and the study's.", items=str)
    test: tuple = key((), "Test rooms: reported only, never used to choose anything.", items=str)


@dataclass(frozen=True)
class ValidationSection:
    candidates: int = key(10, "Each run's best N distinct programs (hall of fame; nsga2: its Pareto "
                              "front too) scored on the validation rooms.", low=1, high=1000)
    collision_budget: float = key(0.0, "A program of record makes at most this many collisions per "
                                       "simulated minute on the validation rooms (0 = no budget).", low=0.0)


@dataclass(frozen=True)
class ControlsSection:
    random_search: bool = key(True, "Random programs of the pool, as many per run as the run evaluated.")
    random_search_racing: bool = key(False, "Score random search as a racing run scores ([fitness] "
                                            "robot_racing, which the runs must have on): each chunk of "
                                            "programs on half the cases first, the other half only for "
                                            "those at the previous chunk's median (robot_racing_keep). "
                                            "Off: every random program on every case.")
    generation0: bool = key(True, "The best of each run's generation 0.")
    primitives: tuple = key(("all",), "One-primitive programs: terminal names of the pool, or all.", items=str)
    programs: tuple = key(("pool",), "Hand-written programs (files); pool = every file of "
                                     "experiments/programs/ written in the pool.", items=str)


@dataclass(frozen=True)
class TestSection:
    minutes: float = key(20.0, "Simulated minutes per SimRobot run on a test room.", low=0.1, high=600.0)
    seeds: int = key(3, "World seeds per strategy and test room.", low=1, high=1000)
    first_seed: int = key(0, "The first world seed.", low=0, high=2**31 - 1)
    marks: tuple = key((5.0, 10.0), "Minutes at which coverage is also reported (numbers).")
    strategies: tuple = key(HAND_STRATEGIES, "Hand strategies run beside the programs.", items=str)
    workers: int = key(2, "Processes running the test runs.", low=1, high=256)


SECTIONS = {"study": StudySection, "rooms": RoomSets, "validation": ValidationSection,
            "controls": ControlsSection, "test": TestSection}


@dataclass(frozen=True)
class StudyConfig:
    study: StudySection
    rooms: RoomSets
    validation: ValidationSection
    controls: ControlsSection
    test: TestSection
    variants: tuple = ()          # (name, overrides) per configuration, in file order
    peers: tuple = ()             # peers.Peer per [peers.NAME] table, in file order
    source: str = "<dict>"
    base: str = ""                # the folder relative paths were resolved against

    def to_dict(self) -> dict:
        out = {}
        for name in SECTIONS:
            sec = getattr(self, name)
            out[name] = {f.name: (list(v) if isinstance(v := getattr(sec, f.name), tuple) else v)
                         for f in dataclasses.fields(sec)}
        out["study"]["variants"] = {n: list(ov) for n, ov in self.variants}
        return out

    def identity(self) -> dict:
        """What decides the study's results: everything but the output folder, the test's
        worker count, the peers (they change nothing else; a study may gain one later, see
        :mod:`.peers`), ``random_search_racing`` when it is off (so a study written before the
        key resumes) and the evolution config's own text (its digest is added by the caller)."""
        d = self.to_dict()
        d["study"].pop("output", None)
        d["test"].pop("workers", None)
        if not d["controls"].get("random_search_racing"):  # off: as studies were before the key
            d["controls"].pop("random_search_racing", None)
        return d

    def digest(self, extra: str = "") -> str:
        return hashlib.sha256((json.dumps(self.identity(), sort_keys=True) + extra).encode()).hexdigest()[:16]

    @property
    def folder(self) -> Path:
        return Path(self.study.output) / self.study.name


def _section(source: str, name: str, values) -> dict:
    cls = SECTIONS[name]
    if not isinstance(values, dict):
        raise ConfigError(f"{source}: {name} must be a section ([{name}])")
    fields = {f.name for f in dataclasses.fields(cls)}
    out = {}
    for k, v in values.items():
        if name == "study" and k == "variants":
            continue
        if k not in fields:
            raise ConfigError(f"{source}: [{name}] unknown key {k!r}{nearest(k, fields)}")
        if (name, k) == ("test", "marks"):
            out[k] = _marks(f"{source}: [test]", v)
        else:
            out[k] = check_value(f"{source}: [{name}]", cls, k, v)
    return out


def _marks(where: str, value) -> tuple:
    if not isinstance(value, list) or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                              and x > 0 for x in value):
        raise ConfigError(f"{where}: marks = {value!r}: expected a list of positive minutes, e.g. marks = [5, 10]")
    return tuple(float(x) for x in value)


def _variants(source: str, raw) -> tuple:
    if raw is None:
        return (("main", ()),)
    if not isinstance(raw, dict) or not raw:
        raise ConfigError(f"{source}: [study.variants] must be a table of name = [\"section.key=value\", ...], "
                          f"e.g. nsga2 = [\"selection.method=nsga2\"]")
    out = []
    for name, ov in raw.items():
        if "/" in name or not name:
            raise ConfigError(f"{source}: [study.variants] {name!r}: must be a plain folder name")
        if not isinstance(ov, list) or not all(isinstance(x, str) for x in ov):
            raise ConfigError(f"{source}: [study.variants] {name} = {ov!r}: expected a list of "
                              f"\"section.key=value\" strings")
        out.append((name, tuple(ov)))
    return tuple(out)


def _check_rooms(source: str, rooms: RoomSets) -> None:
    if not rooms.train:
        raise ConfigError(f"{source}: [rooms] train is empty: name the training rooms")
    if not rooms.validation:
        raise ConfigError(f"{source}: [rooms] validation is empty: the programs of record are picked "
                          f"on validation rooms; name at least one")
    if not rooms.test:
        raise ConfigError(f"{source}: [rooms] test is empty: a study reports on sealed test rooms; "
                          f"name at least one room never used for training or validation")
    seen: dict[str, str] = {}
    for part in ("train", "validation", "test"):
        for spec in getattr(rooms, part):
            if spec in seen:
                where = "twice in" if seen[spec] == part else f"in both {seen[spec]} and"
                raise ConfigError(f"{source}: [rooms] room {spec!r} is {where} {part}: the three sets must "
                                  f"be disjoint (a room that chose anything is not a test room); remove it "
                                  f"from one of them")
            seen[spec] = part


def study_config_from_dict(data: dict, source: str = "<dict>", base: Path | None = None) -> StudyConfig:
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: expected [study] and [rooms] sections")
    for name in data:
        if name not in SECTIONS and name != "peers":
            raise ConfigError(f"{source}: unknown section [{name}]{nearest(name, SECTIONS)}")
    raw_study = data.get("study", {})
    runs = raw_study.get("runs") if isinstance(raw_study, dict) else None
    if isinstance(runs, int) and not isinstance(runs, bool) and runs < 2:
        raise ConfigError(f"{source}: [study] runs = {runs}: a study needs at least 2 independent runs "
                          f"(10 or more for a claim); set runs = 10")
    values = {name: _section(source, name, data.get(name, {})) for name in SECTIONS}
    variants = _variants(source, raw_study.get("variants") if isinstance(raw_study, dict) else None)
    study = StudySection(**values["study"])
    if not study.config:
        raise ConfigError(f"{source}: [study] config is missing: name the evolution config, "
                          f"e.g. config = \"situated-vacuum3.toml\"")
    cfg_path = Path(study.config)
    if base is not None and not cfg_path.is_absolute():
        cfg_path = (base / cfg_path).resolve()
    if not cfg_path.is_file():
        raise ConfigError(f"{source}: [study] config = {study.config!r}: no such file ({cfg_path})")
    name = study.name or (Path(source).stem if source not in ("<dict>", "<text>") else "study")
    study = dataclasses.replace(study, config=str(cfg_path), name=name)
    rooms = RoomSets(**{k: tuple(resolve_room(r, base) for r in v) for k, v in values["rooms"].items()})
    _check_rooms(source, rooms)
    test = TestSection(**values["test"])
    test = dataclasses.replace(test, marks=tuple(sorted(set(test.marks))))
    bad = [s for s in test.strategies if s not in HAND_STRATEGIES]
    if bad:
        raise ConfigError(f"{source}: [test] strategies: {bad[0]!r} is not a hand strategy; choose from "
                          f"{', '.join(HAND_STRATEGIES)}{nearest(bad[0], HAND_STRATEGIES)}")
    controls = ControlsSection(**values["controls"])
    if base is not None:
        controls = dataclasses.replace(controls, programs=tuple(
            p if p == "pool" or Path(p).is_absolute() else str((base / p).resolve()) for p in controls.programs))
    peers = _peers(source, data.get("peers"), base, {n for n, _ in variants})
    return StudyConfig(study, rooms, ValidationSection(**values["validation"]), controls, test,
                       variants, peers, source, str(base or ""))


def _peers(source: str, raw, base: Path | None, taken: set) -> tuple:
    from gpvac.science.study.peers import Peer

    if raw is None:
        return ()
    example = ('[peers.network]\nconfig = "neuro.toml"\nset = ["population.size=20"]')
    if not isinstance(raw, dict) or not all(isinstance(v, dict) for v in raw.values()):
        raise ConfigError(f"{source}: [peers] must hold one table per peer method, e.g.\n{example}")
    out = []
    for name, table in raw.items():
        where = f"{source}: [peers.{name}]"
        if "/" in name or not name or name in taken:
            why = "a configuration already has that name" if name in taken else "must be a plain folder name"
            raise ConfigError(f"{where}: {why}; rename the peer")
        unknown = set(table) - {"config", "set", "runs"}
        if unknown:
            k = sorted(unknown)[0]
            raise ConfigError(f"{where}: unknown key {k!r}{nearest(k, ('config', 'set', 'runs'))}")
        cfg = table.get("config")
        if not isinstance(cfg, str) or not cfg:
            raise ConfigError(f"{where}: config is missing: name the peer's evolution config, e.g.\n{example}")
        path = Path(cfg) if base is None or Path(cfg).is_absolute() else (base / cfg).resolve()
        if not path.is_file():
            raise ConfigError(f"{where}: config = {cfg!r}: no such file ({path})")
        ov = table.get("set", [])
        if not isinstance(ov, list) or not all(isinstance(x, str) for x in ov):
            raise ConfigError(f"{where}: set = {ov!r}: expected a list of \"section.key=value\" strings")
        runs = table.get("runs", 0)
        if not isinstance(runs, int) or isinstance(runs, bool) or runs == 1 or runs < 0:
            raise ConfigError(f"{where}: runs = {runs!r}: at least 2 independent runs (0: the study's runs)")
        out.append(Peer(name, str(path), tuple(ov), runs))
        taken.add(name)
    return tuple(out)


def load_study_config(path: str | Path) -> StudyConfig:
    """Read and check a study config (TOML)."""
    path = Path(path)
    data = read_toml(path, "study config")
    return study_config_from_dict(data, str(path), base=path.resolve().parent)
