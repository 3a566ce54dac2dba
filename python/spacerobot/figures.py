"""The paper's Figures 3-13 and the extra figures 14-15 as PNGs from the runs of
spacerobot.scenarios. This module imports matplotlib: spacerobot.reproduce imports it
only when it draws."""

from __future__ import annotations

import matplotlib
import numpy as np

from spacerobot.scenarios import (
    COMM_STEPS,
    STEP,
    STOP,
    step_run,
    uncertainty_cases,
)
from spacerobot.scoring import (
    THRESHOLD,
    error_norm,
)

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def save(fig, path):
    """PNG at 90 dpi, quantised to a 256-colour palette (a third of the size, for docs/figures/)."""
    from PIL import Image

    fig.savefig(path, dpi=90)
    plt.close(fig)
    Image.open(path).convert("RGB").quantize(colors=256).save(path, optimize=True)


def _mark_end(ax, r, label, color):
    if not r.outcome.ok:
        ax.axvline(r.outcome.time, color=color, ls=":", lw=1)
        ax.text(
            r.outcome.time,
            0.97,
            f" {label}: {r.outcome.status} at {r.outcome.time:.2f} s ({r.outcome.variable})",
            transform=ax.get_xaxis_transform(),
            va="top",
            ha="left",
            fontsize=7,
            color=color,
            rotation=0,
        )


def _limits(ax, arrays, margin=0.25, minimum=None):
    lo = min(float(np.min(a)) for a in arrays)
    hi = max(float(np.max(a)) for a in arrays)
    span = max(hi - lo, minimum or 1e-12)
    ax.set_ylim(lo - margin * span, hi + margin * span)


def fig_pair(R, key, ylabel, title, path, scale=1.0, desired=None):
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharey=False)
    for ax, (law, nv) in zip(axes, (("IFSM", "IFSM-NV"), ("ISM", "ISM-NV"))):
        a, b = R[law], R[nv]
        if desired:
            ax.plot(a.time, a[desired] * scale, "k--", lw=1, label="desired", zorder=4)
        ax.plot(a.time, a[key] * scale, color="C0", lw=1.2, label=law, zorder=3)
        ax.plot(b.time, b[key] * scale, color="C3", lw=0.8, label=nv, zorder=2)
        arrays = [a[key] * scale] + ([a[desired] * scale] if desired else [])
        _limits(ax, arrays)
        _mark_end(ax, b, nv, "C3")
        ax.set_xlim(0, STOP)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(ylabel)
        ax.set_title(f"({'ab'[law == 'ISM']}) {law} and {nv}", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    save(fig, path)


def fig13(R, path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    for ax, law in zip(axes, ("IFSM", "ISM")):
        for name, style, label in (
            (law, dict(color="C0", lw=1.2), "without d"),
            (f"{law} d=5", dict(color="C3", lw=1), "d = 5 N.m (constant)"),
            (f"{law} d=5sin(t)", dict(color="C2", lw=0.8, alpha=0.7), "d = 5 sin(t) N.m"),
        ):
            r = R[name]
            n = error_norm(r)
            ax.plot(r.time, np.log10(np.maximum(n, 1e-12)), label=label, **style)
        ax.axhline(np.log10(THRESHOLD), color="k", ls=":", lw=0.8)
        ax.set_xlim(0, STOP)
        ax.set_xlabel("time [s]")
        ax.set_title(f"({'ab'[law == 'ISM']}) {law}", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[0].set_ylabel("log10 ‖q − q_d‖ [log rad]")
    fig.suptitle(
        "Fig. 13: error convergence rate log10‖q − q_d‖ with and without the disturbance (dotted: 0.0199 rad)",
        fontsize=11,
    )
    fig.tight_layout()
    save(fig, path)


def fig_step(R, path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    for ax, law in zip(axes, ("IFSM", "ISM")):
        for i, h in enumerate(sorted((STEP, *COMM_STEPS))):
            r = R[step_run(law, h)]
            n = error_norm(r)
            ax.plot(
                r.time,
                np.log10(np.maximum(n, 1e-12)),
                color=f"C{i}",
                lw=1,
                label=f"h = {h * 1e3:g} ms"
                + ("" if r.outcome.ok else f" ({r.outcome.status} at {r.outcome.time:.2f} s)"),
            )
        ax.set_xlim(0, STOP)
        ax.set_ylim(-3, 1.5)
        ax.set_xlabel("time [s]")
        ax.set_title(law, fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[0].set_ylabel("log10 ‖q − q_d‖ [log rad]")
    fig.suptitle(
        "Communication step: the controller's torque held over h (zero-order hold; the law allows for the hold)",
        fontsize=11,
    )
    fig.tight_layout()
    save(fig, path)


def fig_uncertainty(R, path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for j, label in enumerate(["exact"] + list(uncertainty_cases())):
        r = R["IFSM" if label == "exact" else f"IFSM {label}"]
        n = error_norm(r)
        style = dict(color="k", lw=1.5) if label == "exact" else dict(color=f"C{j % 10}", lw=0.8)
        axes[0].plot(r.time, np.log10(np.maximum(n, 1e-12)), label=label, **style)
        axes[1].plot(r.time, r["q_b"] * 1e3, **style)
    axes[0].set_ylabel("log10 ‖q − q_d‖ [log rad]")
    axes[1].set_ylabel("q_b [mm]")
    axes[1].set_ylim(-30, 30)  # the diverging runs leave the axes
    for label in uncertainty_cases():
        r = R[f"IFSM {label}"]
        if not r.outcome.ok:
            axes[1].axvline(r.outcome.time, color="C3", ls=":", lw=0.8)
    for ax in axes:
        ax.set_xlim(0, STOP)
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=7, ncol=2)
    fig.suptitle(
        "IFSM with the controller's nominal m0 and EI1 = EI2 off by ±20 % (plant at the paper's values)", fontsize=11
    )
    fig.tight_layout()
    save(fig, path)


def figures(R, out):
    specs = [
        ("fig03.png", "q0", "q0 [rad]", "Fig. 3: base attitude tracking", 1.0, "qd0"),
        ("fig04.png", "q1", "q1 [rad]", "Fig. 4: joint 1 tracking", 1.0, "qd1"),
        ("fig05.png", "q2", "q2 [rad]", "Fig. 5: joint 2 tracking", 1.0, "qd2"),
        ("fig06.png", "q_b", "q_b [m]", "Fig. 6: base elastic vibration q_b", 1.0, None),
        ("fig07.png", "sigma1", "σ1 = qm1 − q1 [rad]", "Fig. 7: joint 1 deflection", 1.0, None),
        ("fig08.png", "sigma2", "σ2 = qm2 − q2 [rad]", "Fig. 8: joint 2 deflection", 1.0, None),
        ("fig09.png", "delta11", "δ11 [mm]", "Fig. 9: link B1, first modal coordinate", 1e3, None),
        ("fig10.png", "delta12", "δ12 [mm]", "Fig. 10: link B1, second modal coordinate", 1e3, None),
        ("fig11.png", "delta21", "δ21 [mm]", "Fig. 11: link B2, first modal coordinate", 1e3, None),
        ("fig12.png", "delta22", "δ22 [mm]", "Fig. 12: link B2, second modal coordinate", 1e3, None),
    ]
    paths = []
    for name, key, ylabel, title, scale, desired in specs:
        fig_pair(R, key, ylabel, title, out / name, scale, desired)
        paths.append(out / name)
    for name, f in (
        ("fig13.png", fig13),
        ("fig14_comm_step.png", fig_step),
        ("fig15_uncertainty.png", fig_uncertainty),
    ):
        f(R, out / name)
        paths.append(out / name)
    return paths
