"""Small evolution runs for the tests: one base config, each test's own keys as overrides."""

from __future__ import annotations

import json

from gpvac.evolve import list_checkpoints, load_config

BASE = """
[run]
name = "tiny"

[population]
init_max_height = 4

[rooms]
train = ["empty_rectangle"]
held_out = ["bedroom"]

[parallel]
workers = 1
"""


def tiny_config(tmp_path, *overrides: str):
    """The base config with ``section.key=value`` overrides, read from ``tmp_path/tiny.toml``."""
    path = tmp_path / "tiny.toml"
    path.write_text(BASE)
    return load_config(path, list(overrides))


def edit_newest(run, change, *, compact: bool = False, redigest: bool = True) -> None:
    """Load the newest checkpoint of ``run``, let ``change`` edit its data, write it back.

    ``redigest`` (default) writes the digests of the edited fields too, as a forger would, so
    that the checks behind the digest are what a test meets; ``redigest=False`` leaves the
    digests as gpvac wrote them (then the digest check refuses the edit)."""
    from gpvac.evolve.run.checkpoint import DIGESTS, field_digest

    path = list_checkpoints(run)[0]
    data = json.loads(path.read_text())
    change(data)
    if redigest and isinstance(data.get(DIGESTS), dict):
        data[DIGESTS] = {k: field_digest(v) for k, v in data.items() if k not in ("format", DIGESTS)}
    path.write_text(json.dumps(data, separators=(",", ":")) if compact else json.dumps(data))
