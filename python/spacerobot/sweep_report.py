"""A sweep's tables: OUT/sweep.csv (one row per case, floats written exactly) and the
summary markdown (outcome counts, percentiles, which draws go with failure)."""

from __future__ import annotations

import csv
import math
import time
from pathlib import Path

import numpy as np

from spacerobot.runner import INFO_COLUMNS, METRIC_COLUMNS, OUTCOME_COLUMNS, SweepResult
from spacerobot.sampling import D_INPUTS
from spacerobot.scoring import (
    LATE,
    LINK_MODES,
    STEADY,
    THRESHOLD,
    tracks,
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
    text = {"seed", "index", "d_shape", "status", "fmu", "variable", "message", "worker", "instance_run"}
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


def outcome_label(row):
    return row["status"] + (f" ({row['variable']})" if row["variable"] else "")


def as_array(rows, key):
    """The column `key` of `rows` as a float array."""
    return np.array([r[key] for r in rows], dtype=float)


def summary_markdown(result: SweepResult, command: str) -> str:
    rows, info = result.rows, result.info
    n = len(rows)
    ok = [r for r in rows if r["status"] == "ok"]
    counts = {}
    for r in rows:
        counts[outcome_label(r)] = counts.get(outcome_label(r), 0) + 1
    tconv = as_array(ok, "tconv")
    late = as_array(ok, "late_e")
    out = [
        "# Monte Carlo sweep of the closed loop (IFSM)",
        "",
        f"`{command}` ({time.strftime('%Y-%m-%d %H:%M')}): {n} cases (index {info['first']} … "
        f"{info['first'] + n - 1}, seed {info['seed']}), {info['stop_time']:g} s at a {info['step'] * 1e3:g} ms "
        f"step; the controller's nominal lengths uniform within ±{info['length_spread'] * 100:g} % and every "
        f"other nominal_* parameter within ±{info['spread'] * 100:g} % of its default "
        f"(plant at the paper's values); disturbance on d0, d1, d2: {info['disturbance']}, amplitude uniform in "
        f"[0, {info['d_max']:g}] N.m per channel.",
        f"Dask: {info['scheduler']}, {info['workers']} worker processes; {info['wall']:.1f} s for the runs "
        f"({info['runs_per_s']:.2f} runs/s; {info['simulated']:.0f} s simulated, as the runs that are discarded "
        f"stop early: {info['simulated'] / info['wall']:.1f} simulated s per s), {info['total_wall']:.1f} s "
        "including the cluster's start.",
        "",
        "## Outcomes",
        "",
        "| outcome | cases | share |",
        "|---|---|---|",
    ]
    for label, c in sorted(counts.items(), key=lambda kv: -kv[1]):
        out.append(f"| {label} | {c} | {100 * c / n:.1f} % |")
    settled = int(np.sum(~np.isnan(tconv)))
    n_track = sum(tracks([x]) for x in late)
    track = (
        f"{n_track} track (max |e_i| < {THRESHOLD} rad for t ≥ {LATE:g} s)"
        if info["stop_time"] > LATE
        else f"none has a late error (the runs end before {LATE:g} s)"
    )
    out += [
        "",
        f"Of the {len(ok)} runs that reached the stop time, {settled} settle (all |e_i| below "
        f"{THRESHOLD} rad up to the end) and {track}.",
        "",
    ]
    if ok:
        out += [
            "## Percentiles over the runs that reached the stop time",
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
            x = as_array(ok, key)
            x = x[~np.isnan(x)]
            if len(x) == 0:
                out.append(f"| {what} | {unit} | — | — | — | — | — | 0 |")
                continue
            p = np.percentile(x, [0, 5, 50, 95, 100])
            out.append(f"| {what} | {unit} | " + " | ".join(f"{v:.4g}" for v in p) + f" | {len(x)} |")
    sens = sensitivity(rows)
    if sens:
        out += [
            "",
            "## Which drawn quantity goes with failure (Pearson correlation over all cases)",
            "",
            "| quantity | corr. with outcome ≠ ok | corr. with late error (ok runs) |",
            "|---|---|---|",
        ]
        for name, cf, cl in sens[:8]:
            out.append(f"| {name} | " + " | ".join("—" if math.isnan(c) else f"{c:+.2f}" for c in (cf, cl)) + " |")
    return "\n".join(out) + "\n"


def _corr(x, y):
    k = ~(np.isnan(x) | np.isnan(y))
    if k.sum() < 3 or np.std(x[k]) == 0 or np.std(y[k]) == 0:
        return float("nan")
    return float(np.corrcoef(x[k], y[k])[0, 1])


def sensitivity(rows):
    """[(drawn quantity, corr. with failure, corr. with late_e over ok runs)], most related to failure first."""
    names = [k for k in rows[0] if k.startswith("nominal_")] + [f"{n}_amp" for n in D_INPUTS]
    fail = np.array([r["status"] != "ok" for r in rows], dtype=float)
    ok = [r for r in rows if r["status"] == "ok"]
    res = []
    for name in names:
        cf = _corr(as_array(rows, name), fail)
        cl = _corr(as_array(ok, name), np.log10(as_array(ok, "late_e"))) if len(ok) >= 3 else float("nan")
        res.append((name, cf, cl))
    res.sort(key=lambda x: -(abs(x[1]) if not math.isnan(x[1]) else abs(x[2]) if not math.isnan(x[2]) else -1))
    return res


def write_outputs(result: SweepResult, out, command="spacerobot-sweep"):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(result.rows, out / "sweep.csv")
    from spacerobot.sweep_plots import plot  # matplotlib only when a figure is drawn

    plot(result, out / "sweep.png")
    text = summary_markdown(result, command)
    (out / "summary.md").write_text(text)
    return text
