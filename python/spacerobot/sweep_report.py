"""A sweep's tables: OUT/sweep.csv (one row per case, floats written exactly) and the
summary markdown: first the tracking share with its 95 % interval, then the outcome
classes (spacerobot.scoring) with their peaks, percentiles, and what goes with failure
(spacerobot.causes)."""

from __future__ import annotations

import csv
import math
import time
from pathlib import Path

import numpy as np

from spacerobot import causes
from spacerobot.runner import INFO_COLUMNS, METRIC_COLUMNS, OUTCOME_COLUMNS, SweepResult
from spacerobot.sampling import D_INPUTS
from spacerobot.scoring import (
    CLASSES,
    LABELS,
    LATE,
    LINK_MODES,
    STEADY,
    THRESHOLD,
    TRACKS,
    Share,
    row_class,
    tracking_share,
)


def columns(rows):
    first = rows[0]
    params = [k for k in first if k.startswith("nominal_")]
    return (
        ["index", "seed"]
        + params
        + ["d_shape"]
        + [f"{n}_amp" for n in D_INPUTS]
        + OUTCOME_COLUMNS
        + METRIC_COLUMNS
        + INFO_COLUMNS
    )


def _cell(x):
    if isinstance(x, float):
        return "" if math.isnan(x) else repr(x)  # repr: the shortest string that reads back exactly
    return x


def write_csv(rows, path):
    cols = columns(rows)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for row in rows:
            w.writerow([_cell(row[c]) for c in cols])


def read_csv(path):
    """Rows as dicts, numbers as float/int (empty = NaN): the inverse of write_csv."""
    text = {"seed", "index", "d_shape", "outcome", "status", "fmu", "variable", "message", "worker", "instance_run"}
    out = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            r = {}
            for k, v in row.items():
                if k in ("index", "seed", "instance_run"):
                    r[k] = int(v)
                elif k in text:
                    r[k] = v
                else:
                    r[k] = float(v) if v != "" else float("nan")
            out.append(r)
    return out


def disturbance_text(info) -> str:
    """The disturbance model of a study, for titles: "no disturbance" or "d (shape) ∈ [0, d_max] N.m"."""
    if info["d_max"] == 0:
        return "no disturbance"
    return f"d ({info['disturbance']}) ∈ [0, {info['d_max']:g}] N.m"


def outcome_label(row):
    """How a run ended, in detail: its status and the variable named ("discard (delta11)")."""
    return row["status"] + (f" ({row['variable']})" if row["variable"] else "")


def as_array(rows, key):
    """The column `key` of `rows` as a float array."""
    return np.array([r[key] for r in rows], dtype=float)


def by_class(rows) -> dict[str, list[dict]]:
    """The rows of each outcome class (every class, in report order; some may be empty)."""
    out = {name: [] for name, _ in CLASSES}
    for r in rows:
        out[row_class(r)].append(r)
    return out


#: The peaks reported per class (the largest over its runs, up to where each ended): (column, header, unit).
CLASS_PEAKS = (("max_q_b", "max abs q_b", "m"), ("max_tau", "max abs τ", "N.m"), ("max_delta", "max abs δ", "m"))


def _largest(rows, key) -> str:
    x = as_array(rows, key) if rows else np.array([])
    x = x[~np.isnan(x)]
    return f"{x.max():.4g}" if len(x) else "—"


def headline(rows, info) -> str:
    """The summary's first line: the tracking share with its 95 % interval."""
    if info["stop_time"] <= LATE:
        return f"**No run can track: they end before {LATE:g} s** (stop time {info['stop_time']:g} s)."
    return (
        f"**Tracks: {tracking_share(rows)}** (95 % Wilson interval; tracks = runs to {info['stop_time']:g} s "
        f"with every |e_i| < {THRESHOLD} rad for t ≥ {LATE:g} s)."
    )


def outcome_table(rows) -> list[str]:
    """Cases, share (with its interval) and the largest peaks of each class; the statuses behind each."""
    n = len(rows)
    head = " | ".join(f"{h} [{u}]" for _, h, u in CLASS_PEAKS)
    out = [f"| outcome | cases | share [95 % interval] | {head} |", "|---|---|---|" + "---|" * len(CLASS_PEAKS)]
    classes = by_class(rows)
    for name, members in classes.items():
        peaks = " | ".join(_largest(members, key) for key, _, _ in CLASS_PEAKS)
        out.append(f"| {LABELS[name]} | {len(members)} | {_percent(Share(len(members), n))} | {peaks} |")
    details = [
        f"{LABELS[name]}: " + ", ".join(f"{label} {c}" for label, c in _counts(members))
        for name, members in classes.items()
        if members and name not in (TRACKS, "off_track")
    ]
    if details:
        out += ["", "How they ended: " + "; ".join(details) + "."]
    return out


def _counts(rows):
    counts = {}
    for r in rows:
        counts[outcome_label(r)] = counts.get(outcome_label(r), 0) + 1
    return sorted(counts.items(), key=lambda kv: -kv[1])


def _percent(share: Share) -> str:
    lo, hi = share.interval
    return f"{100 * share.value:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]"


def summary_markdown(result: SweepResult, command: str) -> str:
    rows, info = result.rows, result.info
    n = len(rows)
    complete = [r for r in rows if row_class(r) in (TRACKS, "off_track")]
    out = [
        "# Monte Carlo sweep of the closed loop (IFSM)",
        "",
        headline(rows, info),
        "",
        f"`{command}` ({time.strftime('%Y-%m-%d %H:%M')}): {n} cases (index {info['first']} … "
        f"{info['first'] + n - 1}, seed {info['seed']}), {info['stop_time']:g} s at a {info['step'] * 1e3:g} ms "
        f"step; the controller's nominal lengths uniform within ±{info['length_spread'] * 100:g} % and every "
        f"other nominal_* parameter within ±{info['spread'] * 100:g} % of its default "
        f"(plant at the paper's values); disturbance on d0, d1, d2: {info['disturbance']}, amplitude uniform in "
        f"[0, {info['d_max']:g}] N.m per channel; a run's wall-clock limit {info.get('case_timeout')} s.",
        f"Dask: {info['scheduler']}, {info['workers']} worker processes; {info['wall']:.1f} s for the runs "
        f"({info['runs_per_s']:.2f} runs/s; {info['simulated']:.0f} s simulated, as the runs that are discarded "
        f"stop early: {info['simulated'] / info['wall']:.1f} simulated s per s), {info['total_wall']:.1f} s "
        "including the cluster's start.",
        "",
        "## Outcomes",
        "",
        *outcome_table(rows),
        "",
    ]
    if complete:
        out += [
            "## Percentiles over the runs that reached the stop time (tracks and off track)",
            "",
            "| metric | unit | min | 5 % | 50 % | 95 % | max | n |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for key, unit, what in (
            ("tconv", "s", "convergence time max_i t_i (settled runs)"),
            ("late_e", "rad", f"late tracking error max_i max_(t≥{LATE:g} s) |e_i|"),
            ("final_e", "rad", "final tracking error max_i |e_i(T)|"),
            ("max_q_b", "m", "peak base vibration max |q_b|"),
            ("steady_q_b", "m", f"max |q_b|, t ≥ {STEADY:g} s"),
            *((f"steady_{k}", "m", f"max |{k}|, t ≥ {STEADY:g} s") for k in LINK_MODES),
            ("max_tau", "N.m", "peak torque max |τ|"),
            ("steady_tau", "N.m", f"max |τ|, t ≥ {STEADY:g} s"),
        ):
            x = as_array(complete, key)
            x = x[~np.isnan(x)]
            if len(x) == 0:
                out.append(f"| {what} | {unit} | — | — | — | — | — | 0 |")
                continue
            p = np.percentile(x, [0, 5, 50, 95, 100])
            out.append(f"| {what} | {unit} | " + " | ".join(f"{v:.4g}" for v in p) + f" | {len(x)} |")
        out.append("")
    out += causes.markdown(causes.causes(rows), rows)
    return "\n".join(out) + "\n"


def write_outputs(result: SweepResult, out, command="spacerobot-sweep"):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(result.rows, out / "sweep.csv")
    from spacerobot.sweep_plots import plot  # matplotlib only when a figure is drawn

    plot(result, out / "sweep.png")
    text = summary_markdown(result, command)
    (out / "summary.md").write_text(text)
    return text
