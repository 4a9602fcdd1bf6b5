"""A network controller's best.json as a strategy: the evolved network alone under a priority
arbiter (:func:`gpvac.robot.network.network_arbiter`), no pose corrector (it reads no pose).

A best.json holds a network when it has ``"genome": {"kind": "network", ...}``; its weights
are checked against its shape (a genome of the wrong length is refused, naming the file).
"""

from __future__ import annotations

import json
from pathlib import Path

from gpvac.errors import GpvacError


def network_genome(path):
    """(shape, weights) of a network best.json, or None when ``path`` holds no network genome."""
    path = Path(path)
    if path.suffix.lower() != ".json" or not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None  # the program reader says what is wrong with it
    if not isinstance(data, dict) or "genome" not in data:
        return None
    from gpvac.robot.network import genome_from_dict

    genome = data["genome"]
    if not isinstance(genome, dict) or genome.get("kind") != "network":
        raise GpvacError(f"{path}: genome: unknown kind {genome.get('kind') if isinstance(genome, dict) else genome!r}; "
                         f"gpvac runs \"network\" genomes and programs")
    return genome_from_dict(genome, f"{path}: genome")


def network_plan(path, shape, weights):
    from gpvac.robot.network import network_arbiter
    from gpvac.robot.strategies import Plan

    arb = network_arbiter(shape, weights)
    name = f"network {Path(path).name}"
    return Plan(name, arb, None, f"{name} ({shape.label})", arb.behaviors[-1][0])
