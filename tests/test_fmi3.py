"""The FMI 3.0 FMUs (dist/fmi3/) through FMPy's FMI 3.0 bindings (fmpy.fmi3): valid, the
same interface as the FMI 2.0 ones, the same numbers in Co-Simulation and Model Exchange,
FMU states, 64 threads, and misuse answered with fmi3Error and a message.

Both versions ship the same shared object (it exports the fmi2* and fmi3* functions), so
the paper's closed loop through either API gives the same numbers to the last bit; the
issue's bound is 1e-9 rad.
"""

import ctypes
import threading

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

DISCARD, ERROR = 2, 3
STOP, STEP = 10.0, 1e-3


def variables(path):
    return {v.name: v for v in read_model_description(path).modelVariables}


@pytest.fixture(scope="module")
def pairs(plant_fmu, controller_fmu, plant_fmu3, controller_fmu3):
    return {"2.0": (plant_fmu, controller_fmu), "3.0": (plant_fmu3, controller_fmu3)}


def test_both_fmi3_fmus_validate(plant_fmu3, controller_fmu3):
    for path in (plant_fmu3, controller_fmu3):
        assert validate_fmu(path) == [], path
        md = read_model_description(path)
        assert md.fmiVersion == "3.0" and md.coSimulation is not None
    assert read_model_description(plant_fmu3).modelExchange is not None
    assert read_model_description(controller_fmu3).modelExchange is None


TYPES = {"Real": "Float64", "Integer": "Int32", "Enumeration": "Enumeration", "Boolean": "Boolean"}


@pytest.mark.parametrize("role", [0, 1])
def test_the_interface_is_the_fmi2_one(pairs, role):
    """Names, types, causality, variability, start values, units and descriptions are the
    FMI 2.0 FMU's (the wire-by-name contract), plus FMI 3.0's independent variable."""
    old, new = variables(pairs["2.0"][role]), variables(pairs["3.0"][role])
    assert new.pop("time").causality == "independent"
    assert list(new) == list(old)
    for name, v in old.items():
        w = new[name]
        assert w.type == TYPES[v.type], name
        for attr in ("causality", "variability", "initial", "start", "min", "max", "description"):
            assert str(getattr(w, attr)) == str(getattr(v, attr)), (name, attr)
        # FMI 3.0: the unit is the declared type's (a Float64Type named after it).
        unit = w.declaredType.unit if w.type == "Float64" and w.declaredType else None
        assert unit == v.unit, name
    vrs = [v.valueReference for v in variables(pairs["3.0"][role]).values()]
    assert len(set(vrs)) == len(vrs), "FMI 3.0 value references are unique"


def instance(path, name):
    """An initialised co-simulation instance of either version, and its variables."""
    md = read_model_description(path)
    cls = FMU3Slave if md.fmiVersion == "3.0" else FMU2Slave
    fmu = cls(
        guid=md.guid,
        unzipDirectory=extract(path),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    fmu.instantiate()
    if md.fmiVersion == "3.0":
        fmu.enterInitializationMode(startTime=0.0, stopTime=STOP)
    else:
        fmu.setupExperiment(startTime=0.0, stopTime=STOP)
        fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    real = fmu.getFloat64 if md.fmiVersion == "3.0" else fmu.getReal
    set_real = fmu.setFloat64 if md.fmiVersion == "3.0" else fmu.setReal
    return fmu, {v.name: v.valueReference for v in md.modelVariables}, real, set_real


def closed_loop(plant_path, controller_path, stop=STOP):
    """The paper's loop (defaults: IFSM, 1 ms), wired by name, Gauss-Seidel from the plant:
    the plant's coordinates every 10 ms."""
    plant, pv, p_get, p_set = instance(plant_path, "plant")
    ctrl, cv, c_get, c_set = instance(controller_path, "controller")

    def wired(to, source):
        outputs = {n for n, v in variables(source).items() if v.causality == "output"}
        return [n for n, v in variables(to).items() if v.causality == "input" and n in outputs]

    c_inputs, p_inputs = wired(controller_path, plant_path), wired(plant_path, controller_path)
    from_plant = ([pv[n] for n in c_inputs], [cv[n] for n in c_inputs])
    to_plant = ([cv[n] for n in p_inputs], [pv[n] for n in p_inputs])
    recorded = [pv[n] for n in ("q_b", "q0", "q1", "q2", "qm1", "qm2")]
    rows = []
    n = round(stop / STEP)
    for k in range(n + 1):
        c_set(from_plant[1], p_get(from_plant[0]))
        p_set(to_plant[1], c_get(to_plant[0]))
        if k % 10 == 0:
            rows.append(p_get(recorded))
        if k < n:
            plant.doStep(k * STEP, STEP)
            ctrl.doStep(k * STEP, STEP)
    errors = c_get([cv[n] for n in ("e0", "e1", "e2")])
    for fmu in (plant, ctrl):
        fmu.terminate()
        fmu.freeInstance()
    return np.array(rows), np.array(errors)


def test_the_paper_loop_is_the_fmi2_one(pairs):
    (fmi2, _), (fmi3, errors) = closed_loop(*pairs["2.0"]), closed_loop(*pairs["3.0"])
    assert fmi3.shape == fmi2.shape == (round(STOP / STEP) // 10 + 1, 6)
    assert np.max(np.abs(fmi3 - fmi2)) <= 1e-9
    assert np.all(np.abs(errors) < 0.02), f"the loop tracks: e(10 s) = {errors}"


def test_model_exchange_with_cvode_is_the_fmi2_one(pairs):
    runs = [
        simulate_fmu(
            pairs[v][0],
            stop_time=1.0,
            output_interval=1e-2,
            fmi_type="ModelExchange",
            solver="CVode",
            relative_tolerance=1e-8,
            start_values={"tau_m1": 2.0, "tau0": 1.0},
            output=["q_b", "q1", "qm1", "delta11"],
        )
        for v in ("2.0", "3.0")
    ]
    for name in ("q_b", "q1", "qm1", "delta11"):
        assert np.max(np.abs(runs[0][name] - runs[1][name])) <= 1e-12, name
    assert runs[1]["q1"][-1] > 0.1


def test_fmu_state_round_trip(plant_fmu3):
    fmu, vr, get, set_real = instance(plant_fmu3, "state")
    set_real([vr["tau_m1"]], [3.0])
    for k in range(100):
        fmu.doStep(k * STEP, STEP)
    state = fmu.getFMUState()
    data = fmu.serializeFMUState(state)
    ahead = []
    for k in range(100, 200):
        fmu.doStep(k * STEP, STEP)
    ahead = get([vr["q1"], vr["qm1"], vr["time"]])
    restored = fmu.deserializeFMUState(data)
    fmu.setFMUState(restored)
    assert get([vr["time"]]) == [pytest.approx(0.1, abs=1e-12)]
    for k in range(100, 200):
        fmu.doStep(k * STEP, STEP)
    assert get([vr["q1"], vr["qm1"], vr["time"]]) == ahead
    fmu.freeFMUState(state)
    fmu.freeFMUState(restored)
    fmu.freeInstance()


def test_64_threads_give_the_same_numbers(plant_fmu3):
    md = read_model_description(plant_fmu3)
    directory = extract(plant_fmu3)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    results, errors = {}, []

    def run(k):
        try:
            fmu = FMU3Slave(
                guid=md.guid,
                unzipDirectory=directory,
                modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName=f"thread{k}",
            )
            fmu.instantiate()
            fmu.enterInitializationMode(startTime=0.0)
            fmu.exitInitializationMode()
            fmu.setFloat64([vr["tau_m1"]], [1.0 + k % 4])
            for i in range(200):
                fmu.doStep(i * STEP, STEP)
            results[k] = fmu.getFloat64([vr["q1"], vr["qm1"]])
            fmu.terminate()
            fmu.freeInstance()
        except Exception as e:  # reported below
            errors.append(repr(e))

    threads = [threading.Thread(target=run, args=(k,)) for k in range(64)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    for k in range(64):
        assert results[k] == results[k % 4], k
    assert len({tuple(results[k]) for k in range(4)}) == 4


class Logged:
    def __init__(self):
        self.lines = []

    def __call__(self, env, status, category, message):
        self.lines.append((status, message.decode()))


def test_misuse_is_fmi3_error_with_a_message(plant_fmu3):
    md = read_model_description(plant_fmu3)
    directory = extract(plant_fmu3)
    vr = {v.name: v.valueReference for v in md.modelVariables}

    def new(name, guid=md.guid, **kw):
        log = Logged()
        fmu = FMU3Slave(guid=guid, unzipDirectory=directory, modelIdentifier="FlexibleSpaceRobot", instanceName=name)
        return fmu, log, kw

    fmu, log, _ = new("token", guid="{00000000-0000-0000-0000-000000000000}")
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(logMessage=log)
    assert any("instantiationToken" in m for _, m in log.lines), log.lines
    fmu, log, _ = new("events")
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(eventModeUsed=True, logMessage=log)
    assert any("hasEventMode" in m for _, m in log.lines), log.lines

    fmu, log, _ = new("misuse")
    fmu.instantiate(logMessage=log)

    def refused(call, text):
        log.lines.clear()
        with pytest.raises(FMICallException) as e:
            call()
        assert e.value.status == ERROR
        assert any(text in m for s, m in log.lines if s == ERROR), log.lines
        fmu.reset()

    refused(lambda: fmu.doStep(0.0, STEP), "fmi3DoStep: illegal call sequence (state Instantiated)")
    refused(lambda: fmu.setFloat64([vr["time"]], [1.0]), "`time` is the independent variable")
    refused(lambda: fmu.setFloat64([vr["integrator"]], [1.0]), "is Enumeration (Int64), not Float64")
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    assert fmu.getFloat64([vr["time"]]) == [0.0]
    assert fmu.getInt64([vr["integrator"]]) == [1]
    refused(lambda: fmu.setInt64([vr["integrator"]], [1]), "in state StepMode: only inputs and tunable")
    refused(lambda: fmu.setInt64([vr["integrator"]], [99]), "99 is not an item of enumeration")
    for f, text in [
        (lambda: fmu.getFloat32([vr["q1"]]), "no Float32 variables: unknown value reference"),
        (lambda: fmu.enterStepMode(), "fmi3EnterStepMode: illegal call sequence (state StepMode)"),
        (lambda: fmu.enterEventMode(), "illegal call sequence"),
        (lambda: fmu.enterConfigurationMode(), "no structural parameters"),
        (lambda: fmu.getDirectionalDerivative([vr["q1"]], [vr["k_b"]], [1.0]), "with respect to k_b"),
        (lambda: fmu.getOutputDerivatives([vr["q1"]], [1]), "maxOutputDerivativeOrder"),
        (lambda: fmu.doStep(0.0, -1.0), "communicationStepSize -1 must be positive"),
        (lambda: fmu.doStep(0.5, STEP), "is not the FMU's current time"),
    ]:
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        refused(f, text)
    fmu.freeInstance()


def test_a_discarded_step_reports_terminate_simulation(plant_fmu3):
    """fmi3DoStep's output arguments (read through the raw C function: FMPy's wrapper
    raises on fmi3Discard): a step the plant cannot take is fmi3Discard with
    terminateSimulation and the last successful time; then only fmi3Terminate moves on."""
    fmu, vr, _, set_real = instance(plant_fmu3, "discard")
    set_real([vr["tau_m1"]], [1e12])
    raw = fmu.dll.fmi3DoStep
    raw.restype = ctypes.c_int
    raw.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_bool] + [ctypes.c_void_p] * 4
    flags = [ctypes.c_bool(True) for _ in range(3)]
    last = ctypes.c_double(-1.0)
    status = raw(fmu.component, 0.0, 0.01, True, *map(ctypes.byref, flags), ctypes.byref(last))
    assert status == DISCARD
    assert [f.value for f in flags] == [False, True, False] and last.value == 0.0
    fmu.terminate()
    with pytest.raises(FMICallException):
        fmu.doStep(0.0, 0.01)
    fmu.freeInstance()
