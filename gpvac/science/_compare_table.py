"""A :class:`~gpvac.science.compare.Comparison` as a text table, Markdown, CSV or JSON."""

from __future__ import annotations

import csv
import io
import json

from gpvac.robot.simulation import WORLD_TITLES


def _columns(cmp) -> list[tuple[str, str]]:
    """(header, summary key) of the per-cell table."""
    a, b = cmp.count_names
    final = "final" if cmp.mode == "grid" else f"{cmp.config.minutes:g} min"
    cols = [("room", "room"), ("m²", "area_m2"), ("strategy", "strategy")]
    cols += [(f"@{m}", f"coverage_at_{m}") for m in cmp.mark_names]
    cols += [(f"coverage {final}", "coverage"), ("min-max", "range"),
             (a, f"{a}_mean"), ("actions" if b == "actions" else "distance m", f"{b}_mean")]
    if cmp.mode == "sim":
        cols += [("min to 90%", "t90"), ("overlap", "overlap_mean"), ("rotations", "rotations_mean"),
                 ("pose err m", "pose_error_mean_m_mean")]
    return cols


def _cell(row: dict, key: str) -> str:
    if key == "coverage":
        sd = f" ± {row['coverage_sd']:.1%}" if row["runs"] > 1 else ""
        return f"{row['coverage_mean']:.1%}{sd}"
    if key == "range":
        return f"{row['coverage_min']:.1%}-{row['coverage_max']:.1%}"
    if key == "t90":
        t, n = row["minutes_to_90_mean"], row["reached_90"]
        if t is None:
            return "never"
        return f"{t:.1f}" + ("" if n == row["runs"] else f" ({n}/{row['runs']})")
    value = row[key]
    if value is None:
        return "-"
    if key == "overlap_mean":
        return f"{value:.0%}"
    if key == "pose_error_mean_m_mean":
        return f"{value:.2f}"
    if key.startswith("coverage_at_"):
        return f"{value:.1%}"
    if isinstance(value, float):
        return f"{value:g}" if key == "area_m2" else f"{value:.1f}"
    return str(value)


def _grid(cmp) -> tuple[list[str], list[list[str]]]:
    cols = _columns(cmp)
    rows = [[_cell(r, key) for _, key in cols] for r in cmp.summary()]
    return [h for h, _ in cols], rows


def _p(o: dict) -> str:
    if o["vs_best_p"] is None:
        return "(best)" if o["strategy"] == o["vs_best"] else "-"

    def shown(p):  # p-values are kept to 4 decimals
        return "< 0.0001" if p < 1e-4 else f"{p:.3g}"

    holm = o.get("vs_best_p_holm")
    text = f"{o['vs_best_diff']:+.1%}, p = {shown(o['vs_best_p'])}"
    if holm is not None:
        text += f" (Holm {shown(holm)})"
    if o.get("vs_best_a12") is not None:
        text += f", A12 = {o['vs_best_a12']:.2f}"
    if o.get("vs_best_tost_p") is not None:
        text += f", TOST +-1 pt p = {shown(o['vs_best_tost_p'])}"
    return text + f" (n = {o['pairs']} rooms)"


def _overall_lines(cmp) -> list[list[str]]:
    return [[o["strategy"], f"{o['coverage_mean']:.1%}", f"{o['best_in']} of {len(cmp.rooms)}", _p(o)]
            for o in cmp.overall()]


def _heading(cmp) -> str:
    cfg = cmp.config
    if cmp.mode == "grid":
        return (f"grid programs, action budget {cfg.grid_budget:g} x reachable cells, every start pose "
                f"of each room (spread over starts)")
    seeds = (f"seed {cfg.first_seed}" if cfg.seeds == 1
             else f"seeds {cfg.first_seed}..{cfg.first_seed + cfg.seeds - 1}")
    starts = (f"start {cfg.start}" if cfg.starts == 1
              else f"starts {cfg.start}..{cfg.start + cfg.starts - 1}")
    robot, world = WORLD_TITLES[cfg.world]
    return (f"{robot} ({world}), {cfg.minutes:g} simulated min, {seeds}, {starts}; "
            f"coverage = swept fraction of the reachable floor, mean ± sd over seeds x starts")


def format_text(cmp) -> str:
    header, rows = _grid(cmp)
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(header)]
    numeric = [i >= 3 or i == 1 for i in range(len(header))]

    def line(cells):
        return "  ".join(c.rjust(w) if num else c.ljust(w) for c, w, num in zip(cells, widths, numeric)).rstrip()

    out = [_heading(cmp), "", line(header), line(["-" * w for w in widths])]
    last_room = None
    for r in rows:
        shown = list(r)
        if r[0] == last_room:
            shown[0], shown[1] = "", ""
        elif last_room is not None:
            out.append("")
        last_room = r[0]
        out.append(line(shown))
    out += ["", "overall (mean over rooms of the mean coverage; rooms where best; against the best, "
                "the room as the unit (mean over seeds x starts first): mean difference, paired "
                "Wilcoxon signed-rank p, Holm-adjusted over the strategies, Vargha-Delaney A12, "
                "TOST equivalence within +-1 point):"]
    width = max([24] + [len(o[0]) for o in _overall_lines(cmp)])
    for s, c, b, p in _overall_lines(cmp):
        out.append(f"  {s:<{width}} {c:>6}   best in {b:<8}  {p}")
    out += [f"note: {n}" for n in cmp.notes]
    return "\n".join(out)


def format_markdown(cmp) -> str:
    header, rows = _grid(cmp)
    out = [f"_{_heading(cmp)}_", "", "| " + " | ".join(header) + " |",
           "|" + "|".join("---" if i in (0, 2) else "---:" for i in range(len(header))) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    out += ["", "| strategy | mean coverage over rooms | best in | vs the best, rooms as the unit: mean difference, Wilcoxon p (Holm), A12, TOST p |",
            "|---|---:|---:|---|"]
    out += [f"| {s} | {c} | {b} | {p} |" for s, c, b, p in _overall_lines(cmp)]
    out += [f"\nNote: {n}" for n in cmp.notes]
    return "\n".join(out) + "\n"


def format_csv(cmp) -> str:
    """One row per run (not the summary), so that any statistic can be recomputed."""
    from gpvac.science.compare import METRICS

    a, b = cmp.count_names
    which = ["start"] if cmp.mode == "grid" else ["seed", "start", "odometry_error", "lighting"]
    extra = ["minutes"] if cmp.mode == "sim" else []
    metrics = list(METRICS) if cmp.mode == "sim" else []
    header = (["strategy", "room", *which, "coverage", *extra, a, b] + [f"coverage_at_{m}" for m in cmp.mark_names]
              + metrics)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in cmp.runs:
        w.writerow([r["strategy"], r["room"], *(r[k] for k in which), r["coverage"], *(r[k] for k in extra),
                    r[a], r[b]] + [r["marks"][m] for m in cmp.mark_names]
                   + ["" if r[k] is None else r[k] for k in metrics])
    return buf.getvalue()


def format_json(cmp) -> str:
    return json.dumps(cmp.as_dict(), indent=1)
