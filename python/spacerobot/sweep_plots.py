"""OUT/sweep.png: the metrics' histograms, the outcomes and the failure share vs the
most related draws. matplotlib is imported when a figure is drawn, not with this module."""

from __future__ import annotations

import numpy as np

from spacerobot.runner import SweepResult
from spacerobot.sampling import nominal_parameters
from spacerobot.scoring import (
    LATE,
    STEADY,
    THRESHOLD,
)
from spacerobot.sweep_report import as_array, outcome_label, sensitivity


def _bins(x, logx):
    """30 bins over the finite (and, on a log axis, positive) values of x; 10 if there are none."""
    x = x[~np.isnan(x)]
    if logx:
        x = x[x > 0]
    if len(x) == 0:
        return 10
    lo, hi = float(x.min()), float(x.max())
    if logx:
        return np.logspace(np.log10(lo), np.log10(hi) + 1e-9, 30)
    return np.linspace(lo, hi + 1e-9 * max(1.0, abs(hi)), 30)


def _log_axis(ax):
    """A log x axis with ticks at 1, 2, 5 per decade, labelled as plain numbers."""
    import matplotlib.ticker

    ax.set_xscale("log")
    ax.xaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())


def _hist(ax, series, title, xlabel, logx=False, vline=None, note=""):
    """series: [(label, values, colour)], stacked."""
    series = [(lab, x[~np.isnan(x)], c) for lab, x, c in series]
    series = [(lab, x[x > 0] if logx else x, c) for lab, x, c in series]
    series = [(lab, x, c) for lab, x, c in series if len(x)]
    if series:
        bins = _bins(np.concatenate([x for _, x, _ in series]), logx)
        ax.hist(
            [x for _, x, _ in series],
            bins=bins,
            stacked=True,
            color=[c for *_, c in series],
            label=[lab for lab, *_ in series],
            alpha=0.85,
        )
        if len(series) > 1:
            ax.legend(fontsize=7, loc="upper left")
    if logx:
        _log_axis(ax)
    if vline is not None:
        ax.axvline(vline, color="k", ls=":", lw=1)
    ax.set_title(title, fontsize=10)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("cases")
    if note:
        ax.text(0.98, 0.95, note, transform=ax.transAxes, ha="right", va="top", fontsize=8)
    ax.grid(True, alpha=0.3)


def _metric_histograms(axes, rows):
    """Panels (0, 0) ... (1, 0): convergence time, peak base vibration, late error, link vibration."""
    ok = [r for r in rows if r["status"] == "ok"]
    failed = [r for r in rows if r["status"] != "ok"]
    tconv = as_array(ok, "tconv")
    _hist(
        axes[0, 0],
        [("ok", tconv, "C0")],
        "convergence time (all |e_i| < 0.0199 rad after it)",
        "t_conv [s]",
        note=f"{int(np.sum(np.isnan(tconv)))} of {len(ok)} ok runs never settle",
    )
    _hist(
        axes[0, 1],
        [
            ("ok", as_array(ok, "max_q_b") * 1e3, "C0"),
            ("not ok (up to its end)", as_array(failed, "max_q_b") * 1e3, "C3"),
        ],
        "peak base vibration max |q_b|",
        "max |q_b| [mm]",
        logx=True,
    )
    _hist(
        axes[0, 2],
        [("ok", as_array(ok, "late_e"), "C0")],
        f"late tracking error max_i max_(t≥{LATE:g} s) |e_i|",
        "[rad]",
        logx=True,
        vline=THRESHOLD,
        note="dotted: 0.0199 rad",
    )
    _hist(
        axes[1, 0],
        [(f"|{k}|", as_array(ok, f"steady_{k}") * 1e3, c) for k, c in (("delta11", "C0"), ("delta21", "C1"))],
        f"link vibration max |δ11|, |δ21| for t ≥ {STEADY:g} s (ok runs)",
        "[mm]",
        logx=True,
    )


def _outcome_bars(ax, rows):
    """Panel (1, 1): the number of cases per outcome, most frequent first."""
    counts = {}
    for r in rows:
        counts[outcome_label(r)] = counts.get(outcome_label(r), 0) + 1
    labels = sorted(counts, key=lambda k: -counts[k])
    ax.bar(range(len(labels)), [counts[k] for k in labels], color=["C2" if k == "ok" else "C3" for k in labels])
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, rotation=20, ha="right", fontsize=8)
    ax.set_title(f"outcomes of {len(rows)} cases", fontsize=10)
    ax.set_ylabel("cases")
    ax.grid(True, axis="y", alpha=0.3)


def _failure_share(ax, rows, controller):
    """Panel (1, 2): share of runs that do not reach the stop time, in 5 bins of the 3 drawn
    quantities most related to it."""
    defaults = nominal_parameters(controller)
    fail = np.array([r["status"] != "ok" for r in rows], dtype=float)
    for j, (name, cf, _) in enumerate(sensitivity(rows)[:3]):
        x = as_array(rows, name) / defaults.get(name, 1.0)
        edges = np.linspace(x.min(), x.max() + 1e-12, 6)
        which = np.clip(np.digitize(x, edges) - 1, 0, 4)
        share = [fail[which == b].mean() if np.any(which == b) else np.nan for b in range(5)]
        centres = (edges[:-1] + edges[1:]) / 2
        ax.plot(centres, share, "o-", color=f"C{j}", label=f"{name}, r = {cf:+.2f}")
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel("drawn value / default (amplitudes: N.m)")
    ax.set_ylabel("share not ok")
    ax.set_title("failure share vs the 3 most related draws", fontsize=10)
    ax.legend(fontsize=7, loc="best")
    ax.grid(True, alpha=0.3)


def plot(result: SweepResult, path):
    """sweep.png: the metrics' histograms, the outcomes and the failure share vs the most related draws."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = result.rows
    fig, axes = plt.subplots(2, 3, figsize=(14, 7.5))
    _metric_histograms(axes, rows)
    _outcome_bars(axes[1, 1], rows)
    _failure_share(axes[1, 2], rows, result.info["controller"])
    info = result.info
    fig.suptitle(
        f"Monte Carlo sweep: {len(rows)} cases, seed {info['seed']}, nominal lengths "
        f"±{info['length_spread'] * 100:g} %, other nominal_* ±{info['spread'] * 100:g} %, "
        f"d ({info['disturbance']}) ∈ [0, {info['d_max']:g}] N.m, IFSM, {info['stop_time']:g} s at "
        f"{info['step'] * 1e3:g} ms",
        fontsize=11,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
