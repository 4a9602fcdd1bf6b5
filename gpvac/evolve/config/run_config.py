"""Run configs: ``experiments/*.toml`` -> a frozen, fully checked :class:`EvolveConfig`.

Rules:
- Every section and key is declared once, in ``_schema.py``; the checking machinery is
  :mod:`gpvac.configfile` (shared with ``gpvac.science``). An unknown section or key, a
  value of the wrong type or out of range is a :class:`ConfigError` naming the file (or the
  ``--set`` override), the section, the key, the value, and the nearest valid key.
- ``--set section.key=value`` overrides any key; the value is read as TOML (``3``, ``0.5``,
  ``true``, ``["a", "b"]``) and otherwise taken as a plain string.
- Room files are resolved against the config file's folder; the resolved config (what
  :meth:`EvolveConfig.toml_text` writes) holds absolute paths and no defaults left implicit.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

from gpvac.configfile import check_value, fields_of, nearest, read_toml, resolve_room, toml_value
from gpvac.errors import ConfigError, ProgramError
from gpvac.inputs import worker_limit, worker_limit_reason
from gpvac.evolve.config import schema as S
from gpvac.evolve.config.branches import branches_to_dict, parse_branches
from gpvac.primitives import get_primitive_set
from gpvac.primitives.adf import branched_set

FUNCTIONS = {"vacuum": ("coverage", "auc"), "lawnmower": ("mowed",)}
#: The section of program architecture (ADFs), read by ``_adf_config`` (tables, not keys).
BRANCHES = "branches"


@dataclass(frozen=True)
class EvolveConfig:
    """A whole run configuration (one attribute per section)."""

    run: S.RunSection
    checkpoint: S.CheckpointSection
    population: S.PopulationSection
    selection: S.SelectionSection
    variation: S.VariationSection
    elitism: S.ElitismSection
    fitness: S.FitnessSection
    lawn: S.LawnSection
    rooms: S.RoomsSection
    parallel: S.ParallelSection
    genome: S.GenomeSection = S.GenomeSection()
    source: str = "<dict>"
    branches: tuple = ()  # BranchSpec per branch (ADFs, then rpb); () = single-tree programs

    def to_dict(self) -> dict:
        """Plain nested dict (sections -> keys -> JSON values); optional keys left unset are absent."""
        out = {}
        for name in S.SECTIONS:
            sec = getattr(self, name)
            if name == "genome" and sec == S.GenomeSection():
                continue  # a GP run's config reads as it did before [genome] existed
            values = {}
            for f in dataclasses.fields(sec):
                v = getattr(sec, f.name)
                if v is None:
                    continue
                values[f.name] = list(v) if isinstance(v, tuple) else v
            out[name] = values
        if self.branches:
            out["branches"] = branches_to_dict(self.branches)
        return out

    def identity(self) -> dict:
        """The part of the config that decides the run's results (not workers, output, checkpoints)."""
        out = self.to_dict()
        for section, keys in S.NOT_RESULT_KEYS.items():
            if keys is None:
                out.pop(section, None)
            else:
                for k in keys:
                    out[section].pop(k, None)
        return out

    @property
    def primitive_set(self):
        """The set programs are written in: the base set, or with [branches] its set with ADFs."""
        pset = get_primitive_set(self.fitness.primitive_set)
        if self.branches:
            return branched_set(pset, [b.arguments for b in self.branches if b.name != "rpb"])
        return pset

    def replace(self, section: str, **changes) -> "EvolveConfig":
        """A copy with keys of one section changed (checked like a file value)."""
        data = self.to_dict()
        data[section].update(changes)
        return config_from_dict(data, self.source)

    def toml_text(self, header: str = "") -> str:
        lines = [f"# {line}" for line in header.splitlines()] if header else []
        for section, values in self.to_dict().items():
            if lines:
                lines.append("")
            if values and all(isinstance(v, dict) for v in values.values()):  # [branches.NAME] tables
                for j, (sub, table) in enumerate(values.items()):
                    lines += ([""] if j else []) + [f"[{section}.{sub}]"]
                    lines += [f"{k} = {toml_value(v)}" for k, v in table.items()]
                continue
            lines.append(f"[{section}]")
            for k, v in values.items():
                lines.append(f"{k} = {toml_value(v)}")
        return "\n".join(lines) + "\n"


def _section_values(source: str, data: dict) -> dict[str, dict[str, Any]]:
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: expected a table of sections")
    out: dict[str, dict[str, Any]] = {name: {} for name in S.SECTIONS}
    for section, values in data.items():
        if section not in S.SECTIONS:
            raise ConfigError(f"{source}: unknown section [{section}]{nearest(section, S.SECTIONS)}")
        cls = S.SECTIONS[section]
        if not isinstance(values, dict):
            raise ConfigError(f"{source}: {section} must be a section ([{section}]), got {values!r}")
        fields = fields_of(cls)
        for name, value in values.items():
            if name not in fields:
                raise ConfigError(f"{source}: [{section}] unknown key {name!r}{nearest(name, fields)}")
            out[section][name] = check_value(f"{source}: [{section}]", cls, name, value)
    return out


def parse_override(text: str) -> tuple[str, str, Any]:
    """``section.key=value`` -> (section, key, value); the value read as TOML, else a string."""
    if "=" not in text:
        raise ConfigError(f"--set {text!r}: expected section.key=value, e.g. --set population.size=200")
    lhs, raw = text.split("=", 1)
    lhs = lhs.strip()
    if lhs.count(".") != 1:
        raise ConfigError(f"--set {text!r}: the key must be section.key, e.g. run.seed")
    section, name = (p.strip() for p in lhs.split("."))
    raw = raw.strip()
    from gpvac.inputs import parse_toml

    try:
        value = parse_toml(f"v = {raw}", f"--set {lhs}", "value", ConfigError)["v"]
    except ConfigError as err:
        if "nested" in str(err):
            raise
        value = raw
    return section, name, value


def _apply_override(values: dict, text: str):
    section, name, value = parse_override(text)
    where = f"--set {text}"
    if section not in S.SECTIONS:
        raise ConfigError(f"{where}: unknown section {section!r}{nearest(section, S.SECTIONS)}")
    cls = S.SECTIONS[section]
    fields = fields_of(cls)
    if name not in fields:
        raise ConfigError(f"{where}: [{section}] unknown key {name!r}{nearest(name, fields)}")
    if isinstance(value, str) and typing.get_type_hints(cls)[name] is tuple:
        value = [v.strip() for v in value.split(",") if v.strip()]
    values[section][name] = check_value(where, cls, name, value)


def _build(values: dict, source: str, base: Path | None, branches=None) -> EvolveConfig:
    sections = {}
    for name, cls in S.SECTIONS.items():
        try:
            sections[name] = cls(**values[name])
        except TypeError as err:  # pragma: no cover - the schema checks names first
            raise ConfigError(f"{source}: [{name}] {err}") from None
    cfg = EvolveConfig(**sections, source=source)
    return _cross_checks(cfg, base, branches)


def _cross_checks(cfg: EvolveConfig, base: Path | None, branches=None) -> EvolveConfig:
    src = cfg.source
    run, pop, sel, var, eli, fit, rooms = (cfg.run, cfg.population, cfg.selection, cfg.variation,
                                           cfg.elitism, cfg.fitness, cfg.rooms)
    try:
        pset = get_primitive_set(fit.primitive_set)
    except ProgramError as err:
        raise ConfigError(f"{src}: [fitness] primitive_set = {fit.primitive_set!r}: {err}") from None
    functions = FUNCTIONS.get(pset.name, ())
    function = fit.function if fit.function != "auto" else functions[0]
    if function not in functions:
        raise ConfigError(f"{src}: [fitness] function = {fit.function!r} does not apply to primitive set "
                          f"{pset.id}; choose one of {', '.join(functions)}")
    fit = dataclasses.replace(fit, primitive_set=pset.id, function=function)
    specs = parse_branches(src, branches, pset)
    if pop.init_min_height > pop.init_max_height:
        raise ConfigError(f"{src}: [population] init_min_height = {pop.init_min_height} is above "
                          f"init_max_height = {pop.init_max_height}")
    if pop.init_max_height > var.max_height:
        raise ConfigError(f"{src}: [population] init_max_height = {pop.init_max_height} is above "
                          f"[variation] max_height = {var.max_height}")
    if eli.elites >= pop.size:
        raise ConfigError(f"{src}: [elitism] elites = {eli.elites} must be below [population] size = {pop.size}")
    if sel.tournament_size > pop.size:
        raise ConfigError(f"{src}: [selection] tournament_size = {sel.tournament_size} is above "
                          f"[population] size = {pop.size}")
    if var.mutation_probability > 0 and not var.mutation:
        raise ConfigError(f"{src}: [variation] mutation is empty but mutation_probability = "
                          f"{var.mutation_probability}; name at least one operator ({', '.join(S.MUTATIONS)})")
    if "ephemeral" in var.mutation and pset.constant is None:
        raise ConfigError(f"{src}: [variation] mutation 'ephemeral' needs a set with constants; "
                          f"{pset.id} has none")
    if cfg.parallel.backend == "loky" and cfg.parallel.workers > worker_limit():
        raise ConfigError(f"{src}: [parallel] workers = {cfg.parallel.workers}: this machine runs at most "
                          f"{worker_limit()} local processes ({worker_limit_reason()}); set workers = "
                          f"{min(2, worker_limit())} (or up to {worker_limit()}), or use backend = \"dask\" for a cluster")
    if cfg.parallel.backend == "dask" and not cfg.parallel.address:
        raise ConfigError(f"{src}: [parallel] backend = \"dask\" needs address = \"tcp://HOST:PORT\" "
                          f"(the dask scheduler)")
    if pset.name == "vacuum":
        if not rooms.train and rooms.generated == 0:
            raise ConfigError(f"{src}: [rooms] no training rooms: set train = [\"living_room\", ...] "
                              f"or generated = N")
        rooms = dataclasses.replace(rooms, train=tuple(resolve_room(r, base) for r in rooms.train),
                                    held_out=tuple(resolve_room(r, base) for r in rooms.held_out))
    elif (run.target_fitness is not None and pset.name == "lawnmower"
          and run.target_fitness > cfg.lawn.rows * cfg.lawn.cols):
        squares = cfg.lawn.rows * cfg.lawn.cols
        raise ConfigError(f"{src}: [run] target_fitness = {run.target_fitness:g} is above the lawn's {squares} "
                          f"squares ([lawn] rows x cols = {cfg.lawn.rows} x {cfg.lawn.cols}): no run could "
                          f"succeed; set run.target_fitness = {squares}")
    if pset.name != "vacuum" and (rooms.train or rooms.generated or rooms.held_out or rooms.held_out_generated):
        raise ConfigError(f"{src}: [rooms] does not apply to primitive set {pset.id} (it runs on "
                          f"the [lawn]); remove the rooms section")
    _world_checks(src, fit, pset, pop)
    if cfg.genome.kind == "network" and (fit.world != "robot" or pset.name != "vacuum"):
        raise ConfigError(f"{src}: [genome] kind = \"network\" evolves a controller of the simulated "
                          f"Pioneer: it needs [fitness] world = \"robot\" and a vacuum primitive_set "
                          f"(for the rooms), got world = {fit.world!r}, primitive_set = {pset.id!r}")
    if cfg.genome.kind == "network" and fit.robot_racing:
        raise ConfigError(f"{src}: [fitness] robot_racing = true races GP programs; a [genome] kind = "
                          f"\"network\" run scores every genome in full: set robot_racing = false")
    _nsga2_checks(src, sel, fit, pop)
    if not run.name:
        stem = Path(src).stem if src not in ("<dict>", "<text>") else "run"
        run = dataclasses.replace(run, name=stem)
    if "/" in run.name or run.name in (".", ".."):
        raise ConfigError(f"{src}: [run] name = {run.name!r}: must be a plain folder name")
    return dataclasses.replace(cfg, run=run, fitness=fit, rooms=rooms, branches=specs)


def _world_checks(src: str, fit, pset, pop) -> None:
    """[fitness] world and its robot keys: the robot runs the vacuum set only; staged_k fits."""
    if fit.world != "grid":
        if pset.name != "vacuum":
            raise ConfigError(f"{src}: [fitness] world = {fit.world!r}: only the vacuum set runs on the "
                              f"robot, and primitive_set = {pset.id!r}; use world = \"grid\"")
        from gpvac.robot.strategies.evolved import CONTROLS, MACROS, SENSORS

        missing = [p.name for p in pset.primitives if p.name not in {*MACROS, *SENSORS, *CONTROLS}]
        if missing:
            raise ConfigError(f"{src}: [fitness] world = {fit.world!r}: primitive set {pset.id} has "
                              f"primitives the robot cannot run ({', '.join(missing)}); use world = \"grid\"")
    if fit.world != "grid" and fit.robot_early_stop == "window" and not (
            0 < fit.robot_early_stop_window <= fit.robot_minutes * 60):
        raise ConfigError(f"{src}: [fitness] robot_early_stop_window = {fit.robot_early_stop_window:g} s: a "
                          f"case ends after this long without new floor, so it must be more than 0 and at "
                          f"most the case's robot_minutes x 60 = {fit.robot_minutes * 60:g} s")
    if fit.robot_racing and fit.world != "robot":
        raise ConfigError(f"{src}: [fitness] robot_racing = true races robot fitness, and world = "
                          f"{fit.world!r}; set world = \"robot\" or robot_racing = false")
    if fit.robot_racing and not fit.robot_racing_keep > 0:
        raise ConfigError(f"{src}: [fitness] robot_racing_keep = {fit.robot_racing_keep:g}: no program "
                          f"would be scored in full; give a share above 0 and below 1 (0.5: the median)")
    if fit.world == "staged" and fit.staged_k > pop.size:
        raise ConfigError(f"{src}: [fitness] staged_k = {fit.staged_k} is above [population] size = "
                          f"{pop.size}; it must be at most the population")


def _nsga2_checks(src: str, sel, fit, pop) -> None:
    """nsga2 needs two objectives, the robot (collisions are counted there) and a population
    that DEAP's crowded tournament takes (a multiple of 4)."""
    if sel.method == "nsga2" and fit.robot_racing:
        raise ConfigError(f"{src}: [fitness] robot_racing = true with [selection] method = \"nsga2\": the race "
                          f"ranks one fitness, NSGA-II two objectives; set robot_racing = false")
    if sel.method != "nsga2":
        return
    if tuple(sel.objectives) != S.OBJECTIVES:
        shown = ", ".join(sel.objectives) or "none"
        raise ConfigError(f"{src}: [selection] method = \"nsga2\" with objectives = [{shown}]: NSGA-II "
                          f"ranks by Pareto dominance and needs both objectives, objectives = "
                          f"[\"fitness\", \"collisions\"]; for one objective use method = \"tournament\"")
    if fit.world != "robot":
        raise ConfigError(f"{src}: [selection] method = \"nsga2\" needs [fitness] world = \"robot\" (its "
                          f"second objective is collisions on the simulated robot); world is {fit.world!r}")
    if pop.size % 4:
        raise ConfigError(f"{src}: [population] size = {pop.size}: nsga2's crowded tournament needs a "
                          f"multiple of 4; use size = {pop.size + (-pop.size) % 4}")


def config_from_dict(data: dict, source: str = "<dict>", overrides: Iterable[str] = (),
                     base: Path | None = None) -> EvolveConfig:
    """Check a nested dict (as TOML gives) and apply ``--set`` overrides."""
    branches = data.get(BRANCHES) if isinstance(data, dict) else None
    if isinstance(data, dict) and BRANCHES in data:
        data = {k: v for k, v in data.items() if k != BRANCHES}
    values = _section_values(source, data)
    for text in overrides:
        _apply_override(values, text)
    return _build(values, source, base, branches)


def load_config(path: str | Path, overrides: Iterable[str] = ()) -> EvolveConfig:
    """Read and check a TOML run config; ``overrides`` are ``section.key=value`` strings."""
    path = Path(path)
    data = read_toml(path, "config")
    return config_from_dict(data, str(path), overrides, base=path.resolve().parent)


def default_run_dir(config: EvolveConfig) -> Path:
    """A run's folder when none is given: ``<run.output>/<run.name>``."""
    return Path(config.run.output) / config.run.name


def describe_keys() -> str:
    """Every section and key with its default and doc (for ``--help`` and docs)."""
    lines = []
    for name, cls in S.SECTIONS.items():
        lines.append(f"[{name}]")
        for f in dataclasses.fields(cls):
            lines.append(f"  {f.name} = {toml_value(f.default) if f.default is not None else '(unset)'}"
                         f"  # {f.metadata['doc']}")
    lines += ["[branches.adf0] ... [branches.rpb]  (optional: programs with ADFs, lawnmower only)",
              "  arguments = 0  # an ADF's arity (not in rpb)",
              "  functions = [...]  terminals = [...]  calls = [...]  # what the branch grows from",
              "  (see experiments/lawnmower_adf.toml)"]
    return "\n".join(lines)
