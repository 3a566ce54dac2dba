"""The closed loop as an SSP 1.0 system, dist/FlexibleSpaceRobot_IFSM.ssp (written by
`cargo run --release -p packaging`, packaging/src/ssp/mod.rs), run by FMPy and ecospy.

What is compared, and why the tolerances are what they are:

- The archive: SystemStructure.ssd and resources/paper.ssv validate against the SSP 1.0
  XSDs shipped with FMPy (fmpy/ssp/schema, checked with xmlschema; FMPy's own reader
  validates both again with lxml). Its connections are exactly the by-name wiring of the
  two FMUs' model descriptions (the rule of spacerobot.cosim), and paper.ssv holds every
  parameter of both FMUs at its start value.

- Our master (spacerobot.cosim) exchanges before stepping: the torque applied over
  [t_k, t_k+1] is computed from the plant state at t_k. Both SSP importers step every FMU
  first and copy outputs to inputs afterwards (FMPy: fmpy/ssp/simulation.py, simulate_ssp;
  ecos: simulation::step, a Jacobi scheme), so the plant integrates [t_k, t_k+1] with
  the torque the controller computed from the state at t_k-1: a one-step (1 ms) delay of
  the measurement. FMPy in addition starts every connector at 0.0, so its controller is
  initialised, and takes its first step, on an all-zero plant state, and the plant's first
  step gets zero torque; ecos transfers the initial outputs during initialisation. The
  controller copes with the zeros (its LQR designs use the design configuration, not the
  inputs, and its hybrid trajectory is re-anchored on the plant's state as soon as it sees
  it: docs/CONTROLLER.md), so both differ from our master by the delay alone.

  To show that the difference to our master IS that coupling, `jacobi()` below repeats
  it in a plain FMPy loop (start from zeros like FMPy, or from the initial outputs like
  ecos), with the importers' own clock, t accumulated step by step: the native engine's
  Jacobi coupling (t_k = k h, tests/test_engine.py) differs from it in the last digits
  (docs/INTEROP.md), more than the importers are checked to, so this emulation stays theirs. FMPy's SSP
  run and ecos (from the .ssp and from a structure built in code) each reproduce their
  emulation to 1e-12 rad (bit for bit: docs/INTEROP.md, "Coupling").

- Against our master (paper scenario: IFSM, 1 ms, 10 s): max |q_i - q_i,master| over
  0-10 s is the effect of the delay alone, for FMPy and for ecos; with the paper's law,
  FMPy's zero start added a start-up kick far larger. Tolerance: 3x the ecos
  figures first measured (DELAY_TOLERANCE). Physically the measure is the paper's tracking
  level: both SSP loops still track, max |q_i - q_d,i| for t >= 5.6 s stays below
  0.0199 rad, and the late error differs from the master's by at most LATE_TOLERANCE.
  The figures (`pytest tests/test_ssp.py -s` prints them): docs/INTEROP.md, "Coupling"
  and "Per importer".

- Parameter bindings: FMPy (0.3.32) reads and validates the .ssv but simulate_ssp never
  applies ssd:ParameterBindings; its `parameter_set` argument is applied only to names
  prefixed with the component ("plant.k_b"), so the .ssv's bare names are ignored too.
  ecos applies the bound set at init(parameter_set="paper") - Real, Integer and Boolean
  values - but registers no Enumeration variables, so `mode`, `trajectory` and
  `integrator` are not applied (it logs "No variable named 'mode' of type int"), and it
  refuses a whole archive whose .ssv holds an ssv:Enumeration value (hence the writer's
  ssv:Integer for Enumerations) or whose .ssd uses other namespace prefixes than
  ssd/ssc/ssv (it matches prefixed names, not namespaces). Changing k_b from 500 to
  300 N/m moves q2 by several times the delay tolerance (asserted > 3x; docs/INTEROP.md,
  "ecospy"), so "applied" and "ignored" are told apart clearly.

- ecos extracts every .ssp into $TMPDIR/ecos_ssp_<uuid> and never removes it (0.7.2,
  also after free()); the tests point TMPDIR at a pytest tmp directory. ecos logs each
  parameter it cannot apply as a warning on stdout; the tests set its level to "err"
  except where that warning is the evidence.
"""

import shutil
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
import xmlschema
from conftest import DIST
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd, read_ssv
from spacerobot.cosim import Master, wiring

try:
    from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure, SimulationListener
except OSError as e:  # its libecosc.so links libtbb.so.12
    raise ImportError(f"ecospy cannot load its library ({e}): on Debian, apt-get install libtbb12") from e

SSP = DIST / "FlexibleSpaceRobot_IFSM.ssp"
SSV = "resources/paper.ssv"
SCHEMA = Path(sys.modules["fmpy"].__file__).parent / "ssp" / "schema"
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
STOP, STEP = 10.0, 1e-3
N = round(STOP / STEP)  # communication steps
SHORT = 2000  # steps of the (FMPy-only) parameter runs, 2 s
Q = ["q0", "q1", "q2"]
THRESHOLD = 0.0199  # rad, the paper's tracking level
LATE = 5.6  # s, the paper's IFSM system convergence time
EXACT = 1e-12  # rad: an importer against our emulation of its coupling (bit for bit: docs/INTEROP.md)
# 3x the max |q_i - q_i,master| over 0-10 s first measured for ecos, the one-step delay's effect (the
# figures, then and now: docs/INTEROP.md, "Coupling").
DELAY_TOLERANCE = np.array([6.6e-4, 6.2e-4, 1.3e-3]) * 3  # rad
# rad: 3x the max |late error - master's late error| first measured (docs/INTEROP.md, "Coupling")
LATE_TOLERANCE = 1.3e-3
PAPER_KB, CHANGED_KB = 500.0, 300.0  # N/m
ISM = 3  # item value of Mode.ISM


# ------------------------------------------------------------------ fixtures and helpers


@pytest.fixture(scope="module")
def ssp() -> str:
    if not SSP.exists():
        pytest.fail(f"{SSP} is missing: run `make fmus` (cargo run --release -p packaging) first")
    return str(SSP)


@pytest.fixture(scope="module")
def ecos_tmp(tmp_path_factory):
    """TMPDIR for ecos (it leaves one extracted copy of each .ssp there) and quiet logs."""
    tmp = tmp_path_factory.mktemp("ecos")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("TMPDIR", str(tmp))
        EcosLib.set_log_level("err")
        yield tmp


def master_run(plant_fmu, controller_fmu, **plant_start):
    with Master(plant_fmu, controller_fmu, quiet=True) as m:
        r = m.run(
            stop_time=STOP,
            step=STEP,
            record=Q + ["qd0", "qd1", "qd2", "tau0"],
            start_values={"plant": plant_start} if plant_start else None,
        )
    assert r.outcome.ok, r.outcome
    return r


@pytest.fixture(scope="module")
def master(plant_fmu, controller_fmu):
    return master_run(plant_fmu, controller_fmu)


@pytest.fixture(scope="module")
def links(plant_fmu, controller_fmu):
    return wiring(plant_fmu, controller_fmu)


def jacobi(plant_fmu, controller_fmu, links, steps, zero_start, start=None, tmp=None):
    """The SSP importers' coupling in a plain FMPy loop: step both FMUs, then copy every
    output to the input of the same name. `zero_start`: every connector starts at 0.0
    (FMPy's simulate_ssp); otherwise at the outputs after initialisation (ecos).
    `start`: {role: {name: value}} set before initialisation. Returns {name: array} of
    the plant outputs and controller outputs after each step (t_1 .. t_steps)."""
    paths = {"plant": plant_fmu, "controller": controller_fmu}
    fmus, dirs = {}, []
    try:
        for role, path in paths.items():
            md = read_model_description(path)
            unzip = extract(path, unzipdir=None if tmp is None else str(tmp / f"jacobi_{role}"))
            dirs.append(unzip)
            fmu = FMU2Slave(
                guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=role
            )
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            vrs = {v.name: (v.valueReference, v.type) for v in md.modelVariables}
            for name, value in (start or {}).get(role, {}).items():
                vr, ty = vrs[name]
                (fmu.setReal if ty == "Real" else fmu.setInteger)([vr], [value])
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            fmus[role] = (fmu, vrs)
        outs = {role: [n for a, _, n in links if a == role] for role in paths}
        ins = {role: [n for _, b, n in links if b == role] for role in paths}
        vr = lambda role, names: [fmus[role][1][n][0] for n in names]  # noqa: E731
        value = {}  # connector value by variable name (names are unique across the loop)
        for role in paths:
            got = [0.0] * len(outs[role]) if zero_start else fmus[role][0].getReal(vr(role, outs[role]))
            value.update(zip(outs[role], got))
        rec = {n: np.empty(steps) for role in paths for n in outs[role]}
        t = 0.0
        for k in range(steps):
            for role in paths:  # the .ssd's component order, as FMPy steps them
                fmu = fmus[role][0]
                fmu.setReal(vr(role, ins[role]), [value[n] for n in ins[role]])
                fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
                new = fmu.getReal(vr(role, outs[role]))
                for n, x in zip(outs[role], new):
                    rec[n][k] = x
            for role in paths:  # copy after all steps
                value.update((n, rec[n][k]) for n in outs[role])
            t += STEP  # accumulated, as FMPy and ecos do
        return rec
    finally:
        for fmu, _ in fmus.values():
            fmu.terminate()
            fmu.freeInstance()
        for d in dirs:
            shutil.rmtree(d, ignore_errors=True)


def fmpy_ssp(path, steps, **kw):
    """simulate_ssp, as {connector name: values after each step (t_1 .. t_steps)}. Its row
    k is labelled with the step's start time t_k but holds the outputs at t_k+1."""
    r = simulate_ssp(path, stop_time=steps * STEP, step_size=STEP, **kw)
    assert len(r) >= steps
    np.testing.assert_allclose(r["time"][:steps], np.arange(steps) * STEP, atol=1e-9)
    return {name.split(".", 1)[1]: r[name][:steps] for name in r.dtype.names if name != "time"}


def ecos_run(sim, parameter_set="paper", names=Q):
    """Steps an EcosSimulation through the scenario; {name: values at t_0 .. t_N} of the
    plant variables `names`, read by a listener after every step."""
    rows = []
    ids = [f"plant::{n}" for n in names]

    class Recorder(SimulationListener):
        def post(self, info):
            rows.append([info.time] + [sim.get_real(i) for i in ids])

    try:
        sim.add_listener("recorder", Recorder())
        assert sim.init(parameter_set=parameter_set)
        rows.append([sim.get_time()] + [sim.get_real(i) for i in ids])
        sim.step(N)
        sim.terminate()
    finally:
        sim.free()
    a = np.array(rows)
    a = a[np.argsort(a[:, 0], kind="stable")]  # the t_0 row was appended last
    np.testing.assert_allclose(a[:, 0], np.arange(N + 1) * STEP, atol=1e-9)
    return {n: a[:, 1 + i] for i, n in enumerate(names)}


def deviation(q, master, first=0):
    """max |q_i - q_i,master| on the master's grid from step `first` on."""
    return np.array([np.max(np.abs(q[n] - master[n][first : first + len(q[n])])) for n in Q])


def late_error(q, master, first=0):
    """max |q_i - q_d,i| for t >= 5.6 s (q_d recorded by our master on the same grid)."""
    t = master.time[first : first + len(q["q0"])]
    late = t >= LATE
    return np.array([np.max(np.abs(q[n] - master[f"qd{i}"][first : first + len(q[n])])[late]) for i, n in enumerate(Q)])


def master_late_error(master):
    return late_error({n: master[n] for n in Q}, master)


def rewrite_ssv(src, dst, change):
    """A copy of the .ssp `src` at `dst` whose paper.ssv has `change` = {name: (element,
    value)} applied (element e.g. "Real", "Integer", "Enumeration")."""
    for prefix, uri in NS.items():
        ET.register_namespace(prefix, uri)  # keep the prefixes: ecos matches them literally
    with zipfile.ZipFile(src) as z:
        files = {i.filename: z.read(i.filename) for i in z.infolist()}
    root = ET.fromstring(files[SSV])
    for p in root.iterfind("ssv:Parameters/ssv:Parameter", NS):
        name = p.get("name")
        if name in change:
            element, value = change[name]
            p.clear()
            p.set("name", name)
            ET.SubElement(p, f"{{{NS['ssv']}}}{element}", value=str(value))
    files[SSV] = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
    with zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in files.items():
            z.writestr(name, data)
    return str(dst)


# ------------------------------------------------------------------ the archive


def test_archive_validates_against_the_ssp_xsds(ssp):
    with zipfile.ZipFile(ssp) as z:
        assert sorted(z.namelist()) == sorted(
            ["SystemStructure.ssd", SSV, "resources/FlexibleSpaceRobot.fmu", "resources/IfsmController.fmu"]
        )
        for name, xsd in (
            ("SystemStructure.ssd", "SystemStructureDescription.xsd"),
            (SSV, "SystemStructureParameterValues.xsd"),
        ):
            errors = list(xmlschema.XMLSchema(str(SCHEMA / xsd)).iter_errors(z.read(name).decode()))
            assert errors == [], f"{name}: {errors[:3]}"
        # A file that breaks the schema is caught (the check is not vacuous).
        broken = z.read("SystemStructure.ssd").decode().replace('kind="output"', 'kind="outlet"', 1)
        assert list(xmlschema.XMLSchema(str(SCHEMA / "SystemStructureDescription.xsd")).iter_errors(broken))
    read_ssd(ssp)  # FMPy validates the .ssd and every bound .ssv again (lxml)


def test_archive_wires_by_name_and_holds_the_paper_parameters(ssp, tmp_path):
    with zipfile.ZipFile(ssp) as z:
        z.extractall(tmp_path)
    fmus = {
        "plant": str(tmp_path / "resources/FlexibleSpaceRobot.fmu"),
        "controller": str(tmp_path / "resources/IfsmController.fmu"),
    }
    for role, path in fmus.items():  # the FMUs inside are the ones in dist/
        assert Path(path).read_bytes() == (DIST / Path(path).name).read_bytes(), role
    root = ET.parse(tmp_path / "SystemStructure.ssd").getroot()
    assert root.get("version") == "1.0"
    components = root.findall("ssd:System/ssd:Elements/ssd:Component", NS)
    assert [(c.get("name"), c.get("source")) for c in components] == [
        ("plant", "resources/FlexibleSpaceRobot.fmu"),
        ("controller", "resources/IfsmController.fmu"),
    ]
    connections = [
        (c.get("startElement"), c.get("endElement"), c.get("startConnector"))
        for c in root.iterfind("ssd:System/ssd:Connections/ssd:Connection", NS)
    ]
    assert all(
        c.get("startConnector") == c.get("endConnector")
        for c in root.iterfind("ssd:System/ssd:Connections/ssd:Connection", NS)
    )
    expected = wiring(fmus["plant"], fmus["controller"])
    assert sorted(connections) == sorted(expected) and len(connections) == 23
    for c in components:
        kinds = {k.get("name"): k.get("kind") for k in c.iterfind("ssd:Connectors/ssd:Connector", NS)}
        role = c.get("name")
        wired = {n: "output" for a, _, n in expected if a == role} | {n: "input" for _, b, n in expected if b == role}
        assert kinds == wired, role
        assert [b.get("source") for b in c.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NS)] == [SSV]
    # paper.ssv: every parameter of both FMUs, at its start value.
    values = {p.name: (p.type, p.value) for p in read_ssv(str(tmp_path / SSV)).parameters}
    expected_values = {}
    for path in fmus.values():
        for v in read_model_description(path).modelVariables:
            if v.causality == "parameter":
                assert v.name not in expected_values, f"{v.name} in both FMUs"
                expected_values[v.name] = v
    assert set(values) == set(expected_values)
    for name, v in expected_values.items():
        ty, text = values[name]
        if v.type == "Real":
            assert ty == "Real" and float(text) == float(v.start), name
        elif v.type in ("Integer", "Enumeration"):
            assert ty == "Integer" and int(text) == int(v.start), name
        else:
            assert ty == "Boolean" and text == str(v.start).lower(), name
    mode = expected_values["mode"]
    assert {i.name: int(i.value) for i in mode.declaredType.items}["IFSM"] == int(values["mode"][1])


# ------------------------------------------------------------------ FMPy


@pytest.fixture(scope="module")
def fmpy_result(ssp):
    return fmpy_ssp(ssp, N)


def test_fmpy_runs_the_ssp_with_a_one_step_delay(fmpy_result, master, links, plant_fmu, controller_fmu, tmp_path):
    emulated = jacobi(plant_fmu, controller_fmu, links, N, zero_start=True, tmp=tmp_path)
    for name in emulated:  # FMPy's SSP loop is exactly the delayed coupling with zero start
        np.testing.assert_allclose(fmpy_result[name], emulated[name], rtol=0, atol=EXACT, err_msg=name)
    # The start-up: the controller's first output and step see the all-zero connectors. Its
    # LQR design does not depend on them (the design configuration), and the hybrid
    # trajectory started on the zero state is re-anchored on the plant's as soon as the
    # controller sees it: no torque kick, and only the one-step delay is left.
    assert max(float(np.max(np.abs(fmpy_result[n]))) for n in ("tau0", "tau_m1", "tau_m2")) < 200.0  # N.m
    dev = deviation(fmpy_result, master, first=1)
    late = late_error(fmpy_result, master, first=1)
    print(f"FMPy simulate_ssp: max |dq| vs master {dev} rad, late error {late} (master {master_late_error(master)})")
    assert np.all(dev <= DELAY_TOLERANCE), dev
    assert np.all(late < THRESHOLD), late  # still tracks at the paper's level
    assert np.all(np.abs(late - master_late_error(master)) <= LATE_TOLERANCE), late


def test_fmpy_does_not_apply_the_parameter_bindings(ssp, fmpy_result, links, plant_fmu, controller_fmu, tmp_path):
    changed = rewrite_ssv(ssp, tmp_path / "changed.ssp", {"k_b": ("Real", CHANGED_KB), "mode": ("Integer", ISM)})
    assert read_ssv(changed, SSV).parameters  # FMPy reads (and validates) the changed set ...
    # ... but neither the binding nor the same set passed as `parameter_set` (bare names)
    # changes anything: the result is the paper's, bit for bit.
    ignored = fmpy_ssp(changed, SHORT, parameter_set=read_ssv(changed, SSV))
    for n in Q:
        np.testing.assert_array_equal(ignored[n], fmpy_result[n][:SHORT], err_msg=n)
    # With the names made hierarchical (the SSP name of a component's parameter seen from
    # the system), FMPy sets them before initialisation.
    owner = {
        v.name: role
        for role, path in (("plant", plant_fmu), ("controller", controller_fmu))
        for v in read_model_description(path).modelVariables
        if v.causality == "parameter"
    }
    hierarchical = ParameterSet(
        name="paper",
        parameters=[
            Parameter(name=f"{owner[p.name]}.{p.name}", type=p.type, value=p.value)
            for p in read_ssv(changed, SSV).parameters
        ],
    )
    applied = fmpy_ssp(changed, SHORT, parameter_set=hierarchical)
    emulated = jacobi(
        plant_fmu,
        controller_fmu,
        links,
        SHORT,
        zero_start=True,
        tmp=tmp_path,
        start={"plant": {"k_b": CHANGED_KB}, "controller": {"mode": ISM}},
    )
    for n in Q:
        np.testing.assert_allclose(applied[n], emulated[n], rtol=0, atol=EXACT, err_msg=n)
    assert max(np.max(np.abs(applied[n] - fmpy_result[n][:SHORT])) for n in Q) > 1e-3


# ------------------------------------------------------------------ ecos (ecospy)


@pytest.fixture(scope="module")
def ecos_result(ssp, ecos_tmp):
    return ecos_run(EcosSimulation(ssp_path=ssp, step_size=STEP))


def test_ecos_runs_the_ssp_with_a_one_step_delay(ecos_result, master, links, plant_fmu, controller_fmu, tmp_path):
    emulated = jacobi(plant_fmu, controller_fmu, links, N, zero_start=False, tmp=tmp_path)
    for n in Q:  # ecos is the delayed coupling started from the initial outputs
        np.testing.assert_allclose(ecos_result[n][1:], emulated[n], rtol=0, atol=EXACT, err_msg=n)
        assert ecos_result[n][0] == master[n][0]
    dev = deviation(ecos_result, master)
    late = late_error(ecos_result, master)
    print(f"ecos: max |dq| vs master {dev} rad, late error {late} rad")
    assert np.all(dev <= DELAY_TOLERANCE), dev
    assert np.all(dev > 0)  # the delay is there
    assert np.all(late < THRESHOLD), late
    assert np.all(np.abs(late - master_late_error(master)) <= LATE_TOLERANCE), late


def test_ecos_applies_the_ssv_except_enumerations(
    ssp, ecos_tmp, ecos_result, plant_fmu, controller_fmu, master, tmp_path, capfd
):
    changed = rewrite_ssv(ssp, tmp_path / "changed.ssp", {"k_b": ("Real", CHANGED_KB), "mode": ("Integer", ISM)})
    EcosLib.set_log_level("warn")
    capfd.readouterr()
    try:
        sim = EcosSimulation(ssp_path=changed, step_size=STEP)
        with pytest.raises(Exception, match="No int property controller::mode"):
            sim.get_integer("controller::mode")  # Enumerations are not registered ...
        q = ecos_run(sim)
    finally:
        EcosLib.set_log_level("err")
    log = capfd.readouterr().out
    assert "No variable named 'mode' of type int registered for instance 'controller'" in log  # ... nor set
    # k_b = 300 N/m was applied, mode = ISM was not: the run is our master's with k_b = 300
    # and mode IFSM, up to the delay.
    changed_master = master_run(plant_fmu, controller_fmu, k_b=CHANGED_KB)
    dev = deviation(q, changed_master)
    assert np.all(dev <= DELAY_TOLERANCE), dev
    assert np.max(deviation(q, master) / DELAY_TOLERANCE) > 3  # and not the paper's k_b
    # Without a parameter set the FMUs keep their defaults: the paper's run, bit for bit.
    default = ecos_run(EcosSimulation(ssp_path=changed, step_size=STEP), parameter_set=None)
    for n in Q:
        np.testing.assert_array_equal(default[n], ecos_result[n], err_msg=n)


def test_ecos_refuses_valid_variants_the_writer_avoids(ssp, ecos_tmp, tmp_path):
    """Why the writer puts Enumerations as ssv:Integer and keeps the ssd/ssc/ssv prefixes:
    an ssv:Enumeration value, or the same .ssd with another namespace prefix, is valid
    SSP 1.0 but makes ecos 0.7.2 refuse the archive."""
    enum = rewrite_ssv(ssp, tmp_path / "enum.ssp", {"mode": ("Enumeration", "IFSM")})
    prefix = tmp_path / "prefix.ssp"
    with zipfile.ZipFile(ssp) as z, zipfile.ZipFile(prefix, "w") as out:
        for name in z.namelist():
            data = z.read(name)
            if name == "SystemStructure.ssd":
                data = data.decode().replace("ssd:", "d:").replace("xmlns:ssd=", "xmlns:d=").encode()
            out.writestr(name, data)
    for path, name, xsd in (
        (enum, SSV, "SystemStructureParameterValues.xsd"),
        (prefix, "SystemStructure.ssd", "SystemStructureDescription.xsd"),
    ):
        with zipfile.ZipFile(path) as z:
            assert list(xmlschema.XMLSchema(str(SCHEMA / xsd)).iter_errors(z.read(name).decode())) == [], path
    read_ssd(str(prefix))  # FMPy reads by namespace
    with pytest.raises(Exception, match="Unknown XML node in ssv:Parameter"):
        EcosSimulation(ssp_path=enum, step_size=STEP)
    with pytest.raises(Exception, match="Unsupported SSP version"):
        EcosSimulation(ssp_path=str(prefix), step_size=STEP)


def test_ecos_leaves_its_ssp_extraction_in_tmpdir(ecos_result, ecos_tmp):
    left = [p.name for p in ecos_tmp.iterdir() if p.name.startswith("ecos_ssp_")]
    assert left, "ecos now cleans up: drop the TMPDIR redirection"


def test_ecos_structure_wired_in_code(plant_fmu, controller_fmu, links, ecos_tmp, ecos_result, master):
    structure = EcosSimulationStructure()
    structure.add_model("plant", plant_fmu)
    structure.add_model("controller", controller_fmu)
    for a, b, name in links:
        structure.make_real_connection(f"{a}::{name}", f"{b}::{name}")
    q = ecos_run(EcosSimulation(structure=structure, step_size=STEP), parameter_set=None)
    for n in Q:  # the same coupling as ecos from the .ssp
        np.testing.assert_allclose(q[n], ecos_result[n], rtol=0, atol=EXACT, err_msg=n)
    dev = deviation(q, master)
    assert np.all(dev <= DELAY_TOLERANCE) and np.all(dev > 0), dev
    assert np.all(late_error(q, master) < THRESHOLD)
