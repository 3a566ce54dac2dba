"""IfsmController.fmu alone and closed around FlexibleSpaceRobot.fmu through FMPy (spacerobot.cosim).

Tolerances are the paper's numbers where it gives one (0.0199 rad tracking level, 5.6 s
system convergence time, Eq. (35)'s T_fixed to the 4 printed decimals), otherwise the
measured value with its margin stated (docs/RESULTS.md has the numbers).
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu
from spacerobot.cosim import Master
from spacerobot.engine import FmuFailure, System
from spacerobot.plant import STATES
from spacerobot.reproduce import PAPER_LAW
from spacerobot.scoring import ISM_LATE, LATE, THRESHOLD, late_errors

RECORD = ["q0", "q1", "q2", "q_b", "sigma1", "qd0", "qd1", "qd2", "e0", "e1", "e2", "tau0", "tau_m1", "tau_m2"]
REF_INPUTS = [f"ref_q{i}{s}" for s in ("", "_dot", "_ddot") for i in range(3)]


@pytest.fixture(scope="module")
def master(plant_fmu, controller_fmu):
    with Master(plant_fmu, controller_fmu, quiet=True) as m:
        yield m


def run(master, **controller):
    return master.run(stop_time=10.0, step=1e-3, start_values={"controller": controller}, record=RECORD)


# ------------------------------------------------------------------ the controller FMU alone


def test_fmpy_validate_reports_nothing(controller_fmu):
    assert validate_fmu(controller_fmu) == []
    fmpy = Path(sys.executable).with_name("fmpy")
    done = subprocess.run([str(fmpy), "validate", controller_fmu], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_interface_is_the_plants_by_name(plant_fmu, controller_fmu):
    plant = {v.name: v for v in read_model_description(plant_fmu).modelVariables}
    md = read_model_description(controller_fmu)
    ctl = {v.name: v for v in md.modelVariables}
    for name in STATES:
        assert ctl[name].causality == "input" and plant[name].causality == "output", name
        assert ctl[name].unit == plant[name].unit, name
    for name in ["tau0", "tau_m1", "tau_m2"]:
        assert ctl[name].causality == "output" and plant[name].causality == "input", name
        assert ctl[name].unit == plant[name].unit == "N.m"
    for name in ["l0", "m0", "J0", "k_b", "rho1", "rho2", "l1", "l2", "EI1", "EI2", "Jm1", "Jm2", "km1", "km2"]:
        v = ctl[f"nominal_{name}"]
        assert v.causality == "parameter" and float(v.start) == float(plant[name].start), name
    assert ctl["T_fixed"].causality == "calculatedParameter"
    assert [(i.name, int(i.value)) for i in ctl["mode"].declaredType.items] == [
        ("IFSM", 1),
        ("IFSM_NV", 2),
        ("ISM", 3),
        ("ISM_NV", 4),
    ]
    # Direct feedthrough is declared: tau0 depends on the measured q0.
    deps = {u.variable.name: [d.name for d in u.dependencies or []] for u in md.outputs}
    assert "q0" in deps["tau0"] and "delta11" in deps["tau_m1"]


def instantiate(fmu, name="controller"):
    md = read_model_description(fmu)
    slave = FMU2Slave(
        guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name
    )
    slave.instantiate()
    return slave, {v.name: v for v in md.modelVariables}


def set_value(slave, var, value):
    if var.type == "Real":
        slave.setReal([var.valueReference], [value])
    else:
        slave.setInteger([var.valueReference], [value])


def test_controller_is_direct_feedthrough(controller_fmu):
    """Outputs at t reflect the inputs set at t, with no doStep in between."""
    s, v = instantiate(controller_fmu)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    tau = lambda: s.getReal([v["tau0"].valueReference, v["tau_m1"].valueReference])  # noqa: E731
    before = tau()
    assert tau() == before  # reading is repeatable
    s.setReal([v["q0"].valueReference], [0.6])
    after = tau()
    assert abs(after[0] - before[0]) > 1.0, (before, after)  # N.m; the 0.1 rad change moves tau0 by far more
    e0 = s.getReal([v["e0"].valueReference])[0]
    assert e0 == pytest.approx(0.6 - (math.cos(0.0) - 1.0), abs=1e-12)  # e = q - q_d, q_d0(0) = 0
    s.setReal([v["q0"].valueReference], [0.5])
    assert tau() == before  # back to the same inputs, the same outputs
    s.terminate()
    s.freeInstance()


def test_t_fixed_at_the_defaults_the_paper_gains_and_with_beta2_3(master):
    """Eq. (35): 3.9394 s at the tuned defaults (gamma1 110, beta1 3, gamma2 1.5, beta2 6);
    3.2958 s at the printed gains; the paper prints 3.8958 s, which is beta2 = 3."""
    paper = {k: PAPER_LAW[k] for k in ("gamma1", "beta1", "gamma2", "beta2")}
    for gains, expected in (({}, 3.9394), (paper, 3.2958), ({**paper, "beta2": 3.0}, 3.8958)):
        r = master.run(stop_time=1e-3, step=1e-3, start_values={"controller": gains}, record=["T_fixed"])
        assert r.outcome.ok, r.outcome
        assert abs(r["T_fixed"][0] - expected) <= 5e-5, (gains, r["T_fixed"][0])


SET, INIT = "fmi2Set", "fmi2ExitInitializationMode"
# (values, the variable named, where it fails): a value out of its row's bounds is refused
# when it is set; what only the combination of values rules out, at initialisation.
BAD = [
    ({"exp_m1": 5, "exp_n1": 7}, "exp_m1", INIT),  # m1 <= n1: a1 = m1/n1 must exceed 1
    ({"exp_p1": 8}, "exp_p1", SET),  # even
    ({"gamma1": -1.0}, "gamma1", SET),
    ({"kc1": 0.0}, "kc1", SET),
    ({"qs_e": float("nan")}, "qs_e", SET),
    ({"nominal_k_b": 0.0}, "nominal_k_b", SET),
    ({"e_floor": 0.0}, "e_floor", SET),  # must be > 0: it bounds |e_r|^(a2-1) in Eq. (38)
    ({"tau_max_m1": -1.0}, "tau_max_m1", SET),  # 0 is off, a negative limit is meaningless
    # No weight on the link modes: their undamped oscillations are unobservable in Q_s, so
    # the virtual-force Riccati equation has no stabilising solution.
    ({"qs_delta": 0.0, "qs_delta_dot": 0.0}, "virtual force", INIT),
]


@pytest.mark.parametrize("values,name,where", BAD, ids=[b[1] for b in BAD])
def test_bad_parameter_is_an_error_naming_it(controller_fmu, capsys, values, name, where):
    s, v = instantiate(controller_fmu)
    s.setupExperiment(startTime=0.0)
    failed = None
    try:
        for k, x in values.items():
            set_value(s, v[k], x)
        s.enterInitializationMode()
        failed = INIT
        s.exitInitializationMode()
        failed = None
    except FMICallException as e:
        assert e.status == 3, e  # fmi2Error
        failed = e.function
    assert failed is not None and failed.startswith(where), (failed, where)
    out = capsys.readouterr().out
    assert name in out
    if where == SET and name != "qs_e":
        assert "is out of bounds for" in out and "it must be" in out, out
    s.freeInstance()


@pytest.mark.parametrize("values,name,where", BAD[:3], ids=[b[1] for b in BAD[:3]])
def test_master_reports_a_bad_parameter_as_an_outcome(master, values, name, where):
    r = master.run(stop_time=1.0, step=1e-3, start_values={"controller": values}, record=["q0"])
    assert r.outcome.status == "error" and r.outcome.fmu == "controller"
    assert r.outcome.variable == name, r.outcome
    phase = "initialization" if where == INIT else "setup"
    assert phase in r.outcome.message and r.outcome.log, r.outcome
    assert r.steps == 0 and len(r.time) == 0


# ------------------------------------------------------------------ the master


def test_master_wires_everything_by_name(plant_fmu, controller_fmu, capsys):
    with Master(plant_fmu, controller_fmu) as m:
        assert m.unwired_by_wiring == {"plant": ["d0", "d1", "d2"], "controller": REF_INPUTS}
        wired = {(s, d, n) for s, d, n in m.wired}
        assert wired == {("plant", "controller", n) for n in STATES} | {
            ("controller", "plant", n) for n in ["tau0", "tau_m1", "tau_m2"]
        }
        assert m.unit_mismatch == []
        capsys.readouterr()
        r = m.run(stop_time=0.01, step=1e-3, record=["q0", "plant.d0"])
        assert r.unwired == {"plant": ["d0", "d1", "d2"], "controller": REF_INPUTS}
        out = capsys.readouterr().out
        assert "plant inputs left unwired" in out and "ref_q0_ddot" in out
        r = m.run(
            stop_time=0.01,
            step=1e-3,
            disturbance=lambda t: (5.0 + t, -5.0, 1.0),
            record=["plant.d0", "plant.d1", "tau0", "plant.tau0"],
        )
        assert r.unwired["plant"] == []
        assert len(r.time) == 11 and r.time[-1] == pytest.approx(0.01)
        # Recorded inputs are the values applied over the step that starts at t (no lag).
        assert np.array_equal(r["plant.d0"], 5.0 + r.time) and np.all(r["plant.d1"] == -5.0)
        assert np.array_equal(r["plant.tau0"], r["tau0"]) and np.ptp(r["tau0"]) > 0
        assert 0 < sum(r.fmu_time.values()) < r.wall_time


def test_cli_runs(plant_fmu, controller_fmu):
    script = Path(sys.executable).with_name("spacerobot-cosim")  # the console script of `make setup`
    done = subprocess.run([str(script), "--help"], capture_output=True, text=True)
    assert done.returncode == 0 and "wires" in done.stdout.lower()
    done = subprocess.run(
        [
            str(script),
            plant_fmu,
            controller_fmu,
            "--stop",
            "0.1",
            "--set",
            "controller.mode=ISM",
            "--record",
            "q0,tau0",
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "ok; 100 steps" in done.stdout


def test_master_reports_a_user_bound(master):
    r = master.run(stop_time=10.0, step=1e-3, record=["q_b"], bounds={"q_b": 1e-3})
    assert r.outcome.status == "bound" and r.outcome.variable == "q_b"
    assert 0 < r.outcome.time < 10.0
    assert np.all(np.abs(r["q_b"]) <= 1e-3) and r.time[-1] < r.outcome.time  # stops before recording the violation


# ------------------------------------------------------------------ the paper's scenarios


def test_ifsm_at_its_defaults_meets_the_papers_bounds(master):
    """IFSM at the defaults: |e_i| < 0.0199 rad for t >= 5.6 s and |q_b| <= 0.015 m, the
    paper's claims (the measured figures: docs/RESULTS.md, claims table, rows 10 and 12)."""
    r = run(master, mode=1)
    assert r.outcome.ok, r.outcome
    assert r.time[-1] == pytest.approx(10.0) and len(r.time) == 10001
    assert max(late_errors(r)) < 0.9 * THRESHOLD, late_errors(r)
    qb = float(np.max(np.abs(r["q_b"])))
    assert 0.010 < qb <= 0.015, qb  # > 10 mm: the base really vibrates, the check is not vacuous
    # The diagnostics are what they say: q_d is the paper's trajectory, e = q - q_d.
    t = r.time
    assert np.max(np.abs(r["qd0"] - (np.cos(np.pi * t / 5) - 1))) < 1e-12
    assert np.max(np.abs(r["qd1"] - np.sin(np.pi * t / 5))) < 1e-12
    for i in range(3):
        assert np.max(np.abs(r[f"e{i}"] - (r[f"q{i}"] - r[f"qd{i}"]))) < 1e-12
    assert abs(r["e0"][0] - 0.5) < 1e-12  # starts at the paper's initial configuration
    # N.m: a moderate initial torque (the measured one: docs/RESULTS.md, "Initial torques and peaks")
    assert 50 < max(abs(r[n][0]) for n in ["tau0", "tau_m1", "tau_m2"]) < 200


def test_the_papers_law_stays_available(master):
    """The paper's law (kappa = 1: the full c1 of Eq. (18), the printed fixed-time gains, no
    re-anchoring; PAPER_LAW) reproduces the first results: it tracks, with |q_b| above the
    paper's 0.015 m (docs/RESULTS.md, "Why not, where not", 2), and fails with a nominal EI2
    20 % stiffer, where the defaults track (test below)."""
    r = run(master, mode=1, **PAPER_LAW)
    assert r.outcome.ok, r.outcome
    assert max(late_errors(r)) < THRESHOLD, late_errors(r)
    assert float(np.max(np.abs(r["q_b"]))) == pytest.approx(0.0158, abs=5e-5)
    assert not run(master, mode=1, **PAPER_LAW, nominal_EI2=120.0).outcome.ok


def jacobi_loop(plant_fmu, controller_fmu, connectors, **controller):
    """The engine's Jacobi coupling (spacerobot.engine.System, as the SSP importers couple):
    both FMUs initialised without an exchange, the wired inputs holding `connectors`
    ("start": their start values, the plant's start configuration; "zero": all 0, as FMPy's
    SSP runner and the controller-first fmucontainer hold them); then at every point both
    FMUs' outputs are read, all inputs set, and both step (the command is a step old).
    10 s at 1 ms; returns (late error, peak |torque|, outcome ok)."""
    s = System([("plant", plant_fmu), ("controller", controller_fmu)])
    s.set_coupling("jacobi", connectors=connectors)
    taus = ["tau0", "tau_m1", "tau_m2"]
    late, peak, ok = 0.0, 0.0, True
    try:
        s.init(stop_time=10.0, start_values={"controller": controller})
        for k in range(10_000):
            s.step(1e-3)
            peak = max(peak, max(abs(x) for x in s.get_reals(taus)))
            if (k + 1) * 1e-3 >= LATE - 1e-9:
                late = max(late, max(abs(x) for x in s.get_reals(["e0", "e1", "e2"])))
    except FmuFailure:
        ok = False
    finally:
        s.terminate()
    return late, peak, ok


@pytest.mark.parametrize("connectors", ["start", "zero"])
def test_a_jacobi_master_tracks_whatever_the_connectors_start_at(plant_fmu, controller_fmu, connectors):
    """Initialised on its start values or on zeros (the LQR designs use the design
    configuration, design_q0..2, not the inputs), stepped and then copied (a one-step delay),
    the loop tracks with moderate torques: the hybrid trajectory is re-anchored on the plant's
    state where the start-up values put it off (docs/CONTROLLER.md). Without re-anchoring
    (reanchor = 0) the zero-connector start drives the torques far beyond 200 N.m and link 2
    out of the beam model. The measured late errors, peaks and time of failure:
    docs/RESULTS.md ("Start-up under a Jacobi master")."""
    late, peak, ok = jacobi_loop(plant_fmu, controller_fmu, connectors)
    assert ok and late < THRESHOLD and peak < 200.0, (late, peak, ok)
    if connectors == "zero":
        late, peak, ok = jacobi_loop(plant_fmu, controller_fmu, connectors, reanchor=0.0)
        assert not ok or peak > 1e4, (late, peak, ok)


TAU = ["tau0", "tau_m1", "tau_m2"]


def command_after_a_nonsense_step(controller_fmu, **params):
    """The controller's torques when, after a first evaluation on its start state (which
    anchors the hybrid trajectory there), a master feeds it an all-zero state."""
    s, v = instantiate(controller_fmu)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    for name, value in params.items():
        set_value(s, v[name], value)
    s.exitInitializationMode()
    taus = [v[n].valueReference for n in TAU]
    s.getReal(taus)
    s.setReal([v[n].valueReference for n in STATES], [0.0] * len(STATES))
    out = np.array(s.getReal(taus))
    s.terminate()
    s.freeInstance()
    return out


def test_tau_max_clips_each_channel_and_is_off_by_default(controller_fmu, master):
    """tau_max0, tau_max_m1, tau_max_m2 [N.m] saturate each channel (0, the default, is off).
    A nonsense step (every state 0, re-anchoring off) asks for hundreds of N.m or more; with
    limits the command is exactly the limit with the unlimited command's sign. Limits above
    the peak torque of the paper's scenario (docs/RESULTS.md, "Initial torques and peaks")
    leave the paper's run unchanged bit for bit."""
    limits = np.array([50.0, 60.0, 70.0])
    free = command_after_a_nonsense_step(controller_fmu, reanchor=0.0)
    assert np.all(np.abs(free) > limits), free
    clipped = command_after_a_nonsense_step(
        controller_fmu, reanchor=0.0, **{f"tau_max{n.removeprefix('tau')}": x for n, x in zip(TAU, limits)}
    )
    np.testing.assert_array_equal(clipped, np.sign(free) * limits)
    default, limited = run(master), run(master, tau_max0=200.0, tau_max_m1=200.0, tau_max_m2=200.0)
    assert default.outcome.ok and limited.outcome.ok
    for n in RECORD:
        np.testing.assert_array_equal(limited[n], default[n], err_msg=n)


def paper_reference(t):
    """The paper's q_d, q̇_d, q̈_d at t, in the order of REF_INPUTS (each block q0, q1, q2)."""
    w = np.pi / 5
    s, c = np.sin(w * t), np.cos(w * t)
    return [c - 1, s, c, -w * s, w * c, -w * s, -w * w * c, -w * w * s, -w * w * c]


def test_trajectory_from_inputs_tracks_the_fed_reference(master):
    """trajectory = Inputs: q_d, q̇_d, q̈_d come from the ref_* inputs, each its own input.
    Fed the paper's trajectory, the loop tracks it like trajectory = Paper; it differs only
    in that the reference is held over each communication step inside the hybrid
    generator's integration. A wrong ref_q0_dot (0) moves the run by far more: every
    reference input is used. The measured gaps: docs/RESULTS.md ("Trajectory from the
    inputs")."""
    signals = {name: (lambda t, k=k: paper_reference(t)[k]) for k, name in enumerate(REF_INPUTS)}
    start = {"controller": {"mode": "IFSM", "trajectory": "Inputs"}}
    r = master.run(stop_time=10.0, step=1e-3, start_values=start, record=RECORD + REF_INPUTS, signals=signals)
    assert r.outcome.ok, r.outcome
    assert r.unwired["controller"] == []
    for i in range(3):
        assert np.array_equal(r[f"qd{i}"], r[f"ref_q{i}"])  # q_d is the fed reference, each from its input
    assert max(late_errors(r)) < THRESHOLD, late_errors(r)
    paper = run(master, mode=1)
    gap = max(float(np.max(np.abs(r[f"q{i}"] - paper[f"q{i}"]))) for i in range(3))
    assert 0 < gap < 2e-4, gap
    # A reference with a wrong rate shows: the controller uses ref_q*_dot, not a derivative of ref_q*.
    wrong = dict(signals, ref_q0_dot=lambda t: 0.0)
    r2 = master.run(stop_time=10.0, step=1e-3, start_values=start, record=RECORD, signals=wrong)
    assert max(float(np.max(np.abs(r2[f"q{i}"] - r[f"q{i}"]))) for i in range(3)) > 1e-2


def test_ism_at_its_defaults_tracks_after_6_s(master):
    """ISM at the FMU's defaults (the paper's lambda = 1, epsilon = 2, boundary layer 0.02 rad/s):
    |e_i| < 0.0199 rad for t >= 6 s, the paper's ISM system convergence bound "< 6 s"
    (the measured errors and settling times: docs/RESULTS.md, claims table, rows 4-6 and 11)."""
    r = run(master, mode=3)
    assert r.outcome.ok, r.outcome
    assert max(late_errors(r, ISM_LATE)) < THRESHOLD, late_errors(r, ISM_LATE)


@pytest.mark.parametrize("mode", [2, 4], ids=["IFSM_NV", "ISM_NV"])
def test_laws_without_vibration_suppression_are_reported_diverged(master, mode):
    r = run(master, mode=mode)
    o = r.outcome
    assert o.status in ("discard", "error"), o
    assert o.fmu == "plant" and o.variable in STATES, o
    assert 0 < o.time < 10.0
    assert o.message and o.log and o.variable in o.message
    # Recorded up to the communication point the failing step started from, all finite.
    assert r.time[-1] == pytest.approx(o.time)
    assert all(np.all(np.isfinite(r[n])) for n in RECORD)


UNCERTAIN = {
    "m0x0.8": {"nominal_m0": 32.0},
    "m0x1.2": {"nominal_m0": 48.0},
    "EIx0.8": {"nominal_EI1": 80.0, "nominal_EI2": 80.0},
    "EIx1.1": {"nominal_EI1": 110.0, "nominal_EI2": 110.0},
    "m0x0.8,EIx0.8": {"nominal_m0": 32.0, "nominal_EI1": 80.0, "nominal_EI2": 80.0},
    "m0x1.2,EIx0.8": {"nominal_m0": 48.0, "nominal_EI1": 80.0, "nominal_EI2": 80.0},
}


@pytest.mark.parametrize("nominal", UNCERTAIN.values(), ids=UNCERTAIN.keys())
def test_ifsm_tracks_with_model_uncertainty(master, nominal):
    r = run(master, mode=1, **nominal)
    assert r.outcome.ok, r.outcome
    assert max(late_errors(r)) < THRESHOLD, late_errors(r)


@pytest.mark.parametrize(
    "nominal", [{"nominal_EI1": 120.0, "nominal_EI2": 120.0}, {"nominal_EI2": 120.0}], ids=["EIx1.2", "EI2x1.2"]
)
def test_ifsm_tracks_with_a_stiffer_nominal_link_2(master, nominal):
    """Diverged with the paper's full c1 (kappa = 1, docs/RESULTS.md: over-compensation of
    the modal stiffness); tracks with the robust elastic compensation of the defaults."""
    r = run(master, mode=1, **nominal)
    assert r.outcome.ok, r.outcome
    assert max(late_errors(r)) < THRESHOLD, late_errors(r)


def closed_loop_snapshot(plant_fmu, controller_fmu, serialise):
    """Runs 1 s, snapshots both FMUs, runs 0.3 s, restores (through serialisation or not) and
    reruns 0.3 s: returns the two end states (plant states and torques)."""
    from spacerobot.plant import Slave

    taus = ["tau0", "tau_m1", "tau_m2"]
    p = Slave(plant_fmu, "p").init()
    c = Slave(controller_fmu, "c")
    c.fmu.setupExperiment(startTime=0.0)
    c.fmu.enterInitializationMode()
    c.set(dict(zip(STATES, p.get(STATES))))
    c.fmu.exitInitializationMode()

    def loop(t0, n):
        for i in range(n):
            c.set(dict(zip(STATES, p.get(STATES))))
            p.set(dict(zip(taus, c.get(taus))))
            p.fmu.doStep(t0 + i * 1e-3, 1e-3)
            c.fmu.doStep(t0 + i * 1e-3, 1e-3)
        return np.concatenate([p.get(STATES), c.get(taus)])

    loop(0.0, 1000)
    ps, cs = p.fmu.getFMUstate(), c.fmu.getFMUstate()
    blob = c.fmu.serializeFMUstate(cs)
    reference = loop(1.0, 300)
    p.fmu.setFMUstate(ps)
    c.fmu.setFMUstate(c.fmu.deSerializeFMUstate(blob) if serialise else cs)
    again = loop(1.0, 300)
    p.free()
    c.free()
    return reference, again


def test_controller_state_round_trips_through_get_and_set(plant_fmu, controller_fmu):
    reference, again = closed_loop_snapshot(plant_fmu, controller_fmu, serialise=False)
    assert np.array_equal(reference, again)


def test_controller_state_round_trips_through_serialisation(plant_fmu, controller_fmu):
    reference, again = closed_loop_snapshot(plant_fmu, controller_fmu, serialise=True)
    assert np.array_equal(reference, again), np.max(np.abs(reference - again))
