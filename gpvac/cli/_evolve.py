"""``gpvac evolve`` and ``gpvac resume``: whole evolution runs and their continuation."""

from __future__ import annotations

import contextlib
import signal

from gpvac.cli import _args as A
from gpvac.cli import add_command

EVOLVE_EXAMPLES = """\
  gpvac evolve quickstart                             the README's run (built-in config, by name)
  gpvac evolve vacuum --workers 2                     paper scale
  gpvac evolve lawnmower --seed 7                     Koza's lawnmower
  gpvac evolve lawnmower_adf                          the lawnmower with two ADFs
  gpvac evolve situated                               evolved on the simulated robot itself
  gpvac evolve quickstart --set population.size=300 --set run.name=bigger
  gpvac evolve quickstart --out /tmp/qs --force

CONFIG is a .toml file (in a checkout: experiments/quickstart.toml) or a built-in config's name.
`gpvac evolve neuro` (with the extra: pip install 'gpvac[neuro]') evolves network weights with
CMA-ES instead of programs ([genome] kind = "network").

The run folder (default checkpoints/<run name>/) receives config.toml (the resolved config),
checkpoint-*.json, logbook.csv, best.json, fitness.png and best_<room>.png. --set takes any
section.key of the config (--list-keys shows them all); the value is TOML (3, 0.5, true,
["a","b"]) or a plain string.
Ctrl-C writes a checkpoint; continue with `gpvac resume RUN_DIR`.
"""

RESUME_EXAMPLES = """\
  gpvac resume checkpoints/quickstart
  gpvac resume checkpoints/quickstart --generations 50   extend a finished run
  gpvac resume checkpoints/quickstart --workers 1

Continues from the newest valid checkpoint (a corrupt one is skipped with a warning); the
resumed run ends exactly as the uninterrupted run would, whatever the worker count.
"""


def register(sub) -> None:
    p = add_command(sub, "evolve", help="evolve a controller from a run config",
                    description="Run genetic programming from a TOML run config, with checkpoints.",
                    examples=EVOLVE_EXAMPLES)
    p.add_argument("config", metavar="CONFIG", nargs="?",
                   help="run config (.toml), or a built-in one by name: quickstart, vacuum, lawnmower")
    p.add_argument("--out", metavar="DIR", type=A.output_dir, help="run folder (default: <run.output>/<run.name>)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override one config key (repeatable)")
    p.add_argument("--workers", type=A.workers(), metavar="N", help="evaluation processes (= --set parallel.workers=N)")
    p.add_argument("--seed", type=A.seed(), metavar="S", help="run seed (= --set run.seed=S)")
    p.add_argument("--force", action="store_true", help="overwrite a run folder that holds a different run")
    p.add_argument("--quiet", action="store_true", help="no progress and no table; only the result line")
    p.add_argument("--list-keys", action="store_true", help="print every config section and key with its default")
    p.set_defaults(func=_evolve)

    r = add_command(sub, "resume", help="continue an interrupted or finished run",
                    description="Continue a run from the newest valid checkpoint in its folder.",
                    examples=RESUME_EXAMPLES)
    r.add_argument("run_dir", metavar="RUN_DIR", help="the run folder, e.g. checkpoints/quickstart")
    r.add_argument("--generations", type=A.integer(0, 1_000_000, "a generation number"), metavar="N", help="run until generation N (default: the config's)")
    r.add_argument("--workers", type=A.workers(), metavar="N", help="evaluation processes")
    r.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override a key that does not change results ([parallel], [checkpoint])")
    r.add_argument("--quiet", action="store_true", help="no progress and no table; only the result line")
    r.set_defaults(func=_resume)


def _result_line(outcome) -> None:
    if outcome.best:
        print(f"best fitness {outcome.best['fitness']:.6g} (generation {outcome.best['generation']}) "
              f"in {outcome.run_dir}")


@contextlib.contextmanager
def _sigterm_as_interrupt():
    """SIGTERM (a scheduler stopping the job, `kill PID`) checkpoints and exits like Ctrl-C."""

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, interrupt)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _evolve(args) -> int:
    from gpvac.evolve import describe_keys, load_config

    if args.list_keys:
        print(describe_keys())
        return 0
    if not args.config:
        from gpvac.errors import ConfigError

        raise ConfigError("gpvac evolve needs a CONFIG file, e.g. experiments/quickstart.toml")

    overrides = list(args.overrides)
    if args.workers is not None:
        overrides.append(f"parallel.workers={args.workers}")
    if args.seed is not None:
        overrides.append(f"run.seed={args.seed}")
    config = load_config(_config_path(args.config), overrides)
    _check_run_dir(args.out, config)
    if config.genome.kind == "network":
        return _evolve_network(args, config, overrides)
    from gpvac.evolve.evaluation.worker_processes import start_config_workers

    start_config_workers(config)  # the workers load while this process imports the evolution modules
    from gpvac.evolve import evolve

    _keep_modules_out_of_gc()
    try:
        with _sigterm_as_interrupt():
            outcome = evolve(config, args.out, force=args.force, quiet=args.quiet, overrides=overrides)
    finally:
        _release_workers()
    if args.quiet:
        _result_line(outcome)
    return 130 if outcome.interrupted else 0


def _evolve_network(args, config, overrides) -> int:
    """A ``[genome] kind = "network"`` run: CMA-ES over network weights (gpvac.evolve.neuro)."""
    from gpvac.evolve.neuro import evolve_network

    with _sigterm_as_interrupt():
        outcome = evolve_network(config, args.out, force=args.force, quiet=args.quiet, overrides=overrides)
    if args.quiet:
        _result_line(outcome)
    return 130 if outcome.interrupted else 0


def _keep_modules_out_of_gc() -> None:
    """The objects loaded so far (numba, DEAP, gpvac's modules) live until exit: keep them out
    of every garbage collection, so that neither the run's full collections nor the one at
    interpreter exit walk them again (0.2 s of a paper-scale run's exit)."""
    import gc

    gc.freeze()


def _release_workers() -> None:
    """The run is over: end its idle evaluation workers now rather than at interpreter exit."""
    from gpvac.evolve.evaluation.worker_processes import release_workers

    release_workers()


def _config_path(spec: str) -> str:
    """A config file, or the name of a built-in one (``quickstart``: experiments/quickstart.toml)."""
    from gpvac.paths import resolve_config

    return resolve_config(spec, "run", "evolve")


def _check_run_dir(out: str | None, config) -> None:
    """The run folder (--out, or run.output/run.name) can be made: checked before any work."""
    import argparse

    from gpvac.cli import _args as A
    from gpvac.errors import ConfigError
    from gpvac.evolve.config.run_config import default_run_dir

    if out is not None:
        return  # checked when the command line was parsed
    try:
        A.output_dir(str(default_run_dir(config)))
    except argparse.ArgumentTypeError as err:
        raise ConfigError(f"{config.source}: [run] name / output: the run folder {err}") from None


def _resume(args) -> int:
    from gpvac.evolve import resume
    from gpvac.evolve.neuro import is_network_run, resume_network

    if is_network_run(args.run_dir):
        with _sigterm_as_interrupt():
            outcome = resume_network(args.run_dir, generations=args.generations, workers=args.workers,
                                     quiet=args.quiet, overrides=args.overrides)
        if args.quiet:
            _result_line(outcome)
        return 130 if outcome.interrupted else 0

    _keep_modules_out_of_gc()
    try:
        with _sigterm_as_interrupt():
            outcome = resume(args.run_dir, generations=args.generations, workers=args.workers, quiet=args.quiet,
                             overrides=args.overrides)
    finally:
        _release_workers()
    if args.quiet:
        _result_line(outcome)
    return 130 if outcome.interrupted else 0
