"""Robustness of both FMUs through FMPy: physical faults, FMU state, many instances, an independent checker.

1. A diverging closed loop (IFSM_NV) and integrator trouble end in fmi2Discard/fmi2Error with a log line
   naming the cause, fmi2Terminated, and never a NaN among the outputs returned before.
2. FMU state: get/set, serialise into another instance and into another process continue bit-identically;
   truncated, corrupted, foreign and future-version blobs are rejected with fmi2Error and a log line, and
   the instance survives (fmi2Reset). Reset and re-initialisation reproduce a run exactly.
3. 64 instances of each FMU (the controller in 64 closed loops) stepped in 64 threads from one extracted
   directory give the same results as the same runs done one after the other.
4. fmutool -check (fmu-manipulation-toolbox, tests/requirements.txt) passes on both FMUs.

The closed loops are driven by `Loop` (below): FMPy's FMU2Slave instances, wired as spacerobot.cosim's
Master wires them, so that these tests check the FMUs through FMPy's importer and can reach both instances
between steps; one test checks that it and the Master (the native engine) record bit-identical runs.
"""

import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Terminated
from spacerobot.cosim import ROLES, STATUS_LABELS, Master
from spacerobot.plant import DEFLECTED, Slave

TESTS = Path(__file__).resolve().parent
H = 1e-3  # communication step [s]
TAU = {"tau0": 3.0, "tau_m1": -0.4, "tau_m2": 0.25, "d1": 0.05}  # plant inputs for the plant-alone runs
N_THREADS = 64


@pytest.fixture(scope="module")
def master(plant_fmu, controller_fmu):
    with Master(plant_fmu, controller_fmu, quiet=True) as m:
        yield m


# ------------------------------------------------------------------ helpers


def outputs_of(slave):
    return [v.name for v in slave.md.modelVariables if v.causality == "output"]


def set_typed(slave, values):
    """Start values / parameters / inputs by name, typed from the model description."""
    by_name = {v.name: v for v in slave.md.modelVariables}
    for name, value in values.items():
        v = by_name[name]
        if v.type == "Real":
            slave.fmu.setReal([v.valueReference], [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            slave.fmu.setInteger([v.valueReference], [int(value)])
        elif v.type == "Boolean":
            slave.fmu.setBoolean([v.valueReference], [bool(value)])
        else:
            raise TypeError(f"{name}: {v.type}")


def release(slave, terminate=True):
    """fmi2Terminate (unless the instance is in a state that forbids it) and fmi2FreeInstance."""
    if terminate:
        slave.fmu.terminate()
    slave.fmu.freeInstance()


def trajectory(slave, k0, n, h=H, names=None):
    """Every output at the communication points k0..k0+n (t_k = k h, the same floats in every run)."""
    vrs = [slave.vr[x] for x in (names or outputs_of(slave))]
    rows = [slave.fmu.getReal(vrs)]
    for k in range(k0, k0 + n):
        slave.fmu.doStep(k * h, h)
        rows.append(slave.fmu.getReal(vrs))
    return np.array(rows)


def slave(master, role, name, start=None):
    """An initialised instance from the Master's extracted FMU (no further extraction to clean up)."""
    model = master.models[role]
    return Slave(model.path, name, unzipdir=model.unzipdir).init(start)


def plant_alone(master, name="plant", start=None):
    return slave(master, "plant", name, {**DEFLECTED, **TAU, **(start or {})})


class Loop:
    """Plant and controller FMU2Slave instances wired like cosim.Master.run (from its extracted FMUs and
    wiring). Each communication point t_k = k h: read the plant outputs -> set the controller inputs ->
    read the controller outputs -> set the plant inputs -> record every output of both -> doStep the
    plant, then the controller. Initialisation exchanges once in initialisation mode, as the Master."""

    def __init__(self, master, plant_start=None, controller_start=None, names=ROLES):
        self.start = {"plant": plant_start or {}, "controller": controller_start or {}}
        self.s = {r: Slave(master.models[r].path, n, unzipdir=master.models[r].unzipdir) for r, n in zip(ROLES, names)}
        self.p, self.c = self.s["plant"], self.s["controller"]
        pc = [n for src, _, n in master.wired if src == "plant"]
        cp = [n for src, _, n in master.wired if src == "controller"]
        self.p_out, self.c_in = [self.p.vr[n] for n in pc], [self.c.vr[n] for n in pc]
        self.c_out, self.p_in = [self.c.vr[n] for n in cp], [self.p.vr[n] for n in cp]
        self.names = {r: outputs_of(s) for r, s in self.s.items()}
        self.rec = {r: [s.vr[n] for n in self.names[r]] for r, s in self.s.items()}
        self.failed = None  # role whose doStep raised

    @property
    def columns(self):
        return [f"{r}.{n}" for r in ROLES for n in self.names[r]]

    def init(self, stop_time=None):
        for r, s in self.s.items():
            s.fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
            set_typed(s, self.start[r])
        for s in self.s.values():
            s.fmu.enterInitializationMode()
        self.exchange()
        for s in self.s.values():
            s.fmu.exitInitializationMode()
        return self

    def exchange(self):
        self.c.fmu.setReal(self.c_in, self.p.fmu.getReal(self.p_out))
        self.p.fmu.setReal(self.p_in, self.c.fmu.getReal(self.c_out))

    def outputs(self):
        return self.p.fmu.getReal(self.rec["plant"]) + self.c.fmu.getReal(self.rec["controller"])

    def run(self, k0, n, h=H, rows=None):
        """Records the points k0..k0+n into `rows` (a list, kept if a step raises) and returns them."""
        rows = [] if rows is None else rows
        for k in range(k0, k0 + n + 1):
            self.exchange()
            rows.append(self.outputs())
            if k == k0 + n:
                break
            for r in ROLES:
                self.failed = r
                self.s[r].fmu.doStep(k * h, h)
            self.failed = None
        return np.array(rows)

    def get_states(self):
        return {r: s.fmu.getFMUstate() for r, s in self.s.items()}

    def set_states(self, states):
        for r, s in self.s.items():
            s.fmu.setFMUstate(states[r])

    def serialise(self):
        return {r: s.fmu.serializeFMUstate(s.fmu.getFMUstate()) for r, s in self.s.items()}

    def deserialise(self, blobs):
        for r, s in self.s.items():
            s.fmu.setFMUstate(s.fmu.deSerializeFMUstate(blobs[r]))

    def reset(self):
        for s in self.s.values():
            s.fmu.reset()

    def free(self, terminate=True):
        for s in self.s.values():
            release(s, terminate)


def log_lines(capsys, label):
    """Lines FMPy's default logger printed with `label` (DISCARD, ERROR...) since the last call."""
    return [line for line in capsys.readouterr().out.splitlines() if line.startswith(f"[{label}]")]


def note(capsys, text):
    """Prints past capsys, which would swallow it: shown under `pytest -s`, silent otherwise."""
    if capsys.request.config.getoption("capture") == "no":
        with capsys.disabled():
            print(text)


def run_child(snippet, **values):
    """Runs `snippet` (formatted with repr'd `values`) in a fresh Python process with tests/ on the path."""
    code = f"import sys\nsys.path.insert(0, {str(TESTS)!r})\n" + snippet.format(
        **{k: repr(v) for k, v in values.items()}
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stdout + done.stderr
    return np.load(values["out"])


# ------------------------------------------------------------------ 1. physical faults


def test_diverging_closed_loop_is_discarded_by_the_plant_naming_the_variable(master, capsys):
    """IFSM_NV (no vibration suppression) drives a link mode out of the beam model's domain
    (delta12 at 0.148 s at the tuned gains; delta21 at 0.19 s at the paper's)."""
    loop = Loop(master, controller_start={"mode": 2}).init(stop_time=10.0)
    rows = []
    with pytest.raises(FMICallException) as e:
        loop.run(0, 10_000, H, rows)
    k_fail = len(rows) - 1
    status = STATUS_LABELS[e.value.status]
    lines = log_lines(capsys, status.upper())
    note(
        capsys,
        f"IFSM_NV: fmi2{status.capitalize()} from the {loop.failed} at step {k_fail} (t = {k_fail * H:.3f} s): {lines}",
    )
    assert loop.failed == "plant" and e.value.function == "fmi2DoStep" and status in ("discard", "error")
    assert 0 < k_fail < 10_000
    assert len(lines) == 1 and "fmi2DoStep" in lines[0]
    variable = master.models["plant"].variable_in(lines[0])
    assert variable in ("delta11", "delta12", "delta21", "delta22"), lines[0]
    assert f"{variable} = " in lines[0] and "exceeds the link length" in lines[0]
    assert loop.p.fmu.getBooleanStatus(fmi2Terminated)
    # Every output of both FMUs returned up to the failing step is finite, and after the failed step
    # the plant still returns the last valid values (those of the communication point it started from).
    data = np.array(rows)
    assert data.shape == (k_fail + 1, len(loop.columns)) and np.all(np.isfinite(data))
    n_plant = len(loop.names["plant"])
    after = np.array(loop.outputs())
    assert np.all(np.isfinite(after)) and np.array_equal(after[:n_plant], data[-1, :n_plant])
    loop.free(terminate=True)  # fmi2Terminate is allowed after fmi2Discard (stepFailed)

    # cosim.Master reports the same step and variable, and recorded the very same values.
    r = master.run(stop_time=10.0, step=H, start_values={"controller": {"mode": 2}}, record=loop.columns)
    assert (r.outcome.status, r.outcome.fmu, r.outcome.variable) == (status, "plant", variable), r.outcome
    assert r.outcome.time == pytest.approx(k_fail * H) and r.steps == k_fail
    assert np.array_equal(np.column_stack([r[c] for c in loop.columns]), data)


INTEGRATOR = {
    # name: (start values, communication step, what the log line must say)
    "tau_m2=1e7,rtol=1e-14": ({"tau_m2": 1e7, "rtol": 1e-14}, 1e-2, "exceeds the link length"),
    "tau_m2=1e7,atol=1e-300": ({"tau_m2": 1e7, "atol": 1e-300}, 1e-2, "integration from t = 0 s failed"),
    "tau_m2=1e7,one 10 s step": ({"tau_m2": 1e7}, 10.0, "outside the small-deflection beam model"),
}


@pytest.mark.parametrize("start,h,says", INTEGRATOR.values(), ids=INTEGRATOR.keys())
def test_integrator_trouble_is_a_discard_with_a_message_never_nan(master, capsys, start, h, says):
    s = slave(master, "plant", "plant", start)  # no stop time
    names = outputs_of(s)
    rows, status = [s.get(names)], None
    for k in range(1000):
        t = k * h
        try:
            s.fmu.doStep(t, h)
        except FMICallException as e:
            status = STATUS_LABELS[e.status]
            break
        rows.append(s.get(names))
    lines = log_lines(capsys, (status or "none").upper())
    note(capsys, f"{start}, h = {h:g} s: {status} at t = {t:g} s: {lines}")
    assert status in ("discard", "error"), "the step must fail"
    assert len(lines) == 1 and says in lines[0], lines
    assert s.fmu.getBooleanStatus(fmi2Terminated)
    assert np.all(np.isfinite(rows)) and np.array_equal(s.get(names), rows[-1])
    # A further step is refused (the instance is terminated), with a log line.
    with pytest.raises(FMICallException) as e:
        s.fmu.doStep(t, h)
    assert e.value.status == 3 and log_lines(capsys, "ERROR")
    release(s, terminate=False)  # in the Error state only fmi2Reset / fmi2FreeInstance are allowed


# ------------------------------------------------------------------ 2. FMU state


def check_blob(blob, model_identifier, guid):
    """The serialised form starts with a magic, a format version and the model identity."""
    assert blob[:8] == b"RSFMI2ST", blob[:16]
    assert int.from_bytes(blob[8:12], "little") == 1  # format version
    assert model_identifier.encode() in blob[:64] and guid.encode() in blob[:128]


PLANT_CHILD = """
import numpy as np
from fmpy import extract
from spacerobot.plant import Slave
from test_robustness import trajectory
s = Slave({fmu}, "child", unzipdir=extract({fmu}, {unzipdir})).init()
with open({blob}, "rb") as f:
    s.fmu.setFMUstate(s.fmu.deSerializeFMUstate(f.read()))
np.save({out}, trajectory(s, {k0}, {n}))
"""


def test_plant_state_get_set_serialise_and_another_process_are_bit_identical(master, tmp_path):
    k0, n = 300, 300
    uninterrupted = plant_alone(master, "uninterrupted")
    full = trajectory(uninterrupted, 0, k0 + n)
    release(uninterrupted)
    s = plant_alone(master, "a")
    assert np.array_equal(trajectory(s, 0, k0), full[: k0 + 1])
    state = s.fmu.getFMUstate()
    blob = s.fmu.serializeFMUstate(state)
    check_blob(blob, s.md.coSimulation.modelIdentifier, s.md.guid)
    reference = trajectory(s, k0, n)
    assert np.array_equal(reference, full[k0:])  # taking a state does not disturb the run
    # Rollback; the inputs are part of the state: changed after the snapshot, they are restored.
    s.fmu.setFMUstate(state)
    s.set({"tau0": -7.0, "d1": 1.0})
    s.fmu.setFMUstate(state)
    assert np.array_equal(trajectory(s, k0, n), reference)
    s.fmu.setFMUstate(state)  # twice: the state is not consumed
    assert np.array_equal(trajectory(s, k0, n), reference)
    # Another instance (a different start configuration, the state replaces all of it).
    other = slave(master, "plant", "b", {"delta11": -0.02})
    restored = other.fmu.deSerializeFMUstate(blob)
    assert other.fmu.serializeFMUstate(restored) == blob
    other.fmu.setFMUstate(restored)
    assert np.array_equal(trajectory(other, k0, n), reference)
    for x, st in ((s, state), (other, restored)):
        x.fmu.freeFMUstate(st)
        release(x)
    # Another process.
    path = tmp_path / "plant.state"
    path.write_bytes(blob)
    child = run_child(
        PLANT_CHILD,
        fmu=master.models["plant"].path,
        unzipdir=str(tmp_path / "child"),
        blob=str(path),
        out=str(tmp_path / "plant.npy"),
        k0=k0,
        n=n,
    )
    assert np.array_equal(child, reference)
    print(
        f"plant: serialised state {len(blob)} bytes; {n} steps after it bit-identical in place, in another "
        f"instance and in another process"
    )


LOOP_CHILD = """
import numpy as np
from spacerobot.cosim import Master
from test_robustness import Loop
with Master({plant}, {controller}, quiet=True) as m:
    loop = Loop(m, names=("child-plant", "child-controller")).init()
    loop.deserialise({{r: open(p, "rb").read() for r, p in {blobs}.items()}})
    np.save({out}, loop.run({k0}, {n}))
    loop.free()
"""


def test_controller_state_in_the_closed_loop_is_bit_identical_everywhere(master, tmp_path):
    """Both FMUs of a running IFSM loop: get/set, another pair of instances, another process."""
    k0, n = 300, 300
    full = Loop(master, names=("u-plant", "u-controller")).init()
    reference_full = full.run(0, k0 + n)
    full.free()
    loop = Loop(master).init()
    assert np.array_equal(loop.run(0, k0), reference_full[: k0 + 1])
    states = loop.get_states()
    blobs = {r: loop.s[r].fmu.serializeFMUstate(states[r]) for r in ROLES}
    for r in ROLES:
        check_blob(blobs[r], loop.s[r].md.coSimulation.modelIdentifier, loop.s[r].md.guid)
    reference = loop.run(k0, n)
    assert np.array_equal(reference, reference_full[k0:])
    loop.set_states(states)
    assert np.array_equal(loop.run(k0, n), reference)
    # Another pair, started differently (ISM, another plant configuration): the states replace that.
    other = Loop(master, plant_start=DEFLECTED, controller_start={"mode": 3}, names=("p2", "c2")).init()
    other.run(0, 10)
    other.deserialise(blobs)
    assert np.array_equal(other.run(k0, n), reference)
    for x in (loop, other):
        x.free()
    paths = {}
    for r in ROLES:
        paths[r] = str(tmp_path / f"{r}.state")
        Path(paths[r]).write_bytes(blobs[r])
    child = run_child(
        LOOP_CHILD,
        plant=master.models["plant"].path,
        controller=master.models["controller"].path,
        blobs=paths,
        out=str(tmp_path / "loop.npy"),
        k0=k0,
        n=n,
    )
    assert np.array_equal(child, reference)
    print(
        f"closed loop: serialised states {len(blobs['plant'])} bytes (plant), {len(blobs['controller'])} bytes "
        f"(controller); {n} steps after them bit-identical in place, in another pair and in another process"
    )


@pytest.fixture(scope="module")
def blobs(master):
    """A serialised state of each FMU, taken in a running closed loop."""
    loop = Loop(master, plant_start=DEFLECTED).init()
    loop.run(0, 50)
    out = loop.serialise()
    loop.free()
    return out


def flip_middle(b):
    i = len(b) // 2
    return b[:i] + bytes([b[i] ^ 0x01]) + b[i + 1 :]


BAD_BLOBS = {
    # kind: (the bad blob from this FMU's and the other FMU's good blob, what the log line must say)
    "truncated": (lambda own, foreign: own[:-1], "truncated"),
    "half": (lambda own, foreign: own[: len(own) // 2], "truncated"),
    "corrupted": (lambda own, foreign: flip_middle(own), "checksum"),
    "foreign": (lambda own, foreign: foreign, "belongs to model"),
    "future version": (lambda own, foreign: own[:8] + (2).to_bytes(4, "little") + own[12:], "format version 2"),
}


@pytest.mark.parametrize("kind", BAD_BLOBS)
@pytest.mark.parametrize("role", ROLES)
def test_a_bad_serialised_state_is_an_error_and_the_instance_survives(master, blobs, capsys, role, kind):
    other = {"plant": "controller", "controller": "plant"}[role]
    make, says = BAD_BLOBS[kind]
    bad = make(blobs[role], blobs[other])
    fresh = slave(master, role, "fresh")
    reference = trajectory(fresh, 0, 50)
    release(fresh)
    s = slave(master, role, role)
    trajectory(s, 0, 20)
    capsys.readouterr()
    with pytest.raises(FMICallException) as e:
        s.fmu.deSerializeFMUstate(bad)
    lines = log_lines(capsys, "ERROR")
    note(capsys, f"{role}, {kind} blob ({len(bad)} of {len(blobs[role])} bytes): {lines}")
    assert e.value.status == 3 and e.value.function == "fmi2DeSerializeFMUstate"
    assert len(lines) == 1 and "fmi2DeSerializeFMUstate" in lines[0] and says in lines[0], lines
    # The instance survives: fmi2Reset, initialise, the same run as a fresh instance; the good blob loads.
    s.fmu.reset()
    s.init()
    assert np.array_equal(trajectory(s, 0, 50), reference)
    s.fmu.setFMUstate(s.fmu.deSerializeFMUstate(blobs[role]))
    assert log_lines(capsys, "ERROR") == []
    release(s)


@pytest.mark.parametrize("then", ["stepFailed", "error"])
def test_rollback_after_a_failed_step_continues_as_if_it_never_happened(master, capsys, then):
    """A master's retry: fmi2SetFMUstate after fmi2Discard (state stepFailed), or after an illegal call
    made it fmi2Error (the spec allows restoring a state taken before), then a milder input."""
    s = plant_alone(master)
    trajectory(s, 0, 100)
    state = s.fmu.getFMUstate()
    reference = trajectory(s, 100, 200)
    s.fmu.setFMUstate(state)
    s.set({"tau_m2": 1e7})
    with pytest.raises(FMICallException) as e:
        s.fmu.doStep(100 * H, 10 * H)
    assert e.value.status == 2 and s.fmu.getBooleanStatus(fmi2Terminated)
    if then == "error":
        with pytest.raises(FMICallException) as e:
            s.fmu.doStep(100 * H, H)  # illegal in stepFailed
        assert e.value.status == 3
    assert log_lines(capsys, "DISCARD")
    s.fmu.setFMUstate(state)
    assert not s.fmu.getBooleanStatus(fmi2Terminated)
    assert np.array_equal(trajectory(s, 100, 200), reference)
    release(s)


def test_reset_and_reinitialise_reproduce_the_run_for_both_fmus(master):
    loop = Loop(master, plant_start=DEFLECTED, controller_start={"mode": 3}).init()
    first = loop.run(0, 300)
    loop.reset()
    loop.init()
    assert np.array_equal(loop.run(0, 300), first)
    loop.free()
    fresh = Loop(master, plant_start=DEFLECTED, controller_start={"mode": 3}, names=("p2", "c2")).init()
    assert np.array_equal(fresh.run(0, 300), first)
    fresh.free()


# ------------------------------------------------------------------ 3. many instances in threads


def threaded_and_serial(job, n=N_THREADS):
    """job(i, ready) for i < n: in n threads, where ready() holds each thread until all n have
    instantiated and initialised (so n instances exist at once), then one by one (ready() returns at
    once). Returns (threaded results, serial results, wall times, the most threads stepping at once)."""
    barrier = threading.Barrier(n, timeout=120)
    spans = [[None, None] for _ in range(n)]

    def guarded(i):
        def ready():
            barrier.wait()
            spans[i][0] = time.perf_counter()

        try:
            result = job(i, ready)
        except BaseException:
            barrier.abort()
            raise
        spans[i][1] = time.perf_counter()
        return result

    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=n) as pool:
        threaded = list(pool.map(guarded, range(n)))
    t1 = time.perf_counter()
    serial = [job(i, lambda: None) for i in range(n)]
    t2 = time.perf_counter()
    events = sorted([(a, 1) for a, _ in spans] + [(b, -1) for _, b in spans])
    concurrent = int(max(np.cumsum([d for _, d in events])))
    return threaded, serial, (t1 - t0, t2 - t1), concurrent


def check_same(threaded, serial, concurrent):
    for i, (a, b) in enumerate(zip(threaded, serial)):
        assert a.shape == b.shape and np.all(np.isfinite(a)), i
        assert np.array_equal(a, b), f"instance {i}: max |threaded - serial| = {np.max(np.abs(a - b)):.3e}"
    assert len({a.tobytes() for a in serial}) == len(serial)  # the start values really differ
    assert concurrent >= 8, f"only {concurrent} threads stepped at the same time"


def test_64_plant_instances_in_64_threads_equal_serial_runs(master):
    def job(i, ready):
        s = plant_alone(master, f"plant{i}", {"delta11": 0.0005 * i, "tau0": 0.05 * i})
        ready()
        tr = trajectory(s, 0, 500)
        release(s)
        return tr

    threaded, serial, (wt, ws), concurrent = threaded_and_serial(job)
    print(
        f"{N_THREADS} plant instances x 500 steps: threads {wt:.2f} s, serial {ws:.2f} s; "
        f"at most {concurrent} threads stepping at the same time"
    )
    check_same(threaded, serial, concurrent)


def test_64_closed_loops_in_64_threads_equal_serial_runs(master):
    def job(i, ready):
        loop = Loop(
            master, plant_start={"delta11": 0.0005 * i, "q0": 0.5 + 0.002 * i}, names=(f"plant{i}", f"controller{i}")
        ).init()
        ready()
        rows = loop.run(0, 300)
        loop.free()
        return rows

    threaded, serial, (wt, ws), concurrent = threaded_and_serial(job)
    print(
        f"{N_THREADS} closed loops (plant + controller) x 300 steps: threads {wt:.2f} s, serial {ws:.2f} s; "
        f"at most {concurrent} loops stepping at the same time"
    )
    check_same(threaded, serial, concurrent)


# ------------------------------------------------------------------ 4. an independent checker


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
def test_fmutool_check_passes(request, which):
    """fmu-manipulation-toolbox's `fmutool -check`: XSD conformity and FMI-2 semantic checks. It exits
    non-zero (ExitCode.CHECK_FAILED) when a check finds errors and logs them as `ERROR | ...` lines."""
    fmu = request.getfixturevalue(which)
    fmutool = Path(sys.executable).with_name("fmutool")
    if not fmutool.exists():
        pytest.fail(f"{fmutool} is missing: pip install -r tests/requirements.txt (fmu-manipulation-toolbox)")
    done = subprocess.run([str(fmutool), "-input", fmu, "-check"], capture_output=True, text=True, timeout=120)
    out = done.stdout + done.stderr
    print(out)
    assert done.returncode == 0, out
    assert not [line for line in out.splitlines() if line.lstrip().startswith(("ERROR", "CRITICAL", "WARNING"))], out
    assert "compliant with FMI-2.0" in out and "No semantic error against the FMI-2 standard" in out, out
