"""``run_study``: the runs, the validation picks, the controls, the sealed test, the report.

The stages, each resumable (its results are kept in the study folder and reused):

1. runs/: every (configuration, seed) run, a normal run folder (:mod:`.runs`);
2. validation: each run's best ``candidates`` programs (and, under nsga2, its last Pareto
   front) on the validation rooms in the robot world; the validation-best within the
   collision budget is the run's program of record, and the best of those the study's;
3. controls at equal evaluations, picked the same way on the validation rooms
   (:mod:`.controls`);
4. test/: the programs of record, the controls' picks and the hand strategies on the test
   rooms on SimRobot (:mod:`.testing`); nothing there chooses anything;
5. the report: summary.md / summary.json (median and IQR over runs, the room-level tests),
   test_rooms.md, runs.csv, test_curve.png (each run's best so far on the test rooms, robot
   world, against evaluations); an nsga2 run's front is in its folder (front.json, front.png).

``study.json`` holds the study's identity (its config and the evolution config's digest);
a study folder whose identity differs is refused, naming what changed.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import sys
from pathlib import Path

from gpvac.configfile import flat_keys
from gpvac.errors import ConfigError
from gpvac.science.study import controls as C
from gpvac.science.study import peers as P
from gpvac.science.study import report as R
from gpvac.science.study.runs import checkpoints_of, do_run, final_state, plan_runs
from gpvac.science.study.scoring import RoomSetScorer, pick_record
from gpvac.science.study.testing import flatten, program_file, test_runs

STUDY_FILE = "study.json"


def _write(path: Path, text: str) -> None:
    from gpvac.evolve.run.checkpoint import write_atomic

    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, text)


def check_identity(study, folder: Path) -> dict:
    """Write or check ``study.json``; a ConfigError naming the changes if it differs. Returns
    the identity the study started with."""
    config_text = Path(study.study.config).read_bytes()
    ident = {"study": study.identity(), "evolution_config": hashlib.sha256(config_text).hexdigest()[:16]}
    path = folder / STUDY_FILE
    if path.is_file():
        try:
            old = json.loads(path.read_text())["identity"]
        except (OSError, ValueError, KeyError):
            raise ConfigError(f"{path}: unreadable; it is not a study folder gpvac wrote (move it away)") from None
        if _where_free(old) != _where_free(ident):
            a, b = flat_keys(old), flat_keys(ident)
            diff = [f"{k}: {a.get(k)!r} -> {b.get(k)!r}" for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
            raise ConfigError(f"{folder} holds a study with another config ({'; '.join(diff[:5])}). A study "
                              f"resumes only with the config it started with; give the new one another "
                              f"[study] name, or move {folder} away")
        return old  # as the study started: its report does not change with where it resumed
    else:
        folder.mkdir(parents=True, exist_ok=True)
        _write(path, json.dumps({"identity": ident, "source": study.source}, indent=1))
    return ident


def _where_free(ident: dict) -> dict:
    """The identity without the evolution config's path: its text is in the identity (a digest),
    so a study folder resumes from another checkout, an installed wheel or a moved project."""
    out = json.loads(json.dumps(ident))
    out.get("study", {}).get("study", {}).pop("config", None)
    return out


def _bar(total, desc, show, unit="run"):
    if not show:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, leave=False)


def _candidates(state, k: int, folder: Path | None) -> list[str]:
    """A run's hall of fame (its best ``k``), its best, and (nsga2: ``folder``) its last front."""
    from gpvac.evolve.run.front import read_front

    texts = [e[0] for e in state.hall_of_fame][:k]
    if state.best:
        texts.append(state.best["program"])
    if folder is not None:
        texts += [e["program"] for e in read_front(folder)]
    return list(dict.fromkeys(texts))


def _pick(scorer, texts, budget, extra=None):
    fit, col = scorer.score(texts)
    rec = pick_record(texts, fit.tolist(), col.tolist(), budget)
    rec["candidates"] = [{"program": t, "validation_fitness": float(f), "validation_collisions_per_min": float(c)}
                         for t, f, c in zip(texts, fit, col)]
    rec.update(extra or {})
    return rec


def run_study(study, progress: bool | None = None, echo=print, test: bool = True) -> dict:
    """Run (or resume) the whole study; returns the summary dict (also in summary.json)."""
    show = sys.stderr.isatty() if progress is None else progress
    folder = study.folder
    plans = plan_runs(study, folder)           # every run config checked before anything runs
    peer_plans = P.plan_peer_runs(study, folder)
    pset = plans[0].config.primitive_set
    prims = C.primitive_programs(pset, study.controls.primitives, study.source)  # bad controls: refused now
    hand = C.hand_programs(pset, study.controls.programs, study.source)
    ident = check_identity(study, folder)
    budget = study.validation.collision_budget
    k = study.validation.candidates

    # 1. the runs
    bar = _bar(len(plans) + len(peer_plans), "study runs", show)
    for plan in plans + peer_plans:
        echo(do_run(plan, progress_bar=show) if plan in plans else P.do_peer_run(plan, progress_bar=show))
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()

    # 2. validation picks
    echo(f"validation: each run's best {k} programs on {len(study.rooms.validation)} validation rooms")
    scorers = {}
    records, per_variant = {}, {}
    for plan in plans:
        if plan.variant not in scorers:
            scorers[plan.variant] = RoomSetScorer(plan.config, study.rooms.validation, "validation")
            scorers[plan.variant].load(folder / f"validation-cache-{plan.variant}.json")
        state = final_state(plan.folder)
        nsga2 = plan.config.selection.method == "nsga2"
        rec = _pick(scorers[plan.variant], _candidates(state, k, plan.folder if nsga2 else None), budget,
                    {"run": plan.name, "variant": plan.variant, "evaluations": state.evaluations,
                     "training_fitness": state.best["fitness"] if state.best else None})
        records[plan.name] = rec
        per_variant.setdefault(plan.variant, []).append(plan.name)
    for v, s in scorers.items():
        s.save(folder / f"validation-cache-{v}.json")
    variant_records = {}
    for v, names in per_variant.items():
        best = pick_record([records[n]["program"] for n in names],
                           [records[n]["validation_fitness"] for n in names],
                           [records[n]["validation_collisions_per_min"] for n in names], budget)
        run = next(n for n in names if records[n]["program"] == best["program"])
        variant_records[v] = {**best, "run": run}

    # 3. controls, on the first configuration's settings
    first = [p for p in plans if p.variant == plans[0].variant]
    scorer = scorers[plans[0].variant]
    ctrl: dict[str, dict] = {}
    cfg = study.controls
    if cfg.random_search:
        total = sum(final_state(p.folder).evaluations for p in first)
        raced = ", raced as the runs are" if cfg.random_search_racing else ""
        echo(f"controls: random search, {total:,} programs ({len(first)} runs' evaluations{raced}); saved as it goes")
        rbar = _bar(total, "random search", show, unit="program")
        picks = []
        for p in first:
            ranked = C.random_search(p.config, final_state(p.folder).evaluations, p.index,
                                     study.study.first_seed, folder / "controls" / f"random-{p.index:02d}.json", rbar,
                                     racing=cfg.random_search_racing)
            picks.append(_pick(scorer, [t for t, _ in ranked[:k]], budget, {"run": p.index}))
        if rbar is not None:
            rbar.close()
        ctrl["random-search"] = _best_of(picks, budget, "random search, equal evaluations per run")
    others = [n for n, on in (("the best of generation 0", cfg.generation0), ("each primitive alone", prims),
                              ("the hand-written programs", hand)) if on]
    if others:
        echo(f"controls: {', '.join(others)}")
    if cfg.generation0:
        picks = [_pick(scorer, [t for t, _ in C.generation0(checkpoints_of(p.folder))[:k]], budget, {"run": p.index})
                 for p in first]
        ctrl["generation-0"] = _best_of(picks, budget, "the best of generation 0")
    if prims:
        ctrl["best-primitive"] = {**_pick(scorer, prims, budget), "about": "the best one-primitive program"}
    if hand:
        texts = [t for _, t in hand]
        rec = _pick(scorer, texts, budget)
        rec["file"] = next(n for n, t in hand if t == rec["program"])
        ctrl["best-hand-written"] = {**rec, "about": f"the best hand-written program of the pool ({rec['file']})"}
    scorer.save(folder / f"validation-cache-{plans[0].variant}.json")
    peer_runs, peer_records = P.pick_peer_records(study, peer_plans)
    validation = {"runs": records, "records": variant_records, "controls": ctrl,
                  "peer_runs": peer_runs, "peer_records": peer_records,
                  "rooms": list(study.rooms.validation), "collision_budget": budget}
    _write(folder / "validation.json", json.dumps(validation, indent=1))
    for v, rec in variant_records.items():
        _write(folder / f"record-{v}.json", record_json(rec, pset, study, v))
    notes = [f"{n}: {r['note']}" for n, r in {**records, **ctrl}.items() if r.get("note")]
    for n in notes:
        echo(f"note: {n}")
    for v, rec in variant_records.items():
        echo(f"validation: the record of {v} is {rec['run']}'s pick, fitness {rec['validation_fitness']:.4f}")
    if not test:
        return {"validation": validation}
    echo(f"test: {len(study.rooms.test)} sealed test rooms, {study.test.minutes:g} simulated min, "
         f"{study.test.seeds} seed(s) a room")

    # 4. the sealed test
    entries = []
    for plan in plans:
        path = program_file(folder, plan.name, records[plan.name]["program"], pset,
                            f"study {study.study.name}: program of record of run {plan.name} (picked on validation)")
        entries.append({"label": plan.name, "what": str(path), "text": records[plan.name]["program"]})
    for name, rec in ctrl.items():
        label = name if name != "best-primitive" else f"primitive:{rec['program']}"
        path = program_file(folder, name, rec["program"], pset, f"study {study.study.name}: control {rec['about']}")
        entries.append({"label": label, "what": str(path), "text": rec["program"]})
        rec["label"] = label
    entries += P.test_entries(peer_runs)
    for s in study.test.strategies:
        entries.append({"label": s, "what": s, "text": None})
    got = test_runs(study, folder, entries, progress=show, echo=echo)
    all_runs = [r for e in entries for r in flatten(got[e["label"]])]
    summary = build_report(study, folder, plans, records, variant_records, ctrl, all_runs, ident,
                           (peer_plans, peer_runs, peer_records))
    # 5. the curve over evaluations (robot world, test rooms)
    test_curve(study, folder, plans, show)
    return summary


def _best_of(picks: list[dict], budget: float, about: str) -> dict:
    best = pick_record([p["program"] for p in picks], [p["validation_fitness"] for p in picks],
                       [p["validation_collisions_per_min"] for p in picks], budget)
    return {**best, "about": about, "per_run": picks}


def record_json(rec: dict, pset, study, variant: str) -> str:
    from gpvac.primitives.best_json import best_json_text

    return best_json_text({
        "program": rec["program"],
        "primitive_set": {"name": pset.name, "version": pset.version, "id": pset.id},
        "fitness": rec["validation_fitness"], "world": "robot", "chosen_on": "validation rooms",
        "study": study.study.name, "variant": variant, "run": rec["run"],
        "validation_rooms": list(study.rooms.validation),
        "validation_collisions_per_min": rec["validation_collisions_per_min"],
        "within_collision_budget": rec["within_budget"], "note": rec["note"]})


def build_report(study, folder, plans, records, variant_records, ctrl, all_runs, ident, peers=((), {}, {})) -> dict:
    peer_plans, peer_runs, peer_records = peers
    cols = R.coverage_columns(study)
    headers = dict(cols)
    labels = list(dict.fromkeys(r["strategy"] for r in all_runs))
    run_labels = {v: [p.name for p in plans if p.variant == v] for v in variant_records}
    run_labels.update({v: [p.name for p in peer_plans if p.variant == v] for v in peer_records})
    rows = [R.strategy_row(all_runs, label, cols) for label in labels]
    keys = [c for c, _ in cols if c in ("cov@10", "coverage")] or [cols[-1][0]]
    peer_labels = [rec["run"] for rec in peer_records.values()]
    others = [ctrl[n]["label"] for n in ctrl] + peer_labels + list(study.test.strategies)
    comps = []
    for v, rec in variant_records.items():
        comps += R.comparisons(all_runs, rec["run"], others, keys)
    for rec in peer_records.values():  # each peer's record against the hand strategies
        comps += R.comparisons(all_runs, rec["run"], list(study.test.strategies), keys)
    from gpvac.science.stats import holm, verdict

    for row, p in zip(comps, holm([r["p"] for r in comps])):  # Holm over every comparison made
        row["p_holm"] = p
        row["verdict"] = verdict(row)
    runs_summary = {}
    for v, names in run_labels.items():
        runs_summary[v] = R.run_summary({n: [r for r in all_runs if r["strategy"] == n] for n in names}, names, cols)
    gains = {}
    if "best-primitive" in ctrl:
        for v in variant_records:
            names = run_labels[v]
            gains[v] = {key: R.median_run_gain(all_runs, names, ctrl["best-primitive"]["label"], key) for key in keys}
    plan0 = plans[0].config
    scale = {"runs": study.study.runs, "population": plan0.population.size, "generations": plan0.run.generations,
             "evaluations_per_run": {n: r["evaluations"] for n, r in records.items()}}
    summary = {"study": study.study.name, "identity": ident, "scale": scale,
               "rooms": {k: list(getattr(study.rooms, k)) for k in ("train", "validation", "test")},
               "test_rooms_run": sorted({r["room"] for r in all_runs}),
               "records": variant_records, "peer_records": peer_records, "peer_runs": peer_runs,
               "strategies": rows, "runs_summary": runs_summary,
               "median_run_gain_over_best_primitive": gains, "comparisons": comps}
    _write(folder / "summary.json", json.dumps(summary, indent=1, default=float))
    _write(folder / "summary.md", summary_markdown(study, summary, cols, headers, records, ctrl))
    _write(folder / "test_rooms.md", "\n".join(
        [f"# {study.study.name}: test rooms (SimRobot, {study.test.minutes:g} min, seeds "
         f"{study.test.first_seed}..{study.test.first_seed + study.test.seeds - 1}; mean over seeds)", ""]
        + R.room_table(all_runs, labels, cols)) + "\n")
    _write(folder / "runs.csv", runs_csv(all_runs, cols))
    return summary


def runs_csv(all_runs, cols) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    keys = ["strategy", "room", "seed", "start"] + [k for k, _ in cols] + ["collisions", "minutes_to_90", "distance_m"]
    w.writerow(keys)
    for r in all_runs:
        w.writerow(["" if r.get(k) is None else r.get(k) for k in keys])
    return buf.getvalue()


def summary_markdown(study, s, cols, headers, records, ctrl) -> str:
    sc = s["scale"]
    evals = list(sc["evaluations_per_run"].values())
    out = [f"# Study {study.study.name}", "",
           f"{sc['runs']} runs per configuration x population {sc['population']} x {sc['generations']} "
           f"generations ({min(evals)}-{max(evals)} evaluations per run); "
           f"{len(s['rooms']['train'])} training, {len(s['rooms']['validation'])} validation and "
           f"{len(s['test_rooms_run'])} test rooms. Test: SimRobot, {study.test.minutes:g} simulated min, "
           f"{study.test.seeds} seeds per room; every value is a mean over rooms of the room's mean over seeds.",
           "", "## Programs of record (picked on the validation rooms)", "",
           "| configuration | run | validation fitness | collisions / min | program |", "|---|---|---:|---:|---|"]
    for v, rec in s["records"].items():
        out.append(f"| {v} | {rec['run']} | {rec['validation_fitness']:.4f} | "
                   f"{rec['validation_collisions_per_min']:.2f} | `{rec['program']}` |")
    for v, rec in s.get("peer_records", {}).items():
        out.append(f"| {v} (peer) | {rec['run']} | {rec['validation_fitness']:.4f} | "
                   f"{rec['validation_collisions_per_min']:.2f} | network genome `{rec['best_json']}` "
                   f"({rec['evaluations']} evaluations) |")
    out += ["", "Controls (each picked on the validation rooms as the runs' records are):", "",
            "| control | validation fitness | program |", "|---|---:|---|"]
    for name, rec in ctrl.items():
        out.append(f"| {rec['label']} ({rec['about']}) | {rec['validation_fitness']:.4f} | `{rec['program']}` |")
    out += ["", "## Over runs: each run's program of record on the test rooms", "",
            "| configuration: quantity | median | IQR |", "|---|---:|---|"]
    for v, q in s["runs_summary"].items():
        for key, head in cols:
            out.append(R.quartile_line(f"{v}: coverage {head}", q[key]))
        out.append(R.quartile_line(f"{v}: minutes to 90 %", q["minutes_to_90"], pct=False))
        out.append(R.quartile_line(f"{v}: collisions per run", q["collisions"], pct=False))
    for v, g in s["median_run_gain_over_best_primitive"].items():
        shown = ", ".join(f"{headers.get(k, k)} {100 * x:+.1f} points" for k, x in g.items() if x is not None)
        out.append(f"\nMedian run's record minus the best one-primitive program ({v}): {shown}.")
    out += ["", "## Every strategy on the test rooms", ""] + R.strategies_table(s["strategies"], cols)
    out += ["", "## Room-level tests (paired by room; Holm over all rows)", ""]
    out += R.comparisons_table(s["comparisons"], headers)
    out += ["", "A verdict 'level' needs TOST p < 0.05 (equivalent within +-1 point); 'undecided' is "
                "neither a difference nor an equivalence."]
    notes = [f"{n}: {r['note']}" for n, r in {**records, **ctrl}.items() if r.get("note")]
    out += [f"\nNote: {n}" for n in notes]
    return "\n".join(out) + "\n"


def test_curve(study, folder: Path, plans, show) -> None:
    """Each run's best so far (per generation) on the test rooms in the robot world, coverage
    at the run's robot minutes, against evaluations: test_curve.json and test_curve.png."""
    curves = {}
    scorer = None
    for plan in plans:
        if scorer is None or scorer.variant != plan.variant:
            scorer = RoomSetScorer(plan.config, study.rooms.test, "test", coverage=True)
            scorer.variant = plan.variant
            scorer.load(folder / f"test-curve-cache-{plan.variant}.json")
        points = [(ck.state.evaluations, ck.state.best["program"]) for ck in checkpoints_of(plan.folder)
                  if ck.state.best]
        cov, _ = scorer.score([t for _, t in points])
        curves[plan.name] = [[e, float(c)] for (e, _), c in zip(points, cov)]
        scorer.save(folder / f"test-curve-cache-{plan.variant}.json")
    _write(folder / "test_curve.json", json.dumps(curves, indent=0))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for name, pts in curves.items():
        ax.plot([p[0] for p in pts], [100 * p[1] for p in pts], drawstyle="steps-post", lw=1, label=name)
    minutes = plans[0].config.fitness.robot_minutes
    ax.set_xlabel("evaluations")
    ax.set_ylabel(f"test coverage at {minutes:g} min (%)")
    ax.set_title(f"{study.study.name}: best so far on the {len(study.rooms.test)} test rooms (robot world)",
                 fontsize=9)
    if len(curves) <= 12:
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(folder / "test_curve.png", dpi=110)
    plt.close(fig)
