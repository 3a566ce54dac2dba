"""`make demo`: the paper's Sec. 5 closed-loop scenarios on dist/*.fmu, through FMPy.

dist/FlexibleSpaceRobot.fmu and dist/IfsmController.fmu wired by name (spacerobot.cosim),
10 s at a 1 ms communication step: IFSM, IFSM-NV, ISM, ISM-NV; IFSM and ISM with the
disturbance d = diag(5, 5, 5) (read as a constant 5 N.m on d0, d1, d2; 5 sin(t) as a
check); the communication step (1, 2, 5, 10 ms), model uncertainty (controller
nominal m0, EI1 = EI2 off by +-20 %) and ISM's boundary layer (0, 0.05 besides the default
0.02 rad/s). Every law at the FMU's defaults (ISM: the paper's lambda = 1, epsilon = 2).
Writes out/fig03.png ... out/fig13.png (the paper's
Figures 3-13), out/fig14_comm_step.png, out/fig15_uncertainty.png, out/claims.md (the
claims table) and out/metrics.json; prints the table and the run times.
"""

import argparse
import json
import shutil
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from spacerobot import FMU_HELP, controller_fmu, fmu_argument, plant_fmu  # noqa: E402
from spacerobot.cosim import Master  # noqa: E402
from spacerobot.scoring import (  # noqa: E402
    ISM_LATE,
    JOINT_DEFLECTIONS,
    LATE,
    LINK_MODES,
    STEADY,
    THRESHOLD,
    TORQUES,
    convergence_times,
    error_norm,
    late_errors,
    oscillation,
    peak,
    peak_of,
    system_convergence_time,
    tracks,
)

STOP, STEP = 10.0, 1e-3
MODES = {"IFSM": 1, "IFSM-NV": 2, "ISM": 3, "ISM-NV": 4}
#: The paper's law as first reproduced: its printed fixed-time gains (Sec. 5), the full
#: compensation of c1 (kappa = 1, Eq. (18)), no re-anchoring, and the first choices for what
#: it leaves open (K1 = K2 = 4 I, Q_s = diag(1e4, 1, 1, 1)); the controller's defaults are
#: the tuned ones (docs/CONTROLLER.md). The rest is the same.
PAPER_LAW = {
    "gamma1": 40.0,
    "beta1": 3.0,
    "gamma2": 3.0,
    "beta2": 5.0,
    **{f"k{k}_{i}": 4.0 for k in (1, 2) for i in range(3)},
    "qs_delta": 1e4,
    "qs_e_dot": 1.0,
    "elastic_compensation": 1.0,
    "reanchor": 0.0,
}
D_AMPLITUDE = 5.0  # N.m
BOUNDARY_LAYERS = (0.0, 0.05)  # rad/s: ISM's boundary layer besides the default 0.02 (0: the paper's pure sgn)


def d_constant(t):
    return (D_AMPLITUDE, D_AMPLITUDE, D_AMPLITUDE)


def d_sine(t):
    v = D_AMPLITUDE * np.sin(t)
    return (v, v, v)


PLANT_REC = ["q0", "q1", "q2", "q_b", "sigma1", "sigma2", "delta11", "delta12", "delta21", "delta22"]
CTRL_REC = ["qd0", "qd1", "qd2", "e0", "e1", "e2", "qh0", "qh1", "qh2", "tau0", "tau_m1", "tau_m2"]
RECORD = PLANT_REC + CTRL_REC


# ---------------------------------------------------------------------------- runs


def scenarios():
    """name -> run() keyword arguments (controller start values, disturbance, step).

    Every law at the FMU's defaults (ISM: the paper's lambda = 1, epsilon = 2, Sec. 5, with
    the FMU's boundary layer of 0.02 rad/s).
    """
    laws = {name: {"mode": mode} for name, mode in MODES.items()}
    s = {name: dict(controller=c) for name, c in laws.items()}
    for name in ("IFSM", "ISM"):
        s[f"{name} d=5"] = dict(controller=laws[name], disturbance=d_constant)
    for name in ("IFSM", "ISM"):
        s[f"{name} d=5sin(t)"] = dict(controller=laws[name], disturbance=d_sine)
    for name in ("IFSM", "ISM"):
        for h in (2e-3, 5e-3, 10e-3):
            s[f"{name} h={h * 1e3:g}ms"] = dict(controller=laws[name], step=h)
    for label, nominal in uncertainty_cases().items():
        s[f"IFSM {label}"] = dict(controller={"mode": 1, **nominal})
    for phi in BOUNDARY_LAYERS:  # the FMU's default is 0.02 rad/s
        s[f"ISM phi={phi:g}"] = dict(controller={"mode": 3, "boundary_layer": phi})
    # The paper's law (PAPER_LAW), for comparison with the defaults.
    for name in ("IFSM", "ISM"):
        s[f"{name} paper's law"] = dict(controller={"mode": MODES[name], **PAPER_LAW})
    for label in ("EI2x1.2", "m0x1.2 EIx1.2"):
        s[f"IFSM paper's law {label}"] = dict(controller={"mode": 1, **PAPER_LAW, **uncertainty_cases()[label]})
    return s


def uncertainty_cases():
    """Controller nominal m0 and EI1 = EI2 scaled by 0.8 / 1.2 (EI also by 1.1, 1.15; EI1, EI2 alone by 1.2)."""
    m0, ei = 40.0, 100.0
    cases = {}
    for fm in (0.8, 1.0, 1.2):
        for fe in (0.8, 1.0, 1.2):
            if fm == fe == 1.0:
                continue
            cases[f"m0x{fm:g} EIx{fe:g}"] = {"nominal_m0": m0 * fm, "nominal_EI1": ei * fe, "nominal_EI2": ei * fe}
    for fe in (1.1, 1.15):
        cases[f"EIx{fe:g}"] = {"nominal_EI1": ei * fe, "nominal_EI2": ei * fe}
    cases["EI1x1.2"] = {"nominal_EI1": ei * 1.2}
    cases["EI2x1.2"] = {"nominal_EI2": ei * 1.2}
    return cases


def run_all(master):
    results = {}
    for name, kw in scenarios().items():
        r = master.run(
            stop_time=STOP,
            step=kw.get("step", STEP),
            start_values={"controller": kw["controller"]},
            record=RECORD,
            disturbance=kw.get("disturbance"),
        )
        results[name] = r
        print(f"  {name:24s} {r.summary()}")
    return results


def t_fixed(master, **gains):
    r = master.run(stop_time=STEP, step=STEP, start_values={"controller": gains}, record=["T_fixed"])
    assert r.outcome.ok, r.outcome
    return float(r["T_fixed"][0])


# ---------------------------------------------------------------------------- metrics


def metrics(r):
    """The scores of one run (spacerobot.scoring's definitions) and the run's outcome;
    None where a score needs the whole run and the run ended early."""
    t = r.time
    m = {
        "status": r.outcome.status,
        "end": float(t[-1]),
        "wall": r.wall_time,
        "fmu": dict(r.fmu_time),
        "diverged_at": r.outcome.time if not r.outcome.ok else None,
        "variable": r.outcome.variable,
        "message": r.outcome.message,
    }
    complete = r.outcome.ok
    tconv, late, late6 = (
        (convergence_times(r), late_errors(r), late_errors(r, ISM_LATE)) if complete else ([None] * 3,) * 3
    )
    for i in range(3):
        m[f"tconv{i}"], m[f"late_e{i}"], m[f"late6_e{i}"] = tconv[i], late[i], late6[i]
    m["tconv_sys"] = system_convergence_time(tconv)
    for n in ["q_b", *JOINT_DEFLECTIONS, *LINK_MODES]:
        m[f"max_{n}"] = peak(t, r[n])
        m[f"steady_{n}"] = peak(t, r[n], STEADY) if complete else None
    for i in range(3):  # e = e_r + e_h: e_r = q - q_h (the sliding law), e_h = q_h - q_d (the hybrid trajectory)
        e_r, e_h = r[f"q{i}"] - r[f"qh{i}"], r[f"qh{i}"] - r[f"qd{i}"]
        m[f"max_er{i}"] = peak(t, e_r)
        m[f"late_er{i}"] = peak(t, e_r, LATE) if complete else None
        m[f"late_eh{i}"] = peak(t, e_h, LATE) if complete else None
    m["max_tau"] = peak_of(r, TORQUES)
    m["tau_initial"] = [float(r[n][0]) for n in TORQUES]
    if complete:
        m["osc_tau_m1"] = oscillation(t, r["tau_m1"])
        m["p2p_tau_m1"] = [float(np.ptp(r["tau_m1"][(t >= k) & (t < k + 1)])) for k in range(int(STOP))]
        late = np.log10(error_norm(r)[t >= LATE])
        m["log_e_late"] = [float(late.min()), float(late.max())]
        m["log_e_late_mean"] = float(late.mean())
    return m


# ---------------------------------------------------------------------------- claims


def fmt(x, unit="", scale=1.0, digits=3):
    if x is None:
        return "—"
    return f"{x * scale:.{digits}g}{unit}"


def verdict_le(measured, claimed):
    if measured is None:
        return "no"
    if measured <= claimed:
        return "yes"
    return "close (≤ 10 % over)" if measured <= 1.1 * claimed else "no"


COORDINATES = ["base q0", "joint q1", "joint q2"]


def claims(M, tfix):
    """Rows: (claim, paper, measured, criterion, verdict, remark)."""
    return [
        *convergence_rows(M),
        sooner_row(M),
        *system_convergence_rows(M),
        *tracking_rows(M),
        *bound_rows(M),
        *divergence_rows(M),
        *disturbance_rows(M),
        uncertainty_row(M),
        t_fixed_row(tfix),
    ]


def convergence_rows(M):
    """Per law and coordinate: the error settles below 0.0199 rad at the paper's time (± 0.5 s)."""
    rows = []
    paper_conv = {"IFSM": (3.2, 3.0, 2.2), "ISM": (4.0, 3.3, 2.5)}
    for law, times in paper_conv.items():
        for i, (label, tp) in enumerate(zip(COORDINATES, times)):
            tm = M[law][f"tconv{i}"]
            ok = tm is not None and abs(tm - tp) <= 0.5
            measured = (
                fmt(tm, " s")
                if tm is not None
                else f"never settles (max on [5.6, 10] s: {M[law][f'late_e{i}']:.4f} rad)"
            )
            remark = "" if ok else ("sooner than the paper" if tm is not None and tm < tp else "")
            rows.append(
                (
                    f"{law}: error of {label} settles below 0.0199 rad at",
                    f"{tp:g} s",
                    measured,
                    "abs(t − t_paper) ≤ 0.5 s",
                    "yes" if ok else "no",
                    remark,
                )
            )
    return rows


def sooner_row(M):
    """IFSM converges sooner than ISM in each coordinate."""
    t_i = [M["IFSM"][f"tconv{i}"] for i in range(3)]
    t_s = [M["ISM"][f"tconv{i}"] for i in range(3)]
    sooner = [a is not None and (b is None or a <= b - 0.1) for a, b in zip(t_i, t_s)]
    same = [i for i, (a, b) in enumerate(zip(t_i, t_s)) if a is not None and b is not None and abs(a - b) < 0.1]
    return (
        "IFSM converges sooner than ISM (each coordinate)",
        "3.2/3.0/2.2 vs 4/3.3/2.5 s",
        " / ".join(f"{fmt(a, '', 1, 4)} vs {fmt(b, '', 1, 4)}" for a, b in zip(t_i, t_s)) + " s",
        "IFSM sooner by ≥ 0.1 s for all three",
        "yes" if all(sooner) else "no",
        (
            f"{', '.join(COORDINATES[i] for i in same)}: the same time under both laws (within 0.1 s), set by the "
            "hybrid-trajectory generator that both share (K1, K2); e_r = q − q_h starts at 0"
        )
        if same
        else "",
    )


def system_convergence_rows(M):
    """The system convergence time (the latest coordinate's) within the law's bound."""
    rows = []
    for law, bound in (("IFSM", LATE), ("ISM", ISM_LATE)):
        tm = M[law]["tconv_sys"]
        rows.append(
            (
                f"{law}: system convergence time",
                f"< {bound:g} s",
                fmt(tm, " s") if tm is not None else "never (q2)",
                f"max_i t_i ≤ {bound:g} s",
                "yes" if tm is not None and tm <= bound else "no",
                "",
            )
        )
    return rows


def tracking_rows(M):
    """Every abs(e_i) below 0.0199 rad after the law's system convergence bound."""
    rows = []
    for law, late in (("IFSM", LATE), ("ISM", ISM_LATE)):
        # "tracks" after the law's own system convergence bound: 5.6 s (IFSM), "< 6 s" (ISM)
        le = [M[law][f"late_e{i}"] if late == LATE else M[law][f"late6_e{i}"] for i in range(3)]
        ok = tracks(le)
        remark = (
            "" if late == LATE else "over 5.6–10 s: " + " / ".join(fmt(M[law][f"late_e{i}"]) for i in range(3)) + " rad"
        )
        rows.append(
            (
                f"{law}: tracks, abs(e_i) < 0.0199 rad for t ≥ {late:g} s",
                "yes (Figs. 3–5)",
                " / ".join(fmt(x) for x in le) + " rad",
                f"max over {late:g}–10 s < 0.0199 rad",
                "yes" if ok else "no",
                remark,
            )
        )
    return rows


#: (label, metric, IFSM's bound, ISM's bound, unit, scale to the unit) of Figs. 6-12.
BOUNDS = [
    ("base vibration abs(q_b)", "q_b", 0.015, 0.015, "m", 1.0),
    ("joint 1 deflection abs(σ1)", "sigma1", 0.2, 0.2, "rad", 1.0),
    ("joint 2 deflection abs(σ2)", "sigma2", 0.05, 0.05, "rad", 1.0),
    ("link B1 mode 1 abs(δ11)", "delta11", 2e-3, 5e-3, "mm", 1e3),
    ("link B1 mode 2 abs(δ12)", "delta12", 0.05e-3, 0.4e-3, "mm", 1e3),
    ("link B2 mode 1 abs(δ21)", "delta21", 1e-3, 2e-3, "mm", 1e3),
    ("link B2 mode 2 abs(δ22)", "delta22", 0.02e-3, 0.2e-3, "mm", 1e3),
]


def bound_rows(M):
    """The vibrations and deflections of Figs. 6-12 within the paper's bounds (whole run and steady state)."""
    rows = []
    for label, key, b_ifsm, b_ism, unit, scale in BOUNDS:
        for law, b in (("IFSM", b_ifsm), ("ISM", b_ism)):
            x, y = M[law][f"max_{key}"], M[law][f"steady_{key}"]
            v_all, v_steady = verdict_le(x, b), verdict_le(y, b)
            verdict = v_all if v_all in ("yes", v_steady) else f"{v_all}; t ≥ {STEADY:g} s: {v_steady}"
            remark = (
                f"{x / b:.2f}× the bound, in the initial transient"
                if x > b and v_steady == "yes"
                else (f"{x / b:.2f}× the bound" if x > b else "")
            )
            rows.append(
                (
                    f"{law}: {label} ≤",
                    f"{b * scale:g} {unit}",
                    f"{fmt(x, '', scale)} (t ≥ {STEADY:g} s: {fmt(y, '', scale)}) {unit}",
                    f"max over 0–10 s (and over {STEADY:g}–10 s) ≤ claimed",
                    verdict,
                    remark,
                )
            )
    return rows


def divergence_rows(M):
    """The laws without the hybrid trajectory (-NV) diverge at about the paper's time (± 1 s)."""
    rows = []
    for law, tp in (("IFSM-NV", 7.0), ("ISM-NV", 2.5)):
        m = M[law]
        td = m["diverged_at"]
        what = f"{m['status']} at {td:.3f} s ({m['variable']})" if td is not None else "did not diverge"
        rows.append(
            (
                f"{law} diverges at about",
                f"{tp:g} s",
                what,
                "diverges, abs(t − t_paper) ≤ 1 s",
                divergence_verdict(td, tp),
                "the initial torques are ~1e4 N.m: q_h = q_d, so the full 0.5 rad error enters the sliding law"
                if law == "IFSM-NV"
                else "",
            )
        )
    return rows


def divergence_verdict(td, tp):
    """Whether a run that diverged at td (None: did not) diverged within 1 s of the paper's tp."""
    if td is None:
        return "no"
    if abs(td - tp) <= 1.0:
        return "yes"
    return "no: diverges sooner" if td < tp else "no: diverges later"


def log_error_shift(M, law, d="d=5"):
    """Change of the upper end of log10||e|| on [5.6, 10] s caused by the disturbance."""
    b = M[f"{law} {d}"]
    return b["log_e_late"][1] - M[law]["log_e_late"][1] if b.get("log_e_late") else np.inf


def log_error_window(m):
    """[min, max] of log10||e|| on [5.6, 10] s, or the outcome of a run that did not get there."""
    return f"[{m['log_e_late'][0]:.2f}, {m['log_e_late'][1]:.2f}]" if m.get("log_e_late") else m["status"]


def disturbance_rows(M):
    """Fig. 13: the error window with and without the disturbance (and the d = 5 sin(t) check)."""
    rows = []
    s_ifsm, s_ism = log_error_shift(M, "IFSM"), log_error_shift(M, "ISM")
    for law, paper, ok, criterion in (
        ("IFSM", "[−2.5, −1.6] / [−2.5, −1.6]", s_ifsm < 0.3, "upper end moves by < 0.3 (nearly unchanged)"),
        ("ISM", "[−1.7, −1.6] / [−2, −1.5]", s_ism > s_ifsm, "upper end moves by more than IFSM's (degraded)"),
    ):
        remark = f"shift {log_error_shift(M, law):+.2f}"
        rows.append(
            (
                f"Fig. 13: {law} log10‖q − q_d‖ on [5.6, 10] s without / with d = 5 N.m",
                paper,
                f"{log_error_window(M[law])} / {log_error_window(M[law + ' d=5'])}",
                criterion,
                "yes" if ok else "no",
                remark,
            )
        )
    for law in ("IFSM", "ISM"):
        rows.append(
            (
                f"(check) {law} with d = 5 sin(t) N.m instead",
                "—",
                f"{log_error_window(M[law + ' d=5sin(t)'])}, shift {log_error_shift(M, law, 'd=5sin(t)'):+.2f}",
                "as above",
                "—",
                "",
            )
        )
    return rows


def tracked(m):
    """The run reached the stop time with every abs(e_i) < 0.0199 rad after 5.6 s."""
    return m["status"] == "ok" and tracks(m[f"late_e{i}"] for i in range(3))


def uncertainty_row(M):
    """IFSM tracks under every case of model uncertainty."""
    law, paper = M["IFSM"], M["IFSM paper's law"]
    tracking = [tracked(M["IFSM " + k]) for k in uncertainty_cases()]
    return (
        "IFSM is robust to model uncertainty (the uncertainty table below)",
        "yes (Sec. 5)",
        f"{sum(tracking)} of {len(tracking)} cases track",
        "every case tracks",
        "yes" if all(tracking) else "no",
        "with the paper's law (κ = 1) EI2 ×1.2 "
        + ("tracks" if tracked(M["IFSM paper's law EI2x1.2"]) else "does not track")
        + f"; the paper's law gives max abs(q_b) = {paper['max_q_b']:.4g} m against {law['max_q_b']:.4g} m at the "
        "defaults; 1000 drawn models: docs/RESULTS.md",
    )


def t_fixed_row(tfix):
    """T_fixed of Eq. (35) at the paper's printed gains."""
    return (
        "T_fixed, Eq. (35), at the printed gains",
        "3.8958 s",
        f"{tfix['paper']:.4f} s",
        "abs(Δ) ≤ 5e-5 s",
        "yes" if abs(tfix["paper"] - 3.8958) <= 5e-5 else "no",
        f"the formula gives {tfix['beta2=3']:.4f} s with β2 = 3 (a misprint of β2 or of T); "
        f"{tfix['defaults']:.4f} s at the tuned defaults",
    )


def claims_markdown(rows, M, tfix, timing, command):
    """out/claims.md: the claims table, then the tables behind it and the run times."""
    return "\n".join(
        [
            *md_header(command),
            *md_claims_table(rows),
            *md_torques(M),
            *md_error_split(M),
            *md_oscillation(M),
            *md_boundary_layer(M),
            *md_comm_step(M),
            *md_uncertainty(M),
            *md_run_times(timing),
        ]
    )


def outcome(m):
    """The run's status, with the time and variable where it ended early."""
    return m["status"] + (f" at {m['diverged_at']:.3f} s ({m['variable']})" if m["diverged_at"] is not None else "")


def md_header(command):
    return [
        "# Claims of Fu, Ai & Chen (2021), Sec. 5, measured on dist/*.fmu",
        "",
        f"Generated by `{command}` ({time.strftime('%Y-%m-%d %H:%M')}): both FMUs through FMPy "
        f"(spacerobot.cosim), {STOP:g} s at a {STEP * 1e3:g} ms communication step, controller at its default gains "
        "(ISM: the paper's λ = 1, ε = 2, with a boundary layer φ = 0.02 rad/s).",
        "Convergence time of a coordinate: the first time after which abs(e_i) = abs(q_i − q_d,i) stays below "
        "0.0199 rad up to 10 s. Maxima are over the whole run (0–10 s) and, in brackets, over "
        f"{STEADY:g}–10 s (after the initial transient). Disturbance: constant 5 N.m on d0, d1, d2.",
        "",
    ]


def md_claims_table(rows):
    out = [
        "| # | claim | paper | measured | criterion | reproduced | remark |",
        "|---|---|---|---|---|---|---|",
    ]
    for i, row in enumerate(rows, 1):
        out.append(f"| {i} | " + " | ".join(str(x) for x in row) + " |")
    return out


def md_torques(M):
    out = [
        "",
        "## Initial torques and peaks",
        "",
        "| run | τ(0) = (τ0, τm1, τm2) [N.m] | max abs τ [N.m] | max abs q_b [m] | max abs σ1 [rad] | outcome |",
        "|---|---|---|---|---|---|",
    ]
    for name in MODES:
        m = M[name]
        out.append(
            f"| {name} | "
            + ", ".join(f"{x:.1f}" for x in m["tau_initial"])
            + f" | {m['max_tau']:.4g} | {m['max_q_b']:.4g} | {m['max_sigma1']:.3g} | {outcome(m)} |"
        )
    return out


def md_error_split(M):
    out = [
        "",
        "## Where the tracking error is: e = e_r + e_h "
        "(e_r = q − q_h, sliding law; e_h = q_h − q_d, hybrid trajectory)",
        "",
        "| run | max abs e_r, 0–10 s [rad] | max abs e_r, 5.6–10 s [rad] | max abs e_h, 5.6–10 s [rad] |",
        "|---|---|---|---|",
    ]
    for name in ("IFSM", "ISM"):
        m = M[name]
        out.append(
            f"| {name} | "
            + " / ".join(fmt(m[f"max_er{i}"]) for i in range(3))
            + " | "
            + " / ".join(fmt(m[f"late_er{i}"]) for i in range(3))
            + " | "
            + " / ".join(fmt(m[f"late_eh{i}"]) for i in range(3))
            + " |"
        )
    return out


def md_oscillation(M):
    out = [
        "",
        "## Torque oscillation in the steady state (τm1 minus its 0.2 s moving average, 5–10 s)",
        "",
        "| run | amplitude [N.m] | dominant frequency [Hz] |",
        "|---|---|---|",
    ]
    for name in ("IFSM", "ISM"):
        a, f = M[name]["osc_tau_m1"]
        out.append(f"| {name} | {a:.3g} | {f:.3g} |")
    return out


def md_boundary_layer(M):
    out = [
        "",
        "## ISM's boundary layer φ (sgn(s) replaced by sat(s/φ); the FMU's default 0.02 rad/s)",
        "",
        "| φ [rad/s] | outcome | max abs e_i, t ≥ 6 s [rad] | τm1 oscillation, 5–10 s: amplitude [N.m] at [Hz] | "
        "peak-to-peak of τm1 per second, 0–1 s … 9–10 s [N.m] |",
        "|---|---|---|---|---|",
    ]
    for phi, name in sorted([(0.02, "ISM")] + [(phi, f"ISM phi={phi:g}") for phi in BOUNDARY_LAYERS]):
        m = M[name]
        if m["status"] != "ok":
            out.append(f"| {phi:g} | {m['status']} at {m['diverged_at']:.3f} s ({m['variable']}) | — | — | — |")
            continue
        a, f = m["osc_tau_m1"]
        out.append(
            f"| {phi:g} | ok | "
            + " / ".join(fmt(m[f"late6_e{i}"]) for i in range(3))
            + f" | {a:.3g} at {f:.3g} | "
            + " ".join(f"{x:.0f}" for x in m["p2p_tau_m1"])
            + " |"
        )
    return out


def fmt_late_errors(m):
    """max abs e_i for t ≥ 5.6 s, i = 0, 1, 2 (— for a run that ended early)."""
    return " / ".join(fmt(m[f"late_e{i}"], "", 1, 3) for i in range(3)) if m["status"] == "ok" else "—"


def md_comm_step(M):
    out = [
        "",
        "## Communication step (zero-order hold of the controller over a step)",
        "",
        "| run | outcome | max abs e_i, t ≥ 5.6 s [rad] | max abs τ [N.m] | max abs σ1 [rad] | max abs q_b [m] |",
        "|---|---|---|---|---|---|",
    ]
    for law in ("IFSM", "ISM"):
        for h in ("", " h=2ms", " h=5ms", " h=10ms"):
            m = M[law + h]
            out.append(
                f"| {law}{h or ' h=1ms'} | {outcome(m)} | {fmt_late_errors(m)} | {m['max_tau']:.4g} "
                f"| {m['max_sigma1']:.3g} | {m['max_q_b']:.4g} |"
            )
    return out


def md_uncertainty(M):
    out = [
        "",
        "## Model uncertainty (IFSM; controller nominal m0, EI1 = EI2 scaled, plant at the paper's values)",
        "",
        "| nominal | outcome | max abs e_i, t ≥ 5.6 s [rad] | t_conv system [s] | max abs q_b [m] | max abs σ1 [rad] |",
        "|---|---|---|---|---|---|",
    ]
    paper_cases = ["paper's law", "paper's law EI2x1.2", "paper's law m0x1.2 EIx1.2"]
    for label in ["exact"] + list(uncertainty_cases()) + paper_cases:
        m = M["IFSM" if label == "exact" else f"IFSM {label}"]
        out.append(
            f"| {label} | {outcome(m)} | {fmt_late_errors(m)} | {fmt(m['tconv_sys'])} | {m['max_q_b']:.4g} "
            f"| {m['max_sigma1']:.3g} |"
        )
    return out


def md_run_times(timing):
    return [
        "",
        "## Run times",
        "",
        f"Each 10 s run (10,000 communication steps of both FMUs at 1 ms): {timing['per_run']}.",
        f"Whole script: {timing['total']:.1f} s ({timing['runs']:.1f} s in {timing['n_runs']} runs, "
        f"{timing['plots']:.1f} s plotting).",
        "",
    ]


# ---------------------------------------------------------------------------- figures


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
        for i, h in enumerate(("", " h=2ms", " h=5ms", " h=10ms")):
            r = R[law + h]
            n = error_norm(r)
            ax.plot(
                r.time,
                np.log10(np.maximum(n, 1e-12)),
                color=f"C{i}",
                lw=1,
                label=f"h = {h.strip()[2:] or '1ms'}"
                + ("" if r.outcome.ok else f" ({r.outcome.status} at {r.outcome.time:.2f} s)"),
            )
        ax.set_xlim(0, STOP)
        ax.set_ylim(-3, 1.5)
        ax.set_xlabel("time [s]")
        ax.set_title(law, fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[0].set_ylabel("log10 ‖q − q_d‖ [log rad]")
    fig.suptitle("Communication step: the controller's torque held over h (zero-order hold)", fontsize=11)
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


# ---------------------------------------------------------------------------- main


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out")
    parser.add_argument("--plant", help=f"the plant FMU ({FMU_HELP})")
    parser.add_argument("--controller", help=f"the controller FMU ({FMU_HELP})")
    parser.add_argument("--docs", metavar="DIR", help="also copy the PNGs to DIR (e.g. docs/figures)")
    args = parser.parse_args(argv)
    plant = fmu_argument(parser, args.plant, plant_fmu)
    controller = fmu_argument(parser, args.controller, controller_fmu)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()

    with Master(plant, controller, quiet=True) as master:
        print(
            f"wired {len(master.wired)} variables by name; unwired inputs: "
            + "; ".join(f"{r}: {', '.join(n) or 'none'}" for r, n in master.unwired_by_wiring.items())
        )
        R = run_all(master)
        printed = {k: PAPER_LAW[k] for k in ("gamma1", "beta1", "gamma2", "beta2")}
        tfix = {
            "paper": t_fixed(master, **printed),
            "beta2=3": t_fixed(master, **{**printed, "beta2": 3.0}),
            "defaults": t_fixed(master),
        }
    t_runs = time.perf_counter() - start
    M = {name: metrics(r) for name, r in R.items()}

    t0 = time.perf_counter()
    paths = figures(R, out)
    t_plots = time.perf_counter() - t0

    walls = [R[n].wall_time for n in ("IFSM", "ISM", "IFSM d=5", "ISM d=5")]
    fmu = [sum(R[n].fmu_time.values()) for n in ("IFSM", "ISM", "IFSM d=5", "ISM d=5")]
    timing = {
        "per_run": f"{min(walls):.2f}–{max(walls):.2f} s wall, "
        f"of which {min(fmu):.2f}–{max(fmu):.2f} s inside FMU calls",
        "runs": t_runs,
        "plots": t_plots,
        "n_runs": len(R) + 2,
        "total": time.perf_counter() - start,
    }
    rows = claims(M, tfix)
    command = f"spacerobot-reproduce --out {args.out}" + (f" --docs {args.docs}" if args.docs else "")
    text = claims_markdown(rows, M, tfix, timing, command)
    (out / "claims.md").write_text(text)
    (out / "metrics.json").write_text(json.dumps({"runs": M, "T_fixed": tfix, "timing": timing}, indent=1, default=str))
    if args.docs:
        docs = Path(args.docs)
        docs.mkdir(parents=True, exist_ok=True)
        for p in paths:
            shutil.copy(p, docs / p.name)
    print(text)
    print(f"wrote {len(paths)} figures, {out / 'claims.md'} and {out / 'metrics.json'} in {timing['total']:.1f} s")


if __name__ == "__main__":
    main()
