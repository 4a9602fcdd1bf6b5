"""``gpvac compare`` (strategies x rooms x seeds) and ``gpvac effort`` (Koza's E over runs)."""

from __future__ import annotations

import json

from gpvac.cli import _args as A
from gpvac.cli import add_command
from gpvac.sim import DEFAULT_BUDGET_FACTOR

COMPARE_EXAMPLES = """\
  gpvac compare compare                                   the mission's comparison (a config)
  gpvac compare compare checkpoints/quickstart/best.json  ... plus a program
  gpvac compare north-south random-bounce --rooms living_room,gen:home:3 --minutes 10 --seeds 2
  gpvac compare north-south checkpoints/quickstart/best.json --rooms gen:office:5 --seeds 1
  gpvac compare compare --seeds 1 --minutes 5 --csv runs.csv --markdown table.md
  gpvac compare --grid checkpoints/quickstart/best.json   grid programs, in the grid simulator
  gpvac compare sweeps --png sweeps.png                   odometry-error and lighting sweeps

Each (strategy, room, seed) is one `gpvac simulate` run (the same numbers as
`gpvac simulate WHAT --room ROOM --seed S --minutes N --json`), run in --workers loky
processes. The table shows per strategy and room the mean coverage of the reachable floor
(± sd over seeds, and min-max), the coverage at the time marks, collisions and distance.
ROOM is a built-in name, a room file, gen:KIND:SEED or ipa:MAP#room=K (IPA rooms are skipped
with a note when ../shared/maps/ipa is absent). A config file has one [compare] section with
the keys strategies, rooms, minutes, seeds, first_seed, start, starts, marks, workers,
odometry_error, lighting, world, grid_programs, grid_budget; options given on the command line
override it. Sweeps: odometry_error = [0, 1, 2, 4] (multiples of the default odometry error)
and lighting = ["standard", "half"] run every strategy under each condition (shown as
"north-south [odometry x2, half light]").
--starts N makes start poses a dimension (start .. start+N-1). The overall table ends with a
test of each strategy against the best with the ROOM as the unit (each room's mean over seeds
x starts first): paired Wilcoxon signed-rank p (SciPy), Holm-adjusted over the strategies,
Vargha-Delaney A12, and a TOST equivalence p within +-1 point (what a "level" claim needs).
--png FILE draws coverage against time: mean and band (min-max) over seeds x starts, one line
per strategy, a panel per room and an overall panel.
--world mujoco (or world = "mujoco") runs every cell on the Pioneer in MuJoCo, an independent
physics (the optional extra: pip install -e '.[mujoco]'); the default is gpvac's continuous world.
--grid compares grid programs (program files / best.json; default experiments/programs/*.txt)
with the grid simulator from every start pose of each room (fast).
--csv writes one row per run, --json prints everything (runs, summary, overall).
"""

EFFORT_EXAMPLES = """\
  gpvac effort checkpoints/lawnmower-runs/run-*             E over finished run folders
  gpvac effort --runs 4 lawnmower --out checkpoints/lawnmower-runs --jobs 2
  gpvac effort checkpoints/lawnmower-runs/run-* --target 60   success = best fitness >= 60
  gpvac effort checkpoints/lawnmower-runs/run-0[01] --against checkpoints/lawnmower-runs/run-0[23]

A run succeeds at the first generation whose best reaches the run's target_fitness (the
lawnmower: 64 squares). P(M,i) is the fraction of runs successful by generation i, R(z) =
ceil(ln(1-z)/ln(1-P)) the runs needed for success with probability z (0.99), I(M,i,z) =
M (i+1) R the individuals processed, and E = min_i I with its i*. --runs K CONFIG runs K
seeded runs first (seeds run.seed .. run.seed+K-1 into OUT/run-KK; finished ones are kept,
so an interrupted batch continues), then reports.

E comes with a 95 % percentile bootstrap interval: the runs are resampled with replacement
(--bootstrap 2000 resamples, --bootstrap-seed 0) and E recomputed each time. E is a minimum
over i of noisy estimates, so with few runs it is biased low (Christensen & Oppacher, EuroGP
2002: by 25 % or more at usual run counts); the interval shows the spread, not that bias.
--against RUN_DIR... also prints E / E_against (e.g. without ADFs / with ADFs) with its interval.
"""


def _csv_list(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def register(sub) -> None:
    p = add_command(sub, "compare", help="compare strategies across rooms (coverage table)",
                    description="Run strategies on SimRobot in several rooms with several seeds and "
                                "tabulate coverage, collisions and distance.",
                    examples=COMPARE_EXAMPLES)
    p.add_argument("items", nargs="*", metavar="CONFIG | WHAT",
                   help="a compare config (.toml), or strategies: north-south, concentric-squares, "
                        "boustrophedon, random-bounce, program files, best.json (default: those four)")
    p.add_argument("--rooms", type=_csv_list, metavar="R1,R2", help="comma-separated rooms")
    p.add_argument("--minutes", type=float, metavar="N", help="simulated minutes per run (default 20)")
    p.add_argument("--seeds", type=int, metavar="S", help="seeds per strategy and room (default 3)")
    p.add_argument("--first-seed", type=int, metavar="S0", help="first seed (default 0)")
    A.add_start(p, "start pose in every room (default: 0)", default=None)
    p.add_argument("--starts", type=int, metavar="N",
                   help="start poses per room, a dimension like seeds: start .. start+N-1 (default 1)")
    p.add_argument("--marks", type=A.number_list(0, 100_000, what="a minute"), metavar="M1,M2",
                   help="minutes at which coverage is also shown (default 5,10)")
    p.add_argument("--workers", type=A.workers(), metavar="N", help="processes (default 2)")
    from gpvac.robot.simulation import WORLDS

    p.add_argument("--world", choices=WORLDS, metavar="WORLD",
                   help="continuous (gpvac's own world, the default) or mujoco (the Pioneer in MuJoCo)")
    p.add_argument("--grid", action="store_true", help="compare grid programs in the grid simulator instead")
    p.add_argument("--budget", type=float, metavar="F", help=f"--grid: action budget x reachable cells ({DEFAULT_BUDGET_FACTOR:g})")
    p.add_argument("--csv", metavar="FILE", type=A.output_file, help="write one CSV row per run")
    p.add_argument("--markdown", metavar="FILE", type=A.output_file, help="write the table as Markdown")
    A.add_json(p, "print one JSON object instead of the table")
    p.add_argument("--png", metavar="FILE", type=A.output_png,
                   help="draw coverage against time (mean and band over seeds x starts, a panel per room and "
                        "an overall one); an existing FILE is replaced only if gpvac drew it")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_compare)

    e = add_command(sub, "effort", help="Koza's computational effort over evolution runs",
                    description="Read finished run folders (or run K seeded runs first) and print "
                                "P(M,i), R(z), I(M,i,z) and Koza's computational effort E.",
                    examples=EFFORT_EXAMPLES)
    e.add_argument("paths", nargs="+", metavar="RUN_DIR | CONFIG",
                   help="finished run folders; with --runs, one run config (.toml)")
    e.add_argument("--runs", type=A.integer(1, 10_000, "a number of runs"), metavar="K", help="first run K seeded runs of CONFIG into --out")
    e.add_argument("--out", metavar="DIR", type=A.output_dir, help="with --runs: the folder that receives run-00, run-01, ...")
    e.add_argument("--jobs", type=A.workers("a number of runs at once"), default=1, metavar="J", help="with --runs: runs at once (default 1)")
    e.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="with --runs: override a config key (repeatable)")
    e.add_argument("--workers", type=A.workers(), metavar="N", help="with --runs: evaluation processes per run")
    e.add_argument("--target", type=A.number(what="a fitness"), metavar="FITNESS",
                   help="success = best_so_far >= FITNESS in logbook.csv (default: each run's target_fitness)")
    e.add_argument("--z", type=A.number(0, 1, lo_open=True, hi_open=True, what="a probability"), default=0.99, help="success probability wanted (default 0.99)")
    e.add_argument("--every", action="store_true", help="one table row per generation")
    e.add_argument("--bootstrap", type=int, default=2000, metavar="B",
                   help="resamples of the runs for E's 95%% interval (default 2000; 0: none)")
    e.add_argument("--bootstrap-seed", type=int, default=0, metavar="S",
                   help="seed of the resampling (default 0): same runs and seed, same interval")
    e.add_argument("--against", nargs="+", metavar="RUN_DIR",
                   help="finished runs of a second configuration: also print E / E_against with its interval")
    A.add_json(e, "print one JSON object")
    e.set_defaults(func=_effort)


def _compare(args) -> int:
    from gpvac.errors import ConfigError
    from gpvac.science import (CompareConfig, format_csv, format_json, format_markdown, format_text,
                               load_compare_config)

    items = list(args.items)
    changes = {}
    A.check_outputs({"--csv": args.csv, "--markdown": args.markdown, "--png": args.png}, items)
    if items and _builtin_compare(items[0]):
        items[0] = _builtin_compare(items[0])
    if items and items[0].lower().endswith(".toml"):
        config = load_compare_config(items.pop(0))
        if items:  # strategies after the config are added to its own
            from gpvac.science.compare import default_grid_programs

            key = "grid_programs" if args.grid else "strategies"
            own = getattr(config, key) or (default_grid_programs() if args.grid else ())
            changes[key] = list(own) + items
    else:
        config = CompareConfig(source="the command line")
        if items:
            changes["grid_programs" if args.grid else "strategies"] = items
    if any(i.lower().endswith(".toml") for i in items):
        raise ConfigError(f"only one config file, and it comes first ({' '.join(args.items)})")
    for name in ("rooms", "minutes", "seeds", "first_seed", "start", "starts", "marks", "workers", "world"):
        value = getattr(args, name)
        if value is not None:
            changes[name] = value
    if args.budget is not None:
        changes["grid_budget"] = args.budget
    if changes:
        config = config.replace(**changes)
    if args.png:
        from gpvac.science.plot import check_png_target

        if args.grid:
            raise ConfigError("--png draws coverage against time of SimRobot runs; it does not go with --grid")
        check_png_target(args.png)
    if args.grid and args.world is not None:
        raise ConfigError("--world picks the robot's simulated world; --grid programs run in the grid world only")
    if args.grid:
        from gpvac.science.compare import run_grid_comparison

        cmp = run_grid_comparison(config)
    else:
        from gpvac.science.compare import run_comparison

        cmp = run_comparison(config, progress=False if (args.no_progress or args.json) else None)
    from gpvac.outputs import write_text

    if args.csv:
        write_text(args.csv, format_csv(cmp), "--csv table")
    if args.markdown:
        write_text(args.markdown, format_markdown(cmp), "--markdown table")
    if args.png:
        from gpvac.science.plot import plot_comparison

        plot_comparison(cmp, args.png)
    if args.json:
        print(format_json(cmp))
        return 0
    print(format_text(cmp))
    for flag, path in (("csv", args.csv), ("markdown", args.markdown), ("picture", args.png)):
        if path:
            print(f"{flag} written to {path}")
    return 0


def _builtin_compare(item: str) -> str | None:
    """The built-in compare config ``item`` names (``compare``, ``sweeps``), when ``item`` is no
    file here; None otherwise (a strategy name, a program, a config path)."""
    import os

    from gpvac.paths import builtin_config_path, config_kind

    if os.path.exists(item) or "/" in item:
        return None
    path = builtin_config_path(item)
    try:
        return str(path) if path is not None and config_kind(path) == "compare" else None
    except OSError:
        return None


def _effort(args) -> int:
    from gpvac.errors import ConfigError
    import math

    from gpvac.science.effort_runs import (effort_of_runs, effort_ratio, format_effort,
                                           format_ratio_interval, run_batch)

    run_dirs = list(args.paths)
    if args.runs is not None:
        if len(run_dirs) == 1 and not run_dirs[0].lower().endswith(".toml"):  # a built-in config's name
            from gpvac.paths import builtin_config_path

            named = builtin_config_path(run_dirs[0]) if "/" not in run_dirs[0] else None
            run_dirs = [str(named)] if named is not None else run_dirs
        if len(run_dirs) != 1 or not run_dirs[0].lower().endswith(".toml"):
            raise ConfigError("--runs K takes exactly one run config, e.g. "
                              "gpvac effort --runs 10 experiments/lawnmower.toml --out DIR")
        if not args.out:
            raise ConfigError("--runs needs --out DIR: the folder that receives the runs")
        overrides = list(args.overrides)
        if args.workers is not None:
            overrides.append(f"parallel.workers={args.workers}")
        echo = (lambda _m: None) if args.json else (lambda m: print(m, flush=True))
        run_dirs = run_batch(run_dirs[0], args.runs, args.out, overrides=overrides, jobs=args.jobs, echo=echo)
        if not args.json:
            print()
    elif args.out or args.overrides or args.workers is not None:
        raise ConfigError("--out, --set and --workers go with --runs K CONFIG")
    if not 0.0 < args.z < 1.0:
        raise ConfigError(f"--z {args.z}: must lie strictly between 0 and 1")
    if args.bootstrap < 0:
        raise ConfigError(f"--bootstrap {args.bootstrap}: must be 0 (none) or a number of resamples")
    result = effort_of_runs(run_dirs, target=args.target, z=args.z, bootstrap=args.bootstrap,
                            bootstrap_seed=args.bootstrap_seed)
    other = ratio = None
    if args.against:
        other = effort_of_runs(args.against, target=args.target, z=args.z, bootstrap=args.bootstrap,
                               bootstrap_seed=args.bootstrap_seed)
        ratio = effort_ratio(result, other, args.bootstrap, args.bootstrap_seed)
    if args.json:
        data = result.as_dict()
        if other is not None:
            r = ratio["ratio"]
            data["against"] = other.as_dict()
            data["ratio"] = {"value": None if math.isinf(r) else r,
                             "ci": ratio["ci"].as_dict() if ratio["ci"] is not None else None}
        print(json.dumps(data))
        return 0
    print(format_effort(result, every=args.every))
    if other is not None:
        print("\n--against:\n")
        print(format_effort(other, every=args.every))
        r = ratio["ratio"]
        print(f"\nE / E_against = {'inf' if math.isinf(r) else f'{r:.2f}'}"
              + (f"  {format_ratio_interval(ratio['ci'])}" if ratio["ci"] is not None else ""))
    return 0
