"""FlexibleSpaceRobot.fmu through FMPy: validation, physics, numerics, FMI behaviour."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Terminated
from fmpy.validation import validate_fmu
from spacerobot.plant import DEFLECTED, INPUTS, STATES, Slave, simulate

TORQUES = {"tau0": 2.0, "tau_m1": 0.5, "tau_m2": -0.3, "d0": 0.1, "d1": 0.2, "d2": -0.1}


def test_fmpy_validate_reports_nothing(plant_fmu):
    assert validate_fmu(plant_fmu) == []
    fmpy = Path(sys.executable).with_name("fmpy")
    done = subprocess.run([str(fmpy), "validate", plant_fmu], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_interface_matches_the_contract(plant_fmu):
    from fmpy import read_model_description

    md = read_model_description(plant_fmu)
    by_name = {v.name: v for v in md.modelVariables}
    for name in STATES:
        v = by_name[name]
        assert (v.causality, v.variability, v.initial) == ("output", "continuous", "exact"), name
    for name in INPUTS:
        assert by_name[name].causality == "input" and float(by_name[name].start) == 0.0
    assert [float(by_name[n].start) for n in ["q0", "q1", "q2", "qm1", "qm2"]] == [0.5, 0.3, 0.9, 0.3, 0.9]
    for name in ["l0", "m0", "J0", "k_b", "rho1", "rho2", "l1", "l2", "EI1", "EI2", "Jm1", "Jm2", "km1", "km2"]:
        assert by_name[name].causality == "parameter", name
    assert md.modelExchange is not None and md.numberOfContinuousStates == 20
    assert md.coSimulation.canHandleVariableCommunicationStepSize and md.coSimulation.canGetAndSetFMUstate
    assert md.coSimulation.canSerializeFMUstate and md.coSimulation.canNotUseMemoryManagementFunctions
    assert all(v.description for v in md.modelVariables)
    assert md.defaultExperiment.stopTime == "10.0" or float(md.defaultExperiment.stopTime) == 10.0


def test_free_motion_conserves_energy(plant_fmu):
    r = simulate(plant_fmu, stop_time=10.0, step=1e-2, tolerance=1e-10, start_values=DEFLECTED)
    e = r["energy"]
    drift = np.max(np.abs(e - e[0])) / e[0]
    print(f"10 s free motion at tolerance 1e-10: E0 = {e[0]:.6f} J, max relative drift {drift:.2e}")
    assert e[0] > 1.0 and np.all(np.isfinite(e))
    assert drift <= 1e-7


def test_co_simulation_equals_model_exchange_with_cvode(plant_fmu):
    """CS (Dormand-Prince, tolerance 1e-10) against the ME FMU under FMPy's CVode.

    At rtol 1e-10 CVode's own global error dominates the velocities of the stiff link
    modes (a few 1e-6 over 2 s, while CS at 1e-10 and 1e-12 agree to 2e-8); tightening
    CVode to 1e-12 brings it onto the CS trajectory, which shows whose error it is.
    """
    cs = simulate(plant_fmu, stop_time=2.0, step=1e-2, tolerance=1e-10, start_values=DEFLECTED, inputs=TORQUES)
    assert np.max(np.abs(cs["q0"] - cs["q0"][0])) > 0.1  # the torques really move the robot
    diffs = {}
    for rtol in (1e-10, 1e-12):
        me = simulate(
            plant_fmu,
            stop_time=2.0,
            step=1e-2,
            tolerance=rtol,
            start_values=DEFLECTED,
            inputs=TORQUES,
            fmi_type="ModelExchange",
            solver="CVode",
        )
        assert np.allclose(cs["time"], me["time"])
        diffs[rtol] = [max(np.max(np.abs(cs[n] - me[n])) for n in names) for names in (STATES[:10], STATES[10:])]
    print(
        f"max |CS(1e-10) - ME(CVode)| over 2 s, positions / velocities: rtol 1e-10: {diffs[1e-10][0]:.2e} / "
        f"{diffs[1e-10][1]:.2e}; rtol 1e-12: {diffs[1e-12][0]:.2e} / {diffs[1e-12][1]:.2e}"
    )
    assert diffs[1e-10][0] <= 1e-6 and diffs[1e-10][1] <= 1e-5
    assert max(diffs[1e-12]) <= 1e-6


def test_constant_torques_power_balance(plant_fmu):
    from scipy.integrate import simpson

    r = simulate(plant_fmu, stop_time=2.0, step=1e-3, tolerance=1e-10, start_values=DEFLECTED, inputs=TORQUES)
    power = (
        (TORQUES["tau0"] + TORQUES["d0"]) * r["q0_dot"]
        + (TORQUES["tau_m1"] + TORQUES["d1"]) * r["qm1_dot"]
        + (TORQUES["tau_m2"] + TORQUES["d2"]) * r["qm2_dot"]
    )
    work = simpson(power, x=r["time"])
    de = r["energy"][-1] - r["energy"][0]
    print(f"2 s constant torques: dE = {de:.9f} J, work = {work:.9f} J")
    assert abs(work) > 1.0
    assert abs(de - work) <= 1e-6 * abs(work)


def test_communication_step_does_not_change_the_trajectory(plant_fmu):
    coarse = simulate(plant_fmu, stop_time=2.0, step=1e-2, start_values=DEFLECTED, inputs=TORQUES)
    fine = simulate(plant_fmu, stop_time=2.0, step=1e-3, start_values=DEFLECTED, inputs=TORQUES)
    fine = fine[::10]
    assert np.allclose(coarse["time"], fine["time"])
    diff = max(np.max(np.abs(coarse[n] - fine[n])) for n in STATES)
    print(f"max |10 ms - 1 ms| at the default tolerance (1e-8) over 2 s = {diff:.2e}")
    assert diff <= 1e-5


def test_paper_rk4_option(plant_fmu):
    """integrator = RK4 (rk4_step = 0.01 s, the paper's method).

    With 10 ms communication steps each step is one paper RK4 step, which is stable for the
    221 rad/s mode but dissipates it (docs/PAPER.md); with 1 ms steps each is a single
    1 ms RK4 step, close to Dormand-Prince.
    """
    energy = {}
    for integrator in (1, 2):
        r = simulate(plant_fmu, stop_time=5.0, step=1e-2, start_values={**DEFLECTED, "integrator": integrator})
        energy[integrator] = (r["energy"][-1] - r["energy"][0]) / r["energy"][0]
    print(f"relative energy change in 5 s at 10 ms steps: DormandPrince45 {energy[1]:.2e}, RK4 {energy[2]:.2e}")
    assert energy[2] < -1e-3 and abs(energy[1]) < 1e-6
    rk4 = simulate(plant_fmu, stop_time=1.0, step=1e-3, start_values={**DEFLECTED, "integrator": 2})
    dp = simulate(plant_fmu, stop_time=1.0, step=1e-3, start_values=DEFLECTED)
    diff = max(np.max(np.abs(rk4[n] - dp[n])) for n in STATES)
    assert 0 < diff <= 1e-3


def test_two_instances_are_independent_and_identical(plant_fmu):
    a, b = Slave(plant_fmu, "a").init(DEFLECTED), Slave(plant_fmu, "b").init(DEFLECTED)
    c = Slave(plant_fmu, "c").init({"delta21": 0.05})
    for i in range(200):
        for s in (a, c, b):
            s.set({"tau0": 1.0})
            s.fmu.doStep(i * 1e-3, 1e-3)
    ya, yb, yc = a.get(STATES), b.get(STATES), c.get(STATES)
    assert np.array_equal(ya, yb)
    assert not np.allclose(ya, yc)
    for s in (a, b, c):
        s.free()


def test_reset_and_rerun_is_identical(plant_fmu):
    s = Slave(plant_fmu).init(DEFLECTED)
    first = s.run(0.0, 0.5, 1e-3)
    s.fmu.reset()
    s.init(DEFLECTED)
    assert np.array_equal(first, s.run(0.0, 0.5, 1e-3))
    s.free()


def test_fmu_state_rollback_and_serialisation_are_bit_identical(plant_fmu):
    s = Slave(plant_fmu).init(DEFLECTED)
    s.run(0.0, 0.3, 1e-3)
    state = s.fmu.getFMUstate()
    blob = s.fmu.serializeFMUstate(state)
    reference = s.run(0.3, 0.6, 1e-3)
    s.fmu.setFMUstate(state)
    assert np.array_equal(reference, s.run(0.3, 0.6, 1e-3))
    other = Slave(plant_fmu, "other").init()
    restored = other.fmu.deSerializeFMUstate(blob)
    other.fmu.setFMUstate(restored)
    assert np.array_equal(reference, other.run(0.3, 0.6, 1e-3))
    for x in (s, other):
        x.free()


@pytest.mark.parametrize("name,value", [("tau0", float("nan")), ("d1", float("inf")), ("tau_m2", float("-inf"))])
def test_non_finite_input_is_an_error(plant_fmu, capsys, name, value):
    s = Slave(plant_fmu).init()
    with pytest.raises(FMICallException) as e:
        s.set({name: value})
    assert e.value.status == 3
    assert name in capsys.readouterr().out


@pytest.mark.parametrize(
    "name,value,bound",
    [("k_b", -1.0, "> 0"), ("EI2", 0.0, "> 0"), ("rtol", -1e-6, ">= 1e-14"), ("rk4_step", 0.0, "> 0")],
)
def test_a_parameter_out_of_its_bounds_is_refused_naming_it(plant_fmu, capsys, name, value, bound):
    """The bounds are declared in the variable's row (and the XML's min): fmi2SetReal
    refuses the value, naming the variable and the bound."""
    s = Slave(plant_fmu)
    s.fmu.setupExperiment(startTime=0.0)
    with pytest.raises(FMICallException) as e:
        s.set({name: value})
    assert e.value.status == 3
    assert f"out of bounds for `{name}`: it must be {bound}" in capsys.readouterr().out
    declared = {v.name: v for v in read_model_description(plant_fmu).modelVariables}[name]
    assert declared.min is not None and float(declared.min) > value


def test_the_tolerance_of_setup_experiment_is_checked_at_initialisation(plant_fmu, capsys):
    """fmi2SetupExperiment's tolerance overrides rtol: below the integrator's least rtol it
    fails fmi2ExitInitializationMode, naming it."""
    s = Slave(plant_fmu)
    s.fmu.setupExperiment(tolerance=1e-16, startTime=0.0)
    s.fmu.enterInitializationMode()
    with pytest.raises(FMICallException) as e:
        s.fmu.exitInitializationMode()
    assert e.value.status == 3
    assert "rtol (or fmi2SetupExperiment's tolerance)" in capsys.readouterr().out


@pytest.mark.parametrize("t,h", [(0.0, 0.0), (0.0, -1e-3), (0.0, float("nan")), (0.5, 1e-3), (float("nan"), 1e-3)])
def test_bad_step_is_an_error(plant_fmu, capsys, t, h):
    s = Slave(plant_fmu).init()
    with pytest.raises(FMICallException) as e:
        s.fmu.doStep(t, h)
    assert e.value.status == 3
    assert capsys.readouterr().out.strip() != ""


def test_divergence_is_discarded_naming_the_variable(plant_fmu, capsys):
    s = Slave(plant_fmu).init()
    s.set({"tau_m2": 1e7})
    status, t = None, 0.0
    for _ in range(1000):
        try:
            s.fmu.doStep(t, 1e-2)
            t += 1e-2
        except FMICallException as e:
            status = e.status
            break
    assert status in (2, 3), "a 1e7 N.m motor torque must drive the model out of its domain"
    out = capsys.readouterr().out
    assert any(n in out for n in ["delta2", "delta1", "q_b"]), out
    assert s.fmu.getBooleanStatus(fmi2Terminated)
    assert np.all(np.isfinite(s.get(STATES)))  # the last valid state, never NaN


def test_shared_object_exports_only_the_fmi2_and_fmi3_functions(plant_fmu, tmp_path):
    import shutil
    import zipfile

    assert shutil.which("nm"), "nm (binutils) is needed; .ci/run installs it"
    with zipfile.ZipFile(plant_fmu) as z:
        so = z.extract("binaries/linux64/FlexibleSpaceRobot.so", tmp_path)
    out = subprocess.run(["nm", "-D", "--defined-only", so], capture_output=True, text=True, check=True).stdout
    symbols = [line.split()[-1] for line in out.splitlines() if line.strip()]
    assert [s for s in symbols if not s.startswith(("fmi2", "fmi3"))] == []
    assert len(symbols) == 44 + 75  # every FMI 2.0 and FMI 3.0 function, CS and ME
