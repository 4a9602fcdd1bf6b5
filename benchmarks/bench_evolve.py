"""Speed of ``gpvac evolve``, side by side in one process run.

1. The paper-scale config (experiments/vacuum.toml): the split of a generation into
   evaluation and everything else (selection and variation, encoding, bookkeeping:
   tell, logbook.csv, checkpoint). Target: outside evaluation <= 10 %.
2. Two workers against one: on evaluation alone, on the populations of that run (target
   >= 1.85x), and on the whole run as a user starts it, ``gpvac evolve CONFIG --workers N``
   in a fresh process from start to exit, 1 and 2 workers alternately (target >= 1.6x; two
   cores give at most about 1.75-2x). Each pair's ratio is printed, then the median.
3. A whole run against DEAP's stock ``eaSimple`` + ``gp.compile`` + a Python grid world (the
   pattern of DEAP's ant example: primitives return closures) on the same config, fewer
   generations. The Python world is checked against the numba kernel on sample programs
   first, so both sides do the same work. Target: >= 150x.

    .venv/bin/python benchmarks/bench_evolve.py                  # all three (about 5 minutes)
    .venv/bin/python benchmarks/bench_evolve.py --stock-generations 1 --json out.json
    .venv/bin/python benchmarks/bench_evolve.py --skip-stock --whole-repeat 5
    .venv/bin/python benchmarks/bench_evolve.py --skip-stock --skip-evaluation --whole-repeat 2

The stock baseline compiles trees with ``gp.compile`` (eval): it runs only on trees DEAP
generated here, never on text from a file.
"""

from __future__ import annotations

import argparse
import json
import random
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

try:
    import resource  # CPU seconds of the whole runs (POSIX)
except ImportError:  # pragma: no cover - Windows
    resource = None

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gpvac.evolve import EvaluationPool, Evolver, Problem, evolve, load_config  # noqa: E402
from gpvac.evolve.run.driver import PHASES  # noqa: E402
from gpvac.sim.evaluate import cases_for  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _deap_grid import stock_toolbox  # noqa: E402

PAPER = ROOT / "experiments" / "vacuum.toml"


# -- 1. the split of a generation ---------------------------------------------------------------
def generation_split(config, generations: int, workers: int) -> dict:
    """Per-generation seconds of each phase of a real ``gpvac evolve`` run (generations 1..)."""
    cfg = config.replace("run", generations=generations).replace("parallel", workers=workers)
    with tempfile.TemporaryDirectory() as tmp:
        out = evolve(cfg, Path(tmp) / "run", quiet=True)
    ph = dict(out.phases)
    n = ph.pop("generations")
    per = {k: v / n for k, v in ph.items()}
    total = sum(per[k] for k in PHASES)
    outside = per["variation"] + per["encode"] + per["tell"] + per["bookkeeping_exposed"]
    per.update(total=total, outside_share=outside / total, generations=n,
               cases=Problem(cfg).n_train_cases)
    return per


def asked_populations(config, generations: int) -> list:
    """The programs each generation asks for (to time evaluation alone)."""
    cfg = config.replace("run", generations=generations).replace("parallel", workers=1)
    problem, evolver = Problem(cfg), Evolver(cfg)
    fitness = problem.evaluator()
    from gpvac.primitives.encode import encode_programs

    populations = []
    while not evolver.done:
        programs = evolver.ask()
        populations.append(programs)
        evolver.tell(fitness.fitness(encode_programs(programs), evolver.eval_seed))
    return populations


# -- 2. two workers against one -----------------------------------------------------------------
def worker_speedup(config, populations, repeats: int) -> dict:
    spec = Problem(config).spec
    times = {}
    for workers in (1, 2):
        with EvaluationPool(spec, workers) as pool:
            pool.evaluate(populations[0], 0)  # load the numba cache here
            pool.workers_ready(wait=True)  # and in the workers (until then this process evaluates alone)
            runs = []
            for _ in range(repeats):
                t = time.perf_counter()
                for programs in populations:
                    pool.evaluate(programs, 0)
                runs.append(time.perf_counter() - t)
        times[workers] = statistics.median(runs)
    return {"one_worker_s": times[1], "two_workers_s": times[2], "speedup": times[1] / times[2],
            "generations": len(populations)}


def whole_run_speedup(config_path: str, generations: int, repeats: int) -> dict:
    """``gpvac evolve`` in a fresh process, 1 and 2 workers alternately: wall seconds each."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    pairs = []
    with tempfile.TemporaryDirectory() as tmp:
        cpu = {}

        def once(workers: int) -> float:
            cmd = [sys.executable, "-m", "gpvac", "evolve", config_path, "--out", str(Path(tmp) / f"w{workers}"),
                   "--force", "--quiet", "--workers", str(workers), "--set", f"run.generations={generations}"]
            def used() -> float:
                if resource is None:
                    return float("nan")
                r = resource.getrusage(resource.RUSAGE_CHILDREN)
                return r.ru_utime + r.ru_stime
            before = used()
            t = time.perf_counter()
            subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
            wall = time.perf_counter() - t
            cpu[workers] = used() - before
            return wall
        once(1)  # numba cache, font cache and the like: not part of any pair
        loads, cpus = [], []
        for k in range(repeats):
            order = (1, 2) if k % 2 == 0 else (2, 1)
            load = os.getloadavg()[0]
            got = {w: once(w) for w in order}
            pairs.append((got[1], got[2]))
            cpus.append((cpu[1], cpu[2]))
            loads.append((load, os.getloadavg()[0]))
    ratios = [a / b for a, b in pairs]
    return {"pairs_s": pairs, "ratios": ratios, "speedup": statistics.median(ratios),
            "generations": generations, "load_before_after": loads, "cpu_s": cpus}


# -- 3. DEAP stock ------------------------------------------------------------------------------
def check_python_world(config, problem, tb, samples: int = 40):
    """The Python world and the numba kernel agree on random programs (same work, same fitness)."""
    random.seed(12345)
    trees = [tb.individual() for _ in range(samples)]
    mine = problem.evaluator()
    from gpvac.primitives import parse_program
    from gpvac.primitives.encode import encode_programs

    programs = [parse_program(str(t), config.primitive_set) for t in trees]
    expected = mine.fitness(encode_programs(programs))
    got = np.array([tb.evaluate(t)[0] for t in trees])
    worst = float(np.max(np.abs(expected - got)))
    assert worst < 1e-9, f"the Python world disagrees with the kernel by {worst}"
    return worst


def stock_run(config, generations: int) -> dict:
    from deap import algorithms, tools

    problem = Problem(config)
    budgets = problem.evaluator().grid.budgets
    tb, _ = stock_toolbox(config, cases_for(problem.train_rooms), budgets)
    check_python_world(config, problem, tb)
    random.seed(config.run.seed)
    t = time.perf_counter()
    pop = tb.population(n=config.population.size)
    hof = tools.HallOfFame(config.elitism.hall_of_fame)
    stats = tools.Statistics(lambda ind: ind.fitness.values[0])
    stats.register("max", max)
    _, log = algorithms.eaSimple(pop, tb, config.variation.crossover_probability,
                                 config.variation.mutation_probability, generations, stats=stats,
                                 halloffame=hof, verbose=False)
    wall = time.perf_counter() - t
    return {"wall_s": wall, "generations": generations, "evaluations": sum(r["nevals"] for r in log),
            "best": hof[0].fitness.values[0]}


def our_run(config, generations: int, workers: int) -> dict:
    cfg = config.replace("run", generations=generations).replace("parallel", workers=workers)
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        out = evolve(cfg, Path(tmp) / "run", quiet=True)
        wall = time.perf_counter() - t
        evals = sum(r["evals"] for r in json.loads(
            (Path(tmp) / "run" / sorted(p.name for p in (Path(tmp) / "run").glob("checkpoint-*.json"))[-1])
            .read_text())["logbook"])
    return {"wall_s": wall, "generations": generations, "evaluations": evals, "best": out.best["fitness"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", default=str(PAPER))
    ap.add_argument("--generations", type=int, default=None,
                    help="generations for the split and the worker comparison (default: the config's)")
    ap.add_argument("--repeat", type=int, default=3, help="repeats of the worker comparison (median)")
    ap.add_argument("--stock-generations", type=int, default=2,
                    help="generations of the DEAP-stock comparison (slow: default 2)")
    ap.add_argument("--whole-repeat", type=int, default=3,
                    help="1-vs-2-worker pairs of whole runs (median; 0 skips them)")
    ap.add_argument("--skip-stock", action="store_true")
    ap.add_argument("--skip-evaluation", action="store_true",
                    help="skip the evaluation-only worker comparison (2., first line)")
    ap.add_argument("--json", metavar="FILE", help="also write the numbers as JSON")
    args = ap.parse_args(argv)
    config = load_config(args.config)
    if args.generations is None:
        args.generations = config.run.generations
    results = {"config": args.config}

    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (wall-clock numbers: other work "
          f"on the machine inflates them)")
    split = generation_split(config, args.generations, workers=2)
    results["split"] = split
    print(f"1. generation split: gpvac evolve {Path(args.config).name}, 2 workers, generations 2..{args.generations} "
          f"({split['cases']} training cases), per generation:")
    notes = {"variation": "selection, crossover, mutation, describing new trees (ask)",
             "encode": "chunks of the encoded batch sent (ask encodes)",
             "bookkeeping": "logbook.csv + checkpoint of the previous generation, during evaluation",
             "evaluation": "rest of the wait for the workers", "tell": "statistics, hall of fame"}
    for k in PHASES:
        print(f"   {k:<12} {1000 * split[k]:8.1f} ms   {notes[k]}")
    print(f"   {'total':<12} {1000 * split['total']:8.1f} ms")
    print(f"   outside evaluation (variation + encode + tell + bookkeeping not hidden "
          f"{1000 * split['bookkeeping_exposed']:.1f} ms): {100 * split['outside_share']:.1f} % (target <= 10 %)")

    if not args.skip_evaluation:
        populations = asked_populations(config, args.generations)
        speed = worker_speedup(config, populations[1:], args.repeat)
        results["workers"] = speed
        print(f"2. evaluation of {speed['generations']} generations: 1 worker {speed['one_worker_s']:.3f} s, "
              f"2 workers {speed['two_workers_s']:.3f} s -> {speed['speedup']:.2f}x (target >= 1.85x)")
    if args.whole_repeat:
        whole = whole_run_speedup(args.config, args.generations, args.whole_repeat)
        results["whole_run_workers"] = whole
        print(f"   whole run, `gpvac evolve {Path(args.config).name}` ({args.generations} generations) in a "
              f"fresh process, 1 vs 2 workers:")
        for (a, b), r, (l0, l1), (ca, cb) in zip(whole["pairs_s"], whole["ratios"], whole["load_before_after"],
                                                  whole["cpu_s"]):
            print(f"      1 worker {a:7.2f} s, 2 workers {b:7.2f} s -> {r:.2f}x   (load {l0:.1f} -> {l1:.1f} "
                  f"on {os.cpu_count()} cores; CPU {ca:.1f} s and {cb:.1f} s)")
        print("      (a 1-worker wall time well above its CPU time means other work held the cores)")
        print(f"      median {whole['speedup']:.2f}x, spread {min(whole['ratios']):.2f}-{max(whole['ratios']):.2f}x "
              f"(target >= 1.6x)")

    if not args.skip_stock:
        g = args.stock_generations
        stock = stock_run(config, g)
        mine2 = our_run(config, g, workers=2)
        mine1 = our_run(config, g, workers=1)
        results["stock"] = {"deap": stock, "gpvac_2_workers": mine2, "gpvac_1_worker": mine1,
                            "ratio_2_workers": stock["wall_s"] / mine2["wall_s"],
                            "ratio_1_worker": stock["wall_s"] / mine1["wall_s"]}
        print(f"3. whole run, {g} generations after generation 0, population {config.population.size}:")
        print(f"   DEAP eaSimple + gp.compile + Python world: {stock['wall_s']:8.2f} s "
              f"({stock['evaluations']} evaluations, {stock['evaluations'] / stock['wall_s']:.0f}/s)")
        for label, m in (("gpvac evolve, 2 workers", mine2), ("gpvac evolve, 1 worker", mine1)):
            print(f"   {label:<42} {m['wall_s']:8.2f} s ({m['evaluations']} evaluations, "
                  f"{m['evaluations'] / m['wall_s']:.0f}/s) -> {stock['wall_s'] / m['wall_s']:.1f}x")
        print("   (target >= 150x)")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
