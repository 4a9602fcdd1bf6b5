"""The study's tables and statistics from its test runs (SimRobot, sealed test rooms).

Everything is computed with the ROOM as the unit: a strategy's value in a room is the mean
over its seeds (and starts); tests pair rooms (gpvac.science.stats). The comparisons are the
study's program of record (per configuration) against each control and hand strategy, at the
10-minute mark and at the end of the test; Holm's correction runs over all of them.
"""

from __future__ import annotations

import statistics

import numpy as np

from gpvac.science import stats as S

#: Coverage columns of the tables: (key in a flattened run, header).
def coverage_columns(study) -> list[tuple[str, str]]:
    cols = [(f"cov@{m:g}", f"@{m:g} min") for m in study.test.marks if m < study.test.minutes]
    return cols + [("coverage", f"@{study.test.minutes:g} min")]


def _mean(values):
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if values else None


def strategy_row(runs: list[dict], label: str, cols) -> dict:
    """Mean over rooms of each room's mean (coverage columns, collisions), minutes to 90 %
    over the runs that got there (and how many did)."""
    row = {"strategy": label}
    for key, _ in cols + [("collisions", "")]:
        row[key] = _mean(S.room_means(runs, label, key).values())
    mine = [r for r in runs if r["strategy"] == label]
    t90 = [r["minutes_to_90"] for r in mine if r.get("minutes_to_90") is not None]
    row["minutes_to_90"] = float(np.mean(t90)) if t90 else None
    row["reached_90"] = f"{len(t90)}/{len(mine)}"
    return row


def _quartiles(values):
    values = [v for v in values if v is not None]
    if not values:
        return None
    q1, med, q3 = np.percentile(values, [25, 50, 75])
    return {"median": float(med), "q1": float(q1), "q3": float(q3), "n": len(values)}


def run_summary(runs_by_label: dict, run_labels: list[str], cols) -> dict:
    """Median and IQR over the runs' programs of record of the mean test coverage at each
    column, minutes to 90 % and collisions."""
    rows = [strategy_row(runs_by_label[label], label, cols) for label in run_labels]
    out = {key: _quartiles([r[key] for r in rows]) for key, _ in cols}
    out["minutes_to_90"] = _quartiles([r["minutes_to_90"] for r in rows])
    out["collisions"] = _quartiles([r["collisions"] for r in rows])
    out["runs"] = len(rows)
    return out


def comparisons(all_runs: list[dict], record: str, others: list[str], keys: list[str]) -> list[dict]:
    """``record`` against each of ``others`` at each key, rooms paired; Holm over all rows."""
    rows = []
    for key in keys:
        mine = S.room_means(all_runs, record, key)
        for other in others:
            row = S.compare_paired(mine, S.room_means(all_runs, other, key))
            rows.append({"record": record, "versus": other, "at": key, **row})
    for row, p in zip(rows, S.holm([r["p"] for r in rows])):
        row["p_holm"] = p
        row["verdict"] = S.verdict(row)
    return rows


def median_run_gain(all_runs: list[dict], run_labels: list[str], other: str, key: str) -> float | None:
    """The median over runs of (run's record - ``other``), each a mean over the common rooms."""
    theirs = S.room_means(all_runs, other, key)
    gains = []
    for label in run_labels:
        mine = S.room_means(all_runs, label, key)
        common = sorted(set(mine) & set(theirs))
        if common:
            gains.append(statistics.fmean(mine[r] - theirs[r] for r in common))
    return float(np.median(gains)) if gains else None


# -- text -----------------------------------------------------------------------------------
def _pct(v, digits=1):
    return "-" if v is None else f"{100 * v:.{digits}f} %"


def _num(v, fmt=".2f"):
    return "-" if v is None else format(v, fmt)


def _p(v):
    return "-" if v is None else ("< 0.0001" if v < 1e-4 else f"{v:.4f}")


def strategies_table(rows: list[dict], cols) -> list[str]:
    head = "| strategy | " + " | ".join(h for _, h in cols) + " | min to 90 % (reached) | collisions |"
    out = [head, "|---|" + "---:|" * (len(cols) + 2)]
    for r in rows:
        cells = [_pct(r[k]) for k, _ in cols]
        out.append(f"| {r['strategy']} | " + " | ".join(cells) +
                   f" | {_num(r['minutes_to_90'], '.1f')} ({r['reached_90']}) | {_num(r['collisions'], '.1f')} |")
    return out


def comparisons_table(rows: list[dict], headers: dict) -> list[str]:
    out = ["| record | versus | at | rooms | mean diff | median diff [95 % CI] | Wilcoxon p | Holm p | "
           "A12 | TOST p (+-1 pt) | verdict |", "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        if not r["rooms"]:
            continue
        ci = f"[{100 * r['ci_low']:+.1f}, {100 * r['ci_high']:+.1f}]"
        out.append(f"| {r['record']} | {r['versus']} | {headers.get(r['at'], r['at'])} | {r['rooms']} | "
                   f"{100 * r['mean_diff']:+.1f} | {100 * r['median_diff']:+.1f} {ci} | {_p(r['p'])} | "
                   f"{_p(r['p_holm'])} | {r['a12']:.2f} | {_p(r['tost_p'])} | {r['verdict']} |")
    return out


def room_table(all_runs: list[dict], labels: list[str], cols) -> list[str]:
    """One row per (test room, strategy): its mean over seeds at each column, collisions."""
    rooms = sorted({r["room"] for r in all_runs})
    out = ["| room | strategy | " + " | ".join(h for _, h in cols) + " | collisions | min to 90 % |",
           "|---|---|" + "---:|" * (len(cols) + 2)]
    for room in rooms:
        for label in labels:
            cell = [r for r in all_runs if r["strategy"] == label and r["room"] == room]
            if not cell:
                continue
            vals = [_pct(_mean(r.get(k) for r in cell)) for k, _ in cols]
            t90 = _mean(r.get("minutes_to_90") for r in cell)
            out.append(f"| {room} | {label} | " + " | ".join(vals) +
                       f" | {_num(_mean(r['collisions'] for r in cell), '.1f')} | {_num(t90, '.1f')} |")
    return out


def quartile_line(name: str, q: dict | None, pct: bool = True) -> str:
    if q is None:
        return f"| {name} | - | - |"
    f = (lambda v: f"{100 * v:.1f} %") if pct else (lambda v: f"{v:.2f}")
    return f"| {name} | {f(q['median'])} | {f(q['q1'])} - {f(q['q3'])} |"
