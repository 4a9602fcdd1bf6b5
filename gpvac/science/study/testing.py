"""The sealed test: every program of record, control and hand strategy on the test rooms, on
SimRobot (:func:`gpvac.science.compare.run_comparison`, the very runs ``gpvac compare``
makes), each strategy's runs cached in ``test/`` by what was run (a program's text or a
strategy's name), so a resumed study runs only what is missing and the same program picked
twice runs once. Nothing here chooses anything: the numbers are only reported.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from gpvac.errors import ConfigError

#: The test table's coverage columns: the marks and the final minute.
FINAL = "final"


def program_file(folder: Path, label: str, text: str, pset, comment: str) -> Path:
    from gpvac.evolve.run.checkpoint import write_atomic
    from gpvac.primitives import parse_program
    from gpvac.primitives.text import program_file_text

    path = folder / "programs" / f"{label}.txt"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, program_file_text(parse_program(text, pset), comment))
    return path


def _key(what: str, text: str | None, study) -> str:
    t = study.test
    ident = json.dumps([what if text is None else text, list(study.rooms.test), t.minutes, t.seeds,
                        t.first_seed, list(t.marks)])
    return hashlib.sha256(ident.encode()).hexdigest()[:16]


def test_runs(study, folder: Path, entries: list[dict], progress: bool | None = None,
              echo=print) -> dict[str, list[dict]]:
    """{label: [run records]} for ``entries`` ({"label", "what" (strategy name or program
    file), "text" (program text or None)}), run or read from the cache."""
    from gpvac.evolve.run.checkpoint import write_atomic
    from gpvac.science._compare_config import compare_config_from_dict
    from gpvac.science.compare import run_comparison

    cache = folder / "test"
    cache.mkdir(parents=True, exist_ok=True)
    t = study.test
    out = {}
    for e in entries:
        path = cache / f"{_key(e['what'] if e['text'] is None else '', e['text'], study)}.json"
        if path.is_file():  # the same program under another label (a control that is also a primitive) runs once
            out[e["label"]] = [{**r, "strategy": e["label"]} for r in json.loads(path.read_text())["runs"]]
            continue
        cfg = compare_config_from_dict({"compare": {
            "strategies": [str(e["what"])], "rooms": list(study.rooms.test), "minutes": t.minutes,
            "seeds": t.seeds, "first_seed": t.first_seed, "marks": list(t.marks), "workers": t.workers}},
            f"{study.source} [test]", checked_paths=True)
        echo(f"test: {e['label']} on {len(study.rooms.test)} rooms x {t.seeds} seeds, {t.minutes:g} min")
        cmp = run_comparison(cfg, progress=progress)
        if cmp.notes:
            for n in cmp.notes:
                echo(f"note: {n}")
        runs = [{k: v for k, v in r.items() if k != "curve"} for r in cmp.runs]
        for r in runs:
            r["strategy"] = e["label"]
        write_atomic(path, json.dumps({"label": e["label"], "what": str(e["what"]), "text": e["text"],
                                       "rooms": [x["room"] for x in cmp.rooms], "runs": runs}))
        out[e["label"]] = runs
    rooms = {tuple(sorted({r["room"] for r in runs})) for runs in out.values()}
    if len(rooms) > 1:
        raise ConfigError(f"{study.source}: the cached test runs cover different rooms; delete {cache} "
                          f"and run the study again")
    return out


def coverage_key(mark) -> str:
    return "coverage" if mark == FINAL else f"cov@{mark:g}"


def flatten(runs: list[dict]) -> list[dict]:
    """Records with the mark coverages as top-level keys (``cov@5``, ``cov@10``)."""
    out = []
    for r in runs:
        row = dict(r)
        for name, v in r.get("marks", {}).items():
            row[f"cov@{float(name.removesuffix('min')):g}"] = v
        out.append(row)
    return out
