"""What a run leaves in its folder besides checkpoints, and the comparison table it prints.

``logbook.csv`` (one row per generation), ``best.json`` (the best program with its per-room
coverage), ``fitness.png`` (best and mean fitness over generations, drawn with Pillow) and
``best_<room>.png`` (the best program's route in every held-out room).
"""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path

from gpvac import __version__
from gpvac.evolve.run.checkpoint import write_atomic, write_atomic_with
from gpvac.evolve.run.evolver import log_columns
from gpvac.evolve.evaluation.problem import Problem, mean_coverage
from gpvac.paths import programs_dir
from gpvac.primitives import Program, load_program_file, parse_program

BASELINES = ("north_south", "random_walk")
#: The closing table's kind column: which rows are programs and which are robot strategies.
GRID_PROGRAM, ROBOT_STRATEGY = "grid program", "robot strategy"


def logbook_csv_text(rows) -> str:
    """The logbook as CSV; the ``world`` column says where each row's fitness came from."""
    rows = list(rows)
    columns = log_columns(rows[0].get("world", "grid")) if rows else log_columns()
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([repr(row[c]) if isinstance(row[c], float) else row[c] for c in columns])
    return buf.getvalue()


def write_logbook_csv(path: Path, rows) -> None:
    write_atomic(Path(path), logbook_csv_text(rows))


def best_record(state, config, problem: Problem, held_out_runs: dict | None = None) -> dict:
    """The content of ``best.json`` (its schema: :mod:`gpvac.primitives.best_json`); the
    held-out coverage from ``held_out_runs`` (:meth:`Problem.room_runs`) when given."""
    best = state.best
    pset = config.primitive_set
    program = parse_program(best["program"], pset)
    record = {"program": best["program"],
              "primitive_set": {"name": pset.name, "version": pset.version, "id": pset.id},
              "fitness": best["fitness"], "fitness_function": config.fitness.function,
              "world": _fitness_world(config),
              "generation_found": best["generation"], "generations_run": state.generation,
              "size": len(program), "height": program.height,
              "run": config.run.name, "seed": config.run.seed, "gpvac_version": __version__}
    if config.fitness.world != "grid":
        fit = config.fitness
        record["robot_fitness"] = {"minutes": fit.robot_minutes, "seeds": fit.robot_seeds,
                                   "starts": fit.robot_starts, "noise": fit.robot_noise,
                                   "bump_penalty": fit.robot_bump_penalty}
        if fit.robot_localize:
            record["robot_fitness"]["localize"] = True
        if fit.world == "staged":
            record["robot_fitness"]["staged_k"] = fit.staged_k
    if state.solved_generation is not None:
        record["solved_generation"] = state.solved_generation
    details = problem.report(program, seed=config.run.seed, held_out_runs=held_out_runs)
    if "lawn" in details:
        record["lawn"] = details["lawn"]
        return record
    grid = {part: {"world": "grid", "mean_coverage": mean_coverage(details[part]), "rooms": details[part]}
            for part in ("training", "held_out")}
    if config.fitness.world == "grid":
        for part in ("training", "held_out"):
            record[part] = {k: v for k, v in grid[part].items() if k != "world"}
        return record
    # fitness was scored on the simulated robot: its training and held-out figures are too
    # (the cases and minutes of the fitness); the grid world's are kept apart, labelled
    for part, rooms in (("training", problem.train_rooms), ("held_out", problem.held_out_rooms)):
        record[part] = robot_rooms(problem, program, rooms)
    record["grid"] = grid
    return record


def robot_rooms(problem: Problem, program: Program, rooms) -> dict:
    """Per-room coverage of ``program`` on the simulated robot under the run's robot fitness
    settings (its minutes, world seeds and starts): best.json's figures of a robot-world run."""
    from gpvac.robot.situated import SituatedEvaluator

    r = problem.spec.robot
    if not rooms:
        return {"world": "robot", "minutes": r.minutes, "mean_coverage": None, "rooms": {}}
    cases = r.cases(rooms)
    res = SituatedEvaluator(cases, minutes=r.minutes, noise=r.noise, localize=r.localize,
                            guard=r.guard).evaluate([program])
    per_room: dict = {}
    for j, case in enumerate(cases):
        entry = per_room.setdefault(case.room.name, {"cov": [], "bumps": []})
        entry["cov"].append(float(res.coverage[0, j]))
        entry["bumps"].append(int(res.collisions[0, j]))
    out = {name: {"coverage": round(sum(e["cov"]) / len(e["cov"]), 6), "runs": [round(v, 6) for v in e["cov"]],
                  "collisions": round(sum(e["bumps"]) / len(e["bumps"]), 3)} for name, e in per_room.items()}
    return {"world": "robot", "minutes": r.minutes, "seeds": r.seeds, "mean_coverage": mean_coverage(out),
            "rooms": out}


def _fitness_world(config) -> str:
    """Where best.json's ``fitness`` was measured (a staged run's best is robot-scored)."""
    return "grid" if config.fitness.world == "grid" else "robot"


def write_best_json(path: Path, record: dict) -> None:
    from gpvac.primitives.best_json import best_json_text

    write_atomic(Path(path), best_json_text(record))


def plot_fitness(path: Path, rows, title: str = "") -> None:
    from gpvac.evolve.run.fitness_plot import plot_fitness_png

    write_atomic_with(path, lambda tmp: plot_fitness_png(Path(tmp), rows, title))


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_") or "room"


def coverage_pictures(run_dir: Path, problem: Problem, held_out_runs: dict) -> list[Path]:
    """``best_<room>.png``: the best program's route from each held-out room's first start
    (``held_out_runs`` from :meth:`Problem.room_runs`, the runs best.json's numbers come from)."""
    if problem.kind != "vacuum":
        return []
    from gpvac.sim.render import render_room_png

    written = []
    for room in problem.held_out_rooms:
        res = held_out_runs[room.name][0]
        written.append(render_room_png(room, Path(run_dir) / f"best_{_safe(room.name)}.png",
                                       cleaned=res.cleaned, route=res.path, start=0))
    return written


def baseline_programs(pset) -> dict[str, Program]:
    """The hand-written baselines that exist for this primitive set (name -> program)."""
    found = {}
    for name in BASELINES:
        path = programs_dir() / f"{name}.txt"
        if path.is_file():
            try:
                prog = load_program_file(path)
            except Exception:  # a broken baseline file must not break a finished run
                continue
            if prog.pset.id == pset.id:
                found[name] = prog
    return found


def comparison_rows(problem: Problem, best: Program, record: dict | None = None) -> list[dict]:
    """Mean coverage on training and held-out rooms: the best program against the baselines.

    With ``record`` (best.json's content) the best program's numbers come from it, not from
    scoring it again; the baselines are scored together, one batch per room set."""
    seed = problem.config.run.seed
    labelled = [("evolved best", best)] + list(baseline_programs(best.pset).items())
    if record is not None and "grid" in record:  # a robot-world run: its grid figures are labelled apart
        record = record["grid"]
    known = record is not None and "training" in record and "held_out" in record
    todo = labelled[1:] if known else labelled
    scored = {"training": [None] * len(todo), "held_out": [None] * len(todo)}
    if todo:
        progs = [p for _, p in todo]
        for part, rooms in (("training", problem.train_rooms), ("held_out", problem.held_out_rooms)):
            scored[part] = [mean_coverage(d) for d in problem.room_coverages(progs, rooms, seed)]
    rows = []
    if known:
        rows.append({"program": "evolved best", "training": record["training"]["mean_coverage"],
                     "held_out": record["held_out"]["mean_coverage"]})
    for k, (label, _) in enumerate(todo):
        rows.append({"program": label, "training": scored["training"][k], "held_out": scored["held_out"][k]})
    return rows


def robot_column(problem: Problem, best: Program) -> dict[str, float] | None:
    """label -> mean held-out coverage on the simulated robot (None when the column is off)."""
    minutes = problem.config.rooms.held_out_robot_minutes
    if problem.kind != "vacuum" or minutes <= 0 or not problem.held_out_rooms:
        return None
    from gpvac.evolve.run.robot_table import robot_coverage

    programs = {"evolved best": best, **baseline_programs(best.pset)}
    return robot_coverage(programs, problem.held_out_rooms, minutes, problem.config.rooms.seed,
                          problem.config.parallel.workers)


def comparison_table(problem: Problem, best: Program, record: dict) -> str:
    if problem.kind == "lawnmower":
        lawn = record["lawn"]
        return (f"best program: {lawn['mowed']} of {lawn['squares']} squares mowed "
                f"({lawn['moves']} moves, {lawn['turns']} turns), {record['size']} nodes, "
                f"found in generation {record['generation_found']}")
    rows = comparison_rows(problem, best, record)
    robot = robot_column(problem, best)
    n_tr = f"training ({len(problem.train_rooms)} rooms, {problem.n_train_cases} starts)"
    n_ho = f"held-out ({len(problem.held_out_rooms)} rooms)"
    if robot is not None:
        for label in robot:
            if not any(r["program"] == label for r in rows):
                rows.append({"program": label, "training": None, "held_out": None})
    width = max(len(r["program"]) for r in rows) + 2
    programs = {"evolved best", *baseline_programs(best.pset)}
    kind = lambda r: GRID_PROGRAM if r["program"] in programs else ROBOT_STRATEGY  # noqa: E731
    kw = max(len(GRID_PROGRAM), len(ROBOT_STRATEGY)) + 2
    fmt = lambda v: "-" if v is None else f"{100 * v:6.1f} %"  # noqa: E731
    head = "mean coverage".ljust(width) + "kind".ljust(kw) + f"{'grid, ' + n_tr:>40}  {'grid, ' + n_ho:>24}"
    n_rb = f"robot, held-out ({problem.config.rooms.held_out_robot_minutes:g} min)"
    lines = [head + (f"  {n_rb:>26}" if robot is not None else "")]
    for r in rows:
        line = (r["program"].ljust(width) + kind(r).ljust(kw)
                + f"{fmt(r['training']):>40}  {fmt(r['held_out']):>24}")
        if robot is not None:
            line += f"  {fmt(robot.get(r['program'])):>26}"
        lines.append(line)
    if robot is not None:
        lines.append(f"{GRID_PROGRAM}: a program of the primitive set, run in the grid world and (robot column) "
                     f"by the program executor on the simulated robot; {ROBOT_STRATEGY}: a hand-designed "
                     f"behavior, robot only")
    return "\n".join(lines)
