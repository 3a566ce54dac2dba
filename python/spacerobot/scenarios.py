"""The paper's Sec. 5 scenarios: what `spacerobot-reproduce` runs, and how.

`scenarios()` names every run (controller start values, disturbance, communication step);
`run_all` runs them on one Master, 10 s at a 1 ms communication step, recording RECORD;
`t_fixed` reads the controller's fixed-time bound T_fixed of Eq. (35) for a set of gains.
"""

from __future__ import annotations

from spacerobot.cosim import constant
from spacerobot.disturbances import sine_disturbance

#: s: the paper's runs: 10 s at a 1 ms communication step (Sec. 5).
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
#: s: the other communication steps each law is run at (a host at 2 kHz ... 100 Hz; 1 ms is the paper's).
COMM_STEPS = (0.5e-3, 2e-3, 4e-3, 5e-3, 8e-3, 10e-3)


def step_run(law: str, h: float) -> str:
    """The name of the run of `law` at communication step h (the paper's 1 ms run is `law` itself)."""
    return law if h == STEP else f"{law} h={h * 1e3:g}ms"


BOUNDARY_LAYERS = (0.0, 0.05)  # rad/s: ISM's boundary layer besides the default 0.02 (0: the paper's pure sgn)


PLANT_REC = ["q0", "q1", "q2", "q_b", "sigma1", "sigma2", "delta11", "delta12", "delta21", "delta22"]
CTRL_REC = ["qd0", "qd1", "qd2", "e0", "e1", "e2", "qh0", "qh1", "qh2", "tau0", "tau_m1", "tau_m2"]
RECORD = PLANT_REC + CTRL_REC


def scenarios():
    """name -> run() keyword arguments (controller start values, disturbance, step).

    Every law at the FMU's defaults (ISM: the paper's lambda = 1, epsilon = 2, Sec. 5, with
    the FMU's boundary layer of 0.02 rad/s).
    """
    laws = {name: {"mode": mode} for name, mode in MODES.items()}
    s = {name: dict(controller=c) for name, c in laws.items()}
    for name in ("IFSM", "ISM"):
        s[f"{name} d=5"] = dict(controller=laws[name], disturbance=constant((D_AMPLITUDE,) * 3))
    for name in ("IFSM", "ISM"):
        s[f"{name} d=5sin(t)"] = dict(controller=laws[name], disturbance=sine_disturbance((D_AMPLITUDE,) * 3))
    for name in ("IFSM", "ISM"):
        for h in COMM_STEPS:
            s[step_run(name, h)] = dict(controller=laws[name], step=h)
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
