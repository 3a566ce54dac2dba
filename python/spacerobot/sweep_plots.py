"""OUT/sweep.png: the metrics' histograms (by outcome class), the outcome classes stacked,
and the tracking share per bin of the quantities the regression ranks first
(spacerobot.causes), with 95 % intervals. matplotlib is imported when a figure is drawn,
not with this module."""

from __future__ import annotations

import numpy as np

from spacerobot import causes
from spacerobot.runner import SweepResult
from spacerobot.scoring import LABELS, LATE, STEADY, THRESHOLD, tracking_share
from spacerobot.sweep_report import as_array, by_class, disturbance_text

#: A colour per outcome class.
COLOURS = {"tracks": "C2", "off_track": "C1", "diverged": "C3", "fmu_error": "C4", "timeout": "C7"}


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


def _classes(rows, key, scale=1.0, only=None):
    """[(label, values, colour)] of column `key` for each class with runs (`only`: those classes)."""
    return [
        (LABELS[name], as_array(members, key) * scale, COLOURS[name])
        for name, members in by_class(rows).items()
        if members and (only is None or name in only)
    ]


def _metric_histograms(axes, rows):
    """Panels (0, 0) ... (1, 0): convergence time, peak base vibration, late error, link vibration."""
    complete = ("tracks", "off_track")
    ran = [r for name, members in by_class(rows).items() if name in complete for r in members]
    tconv = as_array(ran, "tconv")
    _hist(
        axes[0, 0],
        [("ran to the end", tconv, "C0")],
        "convergence time (all |e_i| < 0.0199 rad after it)",
        "t_conv [s]",
        note=f"{int(np.sum(np.isnan(tconv)))} of {len(ran)} runs to the end never settle",
    )
    _hist(
        axes[0, 1],
        _classes(rows, "max_q_b", 1e3),
        "peak base vibration max |q_b| (up to where each run ended)",
        "max |q_b| [mm]",
        logx=True,
    )
    _hist(
        axes[0, 2],
        _classes(rows, "late_e", only=complete),
        f"late tracking error max_i max_(t≥{LATE:g} s) |e_i|",
        "[rad]",
        logx=True,
        vline=THRESHOLD,
        note=f"dotted: the tracking level {THRESHOLD} rad",
    )
    _hist(
        axes[1, 0],
        [(f"|{k}|", as_array(ran, f"steady_{k}") * 1e3, c) for k, c in (("delta11", "C0"), ("delta21", "C1"))],
        f"link vibration max |δ11|, |δ21| for t ≥ {STEADY:g} s (runs to the end)",
        "[mm]",
        logx=True,
    )


def _outcome_bars(ax, rows):
    """Panel (1, 1): one bar stacked by outcome class, each segment labelled with its count."""
    n, bottom = len(rows), 0
    for name, members in by_class(rows).items():
        k = len(members)
        if k:
            ax.bar([0], [100 * k / n], bottom=[bottom], color=COLOURS[name], width=0.5, label=f"{LABELS[name]}: {k}")
            ax.text(0, bottom + 50 * k / n, f"{LABELS[name]} {k}", ha="center", va="center", fontsize=8)
            bottom += 100 * k / n
    ax.set_xlim(-1, 1.6)
    ax.set_xticks([])
    ax.set_ylim(0, 100)
    ax.set_ylabel("share of the cases [%]")
    ax.set_title(f"outcomes of {n} cases; tracks {tracking_share(rows)}", fontsize=9)
    ax.legend(fontsize=7, loc="center right")
    ax.grid(True, axis="y", alpha=0.3)


def _tracking_share(ax, rows):
    """Panel (1, 2): the tracking share, with its 95 % interval, in equally filled bins of the
    3 drawn quantities the logistic regression ranks first (x: the bin's middle percentile)."""
    ranked = causes.causes(rows).ranked()[:3]
    bins = 10 if len(rows) >= 200 else 5
    for j, name in enumerate(ranked):
        shares = causes.decile_shares(rows, name, bins)
        x = 100 * (np.arange(len(shares)) + 0.5) / len(shares) + 1.2 * (j - 1)  # side by side
        y = np.array([s.value for *_, s in shares])
        ci = np.array([s.interval for *_, s in shares])
        label = f"{name} ({shares[0][0]:.4g} … {shares[-1][1]:.4g})"
        ax.errorbar(x, y, yerr=[y - ci[:, 0], ci[:, 1] - y], fmt="o-", color=f"C{j}", capsize=2, label=label)
    if not ranked:
        ax.text(0.5, 0.5, "every run tracks: no failure to explain", transform=ax.transAxes, ha="center", fontsize=9)
    ax.set_xlim(0, 100)
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel("percentile of the drawn quantity (the bin's middle)")
    ax.set_ylabel("share that tracks (95 % interval)")
    ax.set_title(
        f"tracking share per {'decile' if bins == 10 else 'quintile'} of the quantities ranked first", fontsize=9
    )
    if ranked:
        ax.legend(fontsize=7, loc="lower left")
    ax.grid(True, alpha=0.3)


def plot(result: SweepResult, path):
    """sweep.png: the metrics' histograms, the outcome classes and the tracking share per bin of the top causes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = result.rows
    fig, axes = plt.subplots(2, 3, figsize=(14, 7.5))
    _metric_histograms(axes, rows)
    _outcome_bars(axes[1, 1], rows)
    _tracking_share(axes[1, 2], rows)
    info = result.info
    fig.suptitle(
        f"Monte Carlo sweep: {len(rows)} cases, seed {info['seed']}, nominal lengths "
        f"±{info['length_spread'] * 100:g} %, other nominal_* ±{info['spread'] * 100:g} %, "
        f"{disturbance_text(info)}, IFSM, {info['stop_time']:g} s at "
        f"{info['step'] * 1e3:g} ms step",
        fontsize=11,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
