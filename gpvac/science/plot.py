"""``gpvac compare --png``: coverage against time, one panel per room and an overall panel.

Each panel has one line per strategy: the mean coverage over that room's seeds x starts, and
a band from the lowest to the highest run. The overall panel averages the per-room means.
The picture carries a PNG text chunk ``Software: gpvac compare``; an existing file is only
replaced when it is such a picture (:func:`check_png_target`), so a typo cannot overwrite a
photo or a document.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from gpvac.errors import ConfigError
from gpvac.robot.simulation import WORLD_TITLES

SOFTWARE = "gpvac compare"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _written_by_gpvac(path: Path) -> bool:
    """True when ``path`` is a PNG whose text chunks name gpvac as its software."""
    try:
        data = path.read_bytes()
    except OSError:
        return False
    if not data.startswith(PNG_SIGNATURE):
        return False
    pos = len(PNG_SIGNATURE)
    while pos + 8 <= len(data):
        length = int.from_bytes(data[pos:pos + 4], "big")
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        if kind == b"tEXt":
            name, _, value = body.partition(b"\0")
            if name == b"Software" and value.startswith(b"gpvac"):
                return True
        if kind == b"IEND":
            break
        pos += 12 + length
    return False


def check_png_target(path) -> None:
    """Refuse (ConfigError) a --png FILE that exists and is not a PNG gpvac wrote, or whose
    folder does not exist."""
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"--png {path}: is a folder; give a file name such as compare.png")
    if path.exists() and not _written_by_gpvac(path):
        raise ConfigError(f"--png {path}: the file exists and is not a PNG picture gpvac drew; "
                          f"give a new file name (gpvac only replaces its own pictures)")
    if not path.parent.exists():
        raise ConfigError(f"--png {path}: folder {path.parent} does not exist")


def _curves(cmp, strategy: str, room: str):
    runs = [r for r in cmp.runs if r["strategy"] == strategy and r["room"] == room and r.get("curve")]
    if not runs:
        return None
    n = min(len(r["curve"]) for r in runs)
    t = np.array([p[0] for p in runs[0]["curve"][:n]])
    c = np.array([[p[1] for p in r["curve"][:n]] for r in runs])
    return t, c


def plot_comparison(cmp, path) -> None:
    """Draw ``cmp`` (a sim Comparison) to ``path`` (PNG), atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    rooms = [r["room"] for r in cmp.rooms]
    panels = rooms + ["overall"]
    cols = min(4, len(panels))
    rows = math.ceil(len(panels) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False, sharey=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    overall: dict[str, list] = {}
    for k, room in enumerate(rooms):
        ax = axes[k // cols][k % cols]
        for s, strategy in enumerate(cmp.strategies):
            got = _curves(cmp, strategy, room)
            if got is None:
                continue
            t, c = got
            colour = colours[s % len(colours)]
            ax.plot(t, c.mean(axis=0) * 100, color=colour, lw=1.4, label=strategy)
            if len(c) > 1:
                ax.fill_between(t, c.min(axis=0) * 100, c.max(axis=0) * 100, color=colour, alpha=0.18, lw=0)
            overall.setdefault(strategy, []).append((t, c.mean(axis=0)))
        ax.set_title(room, fontsize=9)
    ax = axes[len(rooms) // cols][len(rooms) % cols]
    for s, strategy in enumerate(cmp.strategies):
        got = overall.get(strategy)
        if not got:
            continue
        n = min(len(t) for t, _ in got)
        t = got[0][0][:n]
        m = np.array([c[:n] for _, c in got])
        colour = colours[s % len(colours)]
        ax.plot(t, m.mean(axis=0) * 100, color=colour, lw=1.8, label=strategy)
        if len(m) > 1:
            ax.fill_between(t, m.min(axis=0) * 100, m.max(axis=0) * 100, color=colour, alpha=0.12, lw=0)
    ax.set_title(f"overall (mean of {len(rooms)} rooms; band: lowest-highest room)", fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    for k in range(len(panels), rows * cols):
        axes[k // cols][k % cols].axis("off")
    for row in axes:
        for a in row:
            a.set_ylim(0, 100)
            a.grid(alpha=0.3)
    for a in axes[-1]:
        a.set_xlabel("simulated minutes")
    for row in axes:
        row[0].set_ylabel("coverage %")
    cfg = cmp.config
    fig.suptitle(f"coverage of the reachable floor on {WORLD_TITLES[cfg.world][0]}: mean over {cfg.seeds} "
                 f"seed(s) x {cfg.starts} start(s), band = lowest-highest run", fontsize=10)
    fig.tight_layout()
    from gpvac.outputs import write_with

    metadata = {"Software": SOFTWARE, "Title": "coverage of the reachable floor against simulated time",
                "Legend": "\n".join(f"line: {s} (mean); band: its lowest-highest run" for s in cmp.strategies),
                "Units": "x: simulated minutes; y: coverage %"}
    try:
        write_with(path, lambda tmp: fig.savefig(tmp, format="png", dpi=110, metadata=metadata),
                   "--png picture", ConfigError)
    finally:
        plt.close(fig)
