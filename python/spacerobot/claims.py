"""The claims of the paper's Sec. 5 and how far the runs reproduce them: the metrics of
each run (spacerobot.scoring's definitions), the claim rows (claim, paper, measured,
criterion, verdict, remark) and out/claims.md with the tables behind them."""

from __future__ import annotations

import time

import numpy as np

from spacerobot.scenarios import (
    BOUNDARY_LAYERS,
    COMM_STEPS,
    MODES,
    STEP,
    STOP,
    step_run,
    uncertainty_cases,
)
from spacerobot.scoring import (
    ISM_LATE,
    JOINT_DEFLECTIONS,
    LATE,
    LINK_MODES,
    STEADY,
    TORQUES,
    TRACKS,
    convergence_times,
    error_norm,
    late_errors,
    oscillation,
    outcome_class,
    peak,
    peak_of,
    system_convergence_time,
    tracks,
)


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
    """The run's class is "tracks": it reached the stop time with every abs(e_i) < 0.0199 rad after 5.6 s."""
    return outcome_class(m["status"], [m[f"late_e{i}"] for i in range(3)]) == TRACKS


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
        for h in sorted((STEP, *COMM_STEPS)):
            m = M[step_run(law, h)]
            out.append(
                f"| {law} h={h * 1e3:g}ms | {outcome(m)} | {fmt_late_errors(m)} | {m['max_tau']:.4g} "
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
        f"{timing['plots']:.1f} s plotting, {timing['animation']:.1f} s animating the IFSM run).",
        "",
    ]
