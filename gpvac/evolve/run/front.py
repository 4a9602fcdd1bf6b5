"""An nsga2 run's last Pareto front: ``front.json`` (program, fitness, collisions per
simulated minute, best fitness first) and ``front.png`` (fitness against collisions)."""

from __future__ import annotations

import json
from pathlib import Path

from gpvac.evolve.run.checkpoint import write_atomic

FRONT_FILES = ("front.json", "front.png")


def write_front(run_dir: Path, evolver, title: str = "") -> list[dict]:
    front = [{"program": str(p), "fitness": f, "collisions_per_min": c} for p, f, c in evolver.pareto_front()]
    write_atomic(Path(run_dir) / "front.json", json.dumps({"generation": evolver.generation, "front": front},
                                                          indent=1) + "\n")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.6))
    pts = sorted((e["collisions_per_min"], e["fitness"]) for e in front)
    ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", drawstyle="steps-post")
    ax.set_xlabel("collisions per simulated minute (training rooms)")
    ax.set_ylabel("fitness (training rooms)")
    ax.set_title(f"Pareto front of generation {evolver.generation}" + (f": {title}" if title else ""), fontsize=9)
    fig.tight_layout()
    tmp = Path(run_dir) / ".front.png.tmp"
    fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    tmp.replace(Path(run_dir) / "front.png")
    return front


def read_front(run_dir: Path) -> list[dict]:
    return json.loads((Path(run_dir) / "front.json").read_text())["front"]
