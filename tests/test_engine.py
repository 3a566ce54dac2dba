"""The native co-simulation engine (spacerobot._engine, the Rust crate cosim) against
FMPy, and its step-by-step API.

1. The paper's loop, and its failures, give the same numbers bit for bit on both engines
   (`Master(..., engine="native")`, the default, and `engine="fmpy"`), with every kind of
   signal: data the engine evaluates (constant, sine, table) and a Python callable.
2. The step-by-step API: init, step, get/set by name and type, FMU states saved and
   restored, the couplings (Gauss-Seidel from either FMU, Jacobi from the start values or
   from zero).
3. Bad requests are Python exceptions that say what was wrong; FMU failures are outcomes.
"""

import numpy as np
import pytest
from spacerobot.cosim import Master
from spacerobot.engine import FmuFailure, System
from spacerobot.signals import constant, sine, table

H = 1e-3


@pytest.fixture(scope="module")
def masters(plant_fmu, controller_fmu):
    with (
        Master(plant_fmu, controller_fmu, quiet=True) as n,
        Master(plant_fmu, controller_fmu, quiet=True, engine="fmpy") as f,
    ):
        yield n, f


def every_output(master):
    """`role.name` of every Real output of both FMUs."""
    return [
        f"{role}.{v.name}"
        for role, m in master.models.items()
        for v in m.md.modelVariables
        if v.causality == "output" and v.type == "Real"
    ]


SIGNALS = {
    "none": None,
    "d=5 constant": constant([5.0, 5.0, 5.0]),
    "d=5 sin(t)": sine([5.0, 5.0, 5.0]),
    "table linear": table([0.0, 2.0, 6.0], [[0.0, 1.0, -1.0], [4.0, -2.0, 0.5], [0.0, 0.0, 0.0]], "linear"),
    "table hold": table([0.0, 2.0], [[1.0, 1.0, 1.0], [-3.0, 0.0, 2.0]]),
    "callable": lambda t: (5.0 + t, -5.0, 1.0),
}


@pytest.mark.parametrize("disturbance", SIGNALS.values(), ids=SIGNALS.keys())
def test_the_papers_run_is_bit_identical_on_both_engines(masters, disturbance):
    native, fmpy = masters
    record = every_output(native) + ["plant.d0", "plant.d1", "plant.d2"]
    runs = [m.run(stop_time=10.0, step=H, record=record, disturbance=disturbance) for m in masters]
    for r in runs:
        assert r.outcome.ok, r.outcome
    assert runs[0].engine == "native" and runs[1].engine == "fmpy"
    assert runs[0].steps == runs[1].steps == 10_000
    for name in ["time", *record]:
        assert np.array_equal(runs[0][name], runs[1][name]), name


def test_a_diverging_run_ends_the_same_on_both_engines(masters):
    """IFSM_NV: the plant discards; same time, variable and recorded values."""
    record = ["q0", "q1", "q2", "delta11", "delta12", "delta21", "delta22", "tau_m1", "tau_m2"]
    runs = [m.run(stop_time=10.0, step=H, start_values={"controller": {"mode": 2}}, record=record) for m in masters]
    a, b = (r.outcome for r in runs)
    assert a.status == b.status == "discard" and a.fmu == b.fmu == "plant", (a, b)
    assert (a.time, a.variable, a.function, a.message) == (b.time, b.variable, b.function, b.message)
    assert runs[0].steps == runs[1].steps > 0
    assert [line.message for line in a.log] == [line.message for line in b.log]
    for name in ["time", *record]:
        assert np.array_equal(runs[0][name], runs[1][name]), name


def test_decimation_and_bounds_are_the_same_on_both_engines(masters):
    runs = [m.run(stop_time=2.0, step=H, record=["q_b", "tau0"], decimate=7, bounds={"q_b": 1e-4}) for m in masters]
    a, b = runs
    assert a.outcome.status == b.outcome.status == "bound" and a.outcome.variable == "q_b"
    assert a.outcome.time == b.outcome.time
    assert np.array_equal(a.time, b.time) and np.array_equal(a["q_b"], b["q_b"])
    full = masters[0].run(stop_time=0.1, step=H, record=["q0"], decimate=7)
    assert list(full.time) == pytest.approx([k * H for k in range(0, 100, 7)] + [0.1])


def test_a_run_past_its_wall_clock_limit_stops_as_a_timeout_on_both_engines(masters):
    """A limit far below the run's time: the status "timeout" at the first check after it, a
    message that names the limit, the points before it recorded; a usable master after it."""
    for m in masters:
        r = m.run(stop_time=10.0, step=H, record=["q0"], timeout=1e-6)
        o = r.outcome
        assert o.status == "timeout" and o.fmu is None, o
        assert "longer than its limit of 0.000 s" in o.message
        assert r.steps < 10_000 and len(r.time) == len(r["q0"]) and o.time == pytest.approx(len(r.time) * H)
        again = m.run(stop_time=0.1, step=H, record=["q0"], timeout=60.0)
        assert again.outcome.ok and len(again.time) == 101
        with pytest.raises(ValueError, match="timeout"):
            m.run(stop_time=0.1, step=H, timeout=0.0)


@pytest.fixture
def system(plant_fmu, controller_fmu):
    s = System([("plant", plant_fmu), ("controller", controller_fmu)])
    yield s
    s.terminate()


def test_step_by_step_reproduces_a_whole_run_and_restores_fmu_states(masters, system):
    whole = masters[0].run(stop_time=0.5, step=H, record=["q1", "tau_m2"])
    system.init(stop_time=0.5)
    q1, tau = [], []
    for k in range(500):
        system.exchange()
        q1.append(system.get("q1"))
        tau.append(system.get("tau_m2"))
        system.do_steps(H)
        if k == 200:
            saved, at = system.save_state(), system.time
    system.exchange()
    q1.append(system.get("q1"))
    tau.append(system.get("tau_m2"))
    assert np.array_equal(q1, whole["q1"]) and np.array_equal(tau, whole["tau_m2"])
    assert system.time == pytest.approx(0.5)
    system.restore_state(saved)
    assert system.time == at
    system.steps(500 - 201, H)
    system.exchange()
    assert system.get("q1") == whole["q1"][-1]
    system.free_state(saved)


def test_values_are_typed_from_the_model_description(system):
    system.init(stop_time=1.0, start_values={"controller": {"mode": "ISM"}})
    assert system.get("controller.mode") == 3
    assert isinstance(system.get("plant.q_b"), float)
    # A fixed parameter in Step Mode: the FMU refuses, and the error carries its log line.
    with pytest.raises(RuntimeError, match="fmi2SetInteger returned status error: .*mode"):
        system.set("controller.mode", 1)


@pytest.mark.parametrize(
    "coupling,first,connectors,q0_seen",
    [
        ("gauss-seidel", "plant", "start", "plant"),
        ("gauss-seidel", "controller", "start", "plant"),
        ("jacobi", None, "zero", 0.0),
        ("jacobi", None, "start", 0.5),
        ("jacobi", None, "outputs", 0.5),
    ],
)
def test_the_couplings_exchange_as_documented(system, coupling, first, connectors, q0_seen):
    """After init: Gauss-Seidel has exchanged once in Initialization Mode (the controller sees the
    plant's q0); Jacobi has not (the controller's q0 input is 0, or its start value 0.5). At the
    first point Jacobi exchanges only with connectors "outputs" (the outputs after initialisation)."""
    system.set_coupling(coupling, first=first, connectors=connectors)
    system.init(stop_time=1.0, start_values={"plant": {"q0": 0.3}})
    seen = system.get("controller.q0")
    assert seen == (0.3 if q0_seen == "plant" else q0_seen)
    system.exchange()
    assert system.get("controller.q0") == (0.3 if connectors == "outputs" or coupling != "jacobi" else q0_seen)
    system.steps(100, H)  # and it runs
    assert np.isfinite(system.get("tau_m1"))


def test_bad_requests_say_what_was_wrong(plant_fmu, controller_fmu, masters, system):
    native = masters[0]
    with pytest.raises(KeyError, match="no variable"):
        native.run(stop_time=0.01, step=H, start_values={"plant": {"no_such": 1.0}})
    with pytest.raises(KeyError, match="start_values keys"):
        native.run(stop_time=0.01, step=H, start_values={"robot": {}})
    with pytest.raises(ValueError, match='"NO_SUCH" is not one of its items'):
        native.run(stop_time=0.01, step=H, start_values={"controller": {"mode": "NO_SUCH"}})
    with pytest.raises(ValueError, match="not a value of its type Real"):
        native.run(stop_time=0.01, step=H, start_values={"controller": {"kc1": "fast"}})
    with pytest.raises(ValueError, match="not a multiple of step"):
        native.run(stop_time=0.0105, step=H)
    with pytest.raises(ValueError, match="2 values for 3 inputs"):
        native.run(stop_time=0.01, step=H, disturbance=constant([1.0, 2.0]))
    with pytest.raises(ValueError, match="engine must be one of"):
        Master(plant_fmu, controller_fmu, engine="ode45")
    with pytest.raises(ValueError, match="coupling"):
        system.set_coupling("parallel")
    with pytest.raises(ValueError, match="not initialised"):
        system.step(H)
    with pytest.raises(RuntimeError, match="test_engine.py: invalid Zip archive"):
        System([("plant", __file__)])


def test_a_failing_step_is_an_fmu_failure_that_names_the_cause(system):
    system.init(stop_time=10.0, start_values={"controller": {"mode": 2}})
    with pytest.raises(FmuFailure, match="discard in plant at t = .*delta"):
        system.steps(10_000, H)
    with pytest.raises(ValueError, match="failed"):
        system.step(H)
