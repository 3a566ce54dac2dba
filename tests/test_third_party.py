"""FMUs we did not write, mixed with ours: proof that the README's interface contract is
enough for a stranger. Both third-party FMUs are built here with pythonfmu from
tests/third_party/ and wired by name by our master (spacerobot.cosim), unchanged.

(a) PdController.py, a PD regulator of q0, qm1, qm2, closed around FlexibleSpaceRobot.fmu.
    What the PD law predicts, for a plant without damping or gravity: the Lyapunov
    function V = E + ½ Σ KP (y − SETPOINT)², with E the plant's `energy` output, never
    increases, and what it loses is the damper's work, V(0) − V(t) = ∫ Σ KD ẏ² dt. Both
    hold for the continuous law; the FMU samples and holds it (a one-step delay, because
    pythonfmu computes outputs in doStep), which breaks the balance by O(h): the mismatch
    halves with the step (the figures: docs/INTEROP.md, "FMUs we did not write").

(b) RigidLinkRobot.py, the robot written anew in Python in its rigid-link, rigid-base
    limit, driven by IfsmController.fmu. What to assert, and why:
    - it IS the rigid limit of our plant: open loop, our FMU with the link and base
      stiffnesses scaled by s approaches it as 1/s (an independent check of the physics
      of both);
    - the controller treats it exactly as it treats ours in the same limit: the closed
      loop on it and on our FMU at s = 1000 agree closely over the 10 s scenario, and the
      first command (same measured state) is identical;
    - the law tracks there at the paper's level, |e_i| < 0.0199 rad after 5.6 s, |e2| from
      early in the run on (the paper's law, kappa = 1 and the printed gains, left q2
      lagging above that level until late in the run: a rigid plant is a plant infinitely
      stiffer than the controller's nominal model, where the robust elastic compensation
      of the defaults helps, docs/CONTROLLER.md).
    The measured figures (gaps, late errors, times): docs/INTEROP.md, "FMUs we did not
    write".
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
from pythonfmu.builder import FmuBuilder
from spacerobot.cosim import Master
from spacerobot.scoring import THRESHOLD, convergence_time, late_errors

THIRD_PARTY = Path(__file__).with_name("third_party")
STIFF = ("k_b", "EI1", "EI2")  # the plant parameters that the rigid limit sends to infinity


def build(name, dest):
    return str(FmuBuilder.build_FMU(THIRD_PARTY / f"{name}.py", dest=dest))


def law(name):
    """The third-party module itself (its constants), imported from its source."""
    spec = importlib.util.spec_from_file_location(name, THIRD_PARTY / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def rigid_fmu(tmp_path_factory):
    return build("RigidLinkRobot", tmp_path_factory.mktemp("rigid"))


def stiffened(plant_fmu, scale):
    """Start values that scale our plant's base and link stiffnesses by `scale`."""
    from fmpy import read_model_description

    start = {v.name: float(v.start) for v in read_model_description(plant_fmu).modelVariables if v.name in STIFF}
    return {n: scale * x for n, x in start.items()}


def test_the_third_party_fmus_are_valid_fmi_2(pd_fmu, rigid_fmu):
    assert validate_fmu(pd_fmu) == [] and validate_fmu(rigid_fmu) == []


# ------------------------------------------------------------------ (a) PD around our plant


def pd_run(plant_fmu, fmu, step):
    pd = law("PdController")
    names = pd.MEASURED + [n + "_dot" for n in pd.MEASURED] + ["energy"] + pd.TORQUES
    with Master(plant_fmu, fmu, quiet=True) as m:
        assert m.unwired_by_wiring == {"plant": ["d0", "d1", "d2"], "controller": ["unused_input"]}
        assert {n for s, _, n in m.wired if s == "controller"} == set(pd.TORQUES)
        r = m.run(stop_time=5.0, step=step, record=names)
    assert r.outcome.ok, r.outcome
    y = np.array([r[n] for n in pd.MEASURED])
    rate = np.array([r[n + "_dot"] for n in pd.MEASURED])
    kp, kd, ref = (np.array(x)[:, None] for x in (pd.KP, pd.KD, pd.SETPOINT))
    lyapunov = r["energy"] + 0.5 * np.sum(kp * (y - ref) ** 2, axis=0)
    damper = np.sum(kd * rate**2, axis=0)
    dissipated = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(r.time) * (damper[1:] + damper[:-1]))])
    return r, y, lyapunov, dissipated


@pytest.fixture(scope="module")
def pd_fmu(tmp_path_factory):
    return build("PdController", tmp_path_factory.mktemp("pd"))


def test_pd_controller_regulates_our_plant_as_its_law_predicts(plant_fmu, pd_fmu):
    r, y, v, dissipated = pd_run(plant_fmu, pd_fmu, 1e-3)
    v0 = v[0]
    # The Lyapunov function never increases (its largest measured step up: docs/INTEROP.md, "FMUs we did not write").
    assert np.max(np.diff(v)) < 1e-8 * v0
    # It lost most of V(0) in 5 s, and the loss is the damper's work (the measured share and mismatch:
    # docs/INTEROP.md, "FMUs we did not write").
    assert v[-1] < 0.1 * v0
    balance = np.max(np.abs(v0 - v - dissipated)) / v0
    assert balance < 0.006, balance
    # The set-points are approached (q0's value at 5 s: docs/INTEROP.md, "FMUs we did not write").
    assert np.all(np.abs(y[:, -1] - law("PdController").SETPOINT) < 0.005), y[:, -1]
    assert np.max(np.abs(r["tau0"])) > 1.0


def test_pd_power_balance_error_is_the_sample_and_hold(plant_fmu, pd_fmu):
    """Halving the communication step halves the balance mismatch: it is the O(h) effect of
    sampling and holding the law, not a leak of energy in the plant."""
    errors = []
    for step in (1e-3, 5e-4):
        _, _, v, dissipated = pd_run(plant_fmu, pd_fmu, step)
        errors.append(np.max(np.abs(v[0] - v - dissipated)) / v[0])
    assert 1.7 < errors[0] / errors[1] < 2.3, errors


# ------------------------------------------------------------------ (b) our controller, their plant


def test_rigid_link_plant_is_the_rigid_limit_of_ours(plant_fmu, rigid_fmu):
    torques = np.array(
        [(0.0, 1.0, 2.0, -1.0), (2.0, 1.0, 2.0, -1.0)],
        dtype=[("time", float), ("tau0", float), ("tau_m1", float), ("tau_m2", float)],
    )
    names = ["q0", "q1", "q2", "qm1", "qm2"]
    kw = dict(stop_time=2.0, output_interval=1e-3, step_size=1e-3, input=torques, output=names)
    rigid = simulate_fmu(rigid_fmu, **kw)
    assert np.ptp(rigid["q1"]) > 1.0  # the torques move the arm by more than a radian
    gaps = {}
    for scale in (100.0, 1e4):
        ours = simulate_fmu(plant_fmu, start_values=stiffened(plant_fmu, scale), **kw)
        gaps[scale] = max(np.max(np.abs(ours[n] - rigid[n])) for n in names)
    # a factor 100 for 100x stiffer (the measured gaps and their worst coordinate: docs/INTEROP.md)
    assert gaps[1e4] < 2e-5, gaps
    assert 70 < gaps[100.0] / gaps[1e4] < 140, gaps


RECORD = ["q0", "q1", "q2", "e0", "e1", "e2", "tau0", "tau_m1", "tau_m2"]


def test_our_controller_drives_the_independent_rigid_plant(plant_fmu, controller_fmu, rigid_fmu):
    with Master(rigid_fmu, controller_fmu, quiet=True) as m:
        # The stranger's plant feeds every one of the controller's state inputs.
        assert m.unwired_by_wiring["plant"] == ["d0", "d1", "d2"]
        assert not any(n for n in m.unwired_by_wiring["controller"] if not n.startswith("ref_"))
        rigid = m.run(stop_time=10.0, step=1e-3, record=RECORD)
    assert rigid.outcome.ok, rigid.outcome
    with Master(plant_fmu, controller_fmu, quiet=True) as m:
        ours = m.run(stop_time=10.0, step=1e-3, record=RECORD, start_values={"plant": stiffened(plant_fmu, 1000.0)})
    assert ours.outcome.ok, ours.outcome
    # Same measured state at t = 0, same command.
    for n in ("tau0", "tau_m1", "tau_m2"):
        assert rigid[n][0] == ours[n][0]
    # The same closed loop in the same limit (the measured gap: docs/INTEROP.md, "FMUs we did not write").
    gap = max(np.max(np.abs(rigid[n] - ours[n])) for n in ("q0", "q1", "q2"))
    assert gap < 2e-4, gap
    # Tracking at the paper's level after 5.6 s (the measured errors: docs/INTEROP.md).
    e = late_errors(rigid)
    settles = convergence_time(rigid.time, rigid["e2"])
    print(f"rigid plant vs ours at s = 1000: {gap:.2e} rad; late error {e} rad; |e2| < 0.0199 from {settles} s")
    assert max(e) < THRESHOLD, e


@pytest.mark.parametrize("pair", ["pd", "rigid"])
def test_the_native_engine_runs_the_third_party_fmus_as_fmpy_does(plant_fmu, controller_fmu, pd_fmu, rigid_fmu, pair):
    """pythonfmu FMUs (Python behind a C shim that reads its resources folder, so the engine's
    resources URI must be right) on the native engine: the same numbers bit for bit as FMPy's loop."""
    plant, controller = (plant_fmu, pd_fmu) if pair == "pd" else (rigid_fmu, controller_fmu)
    record = ["q0", "q1", "q2", "tau0", "tau_m1", "tau_m2"]
    runs = []
    for engine in ("native", "fmpy"):
        with Master(plant, controller, quiet=True, engine=engine) as m:
            runs.append(m.run(stop_time=2.0, step=1e-3, record=record))
    assert runs[0].engine == "native" and all(r.outcome.ok for r in runs), [str(r.outcome) for r in runs]
    for name in ["time", *record]:
        assert np.array_equal(runs[0][name], runs[1][name]), name
