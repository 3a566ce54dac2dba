"""The closed loop as ONE FMU: fmu-manipulation-toolbox 2.0's FMU Container, run by FMPy.

`fmucontainer` (or its Python API, `fmu_manipulation_toolbox.assembly.Assembly`) packs
dist/FlexibleSpaceRobot.fmu and dist/IfsmController.fmu into a Co-Simulation FMU whose
binary (`resources/linux64/container.so`, shipped precompiled in the toolbox wheel) loads
both and steps them on a fixed internal step. The description (a JSON file here; the CLI
also takes the same routing as CSV) is generated from the two model descriptions by the
rule of our master spacerobot.cosim: every output feeds the input of the other FMU with the
same name and type (20 states -> controller, tau0 tau_m1 tau_m2 -> plant). The plant must
be listed FIRST (see below). `fmpy.simulate_fmu` then simulates the container with a
communication step (`output_interval`) of 1 ms; the internal step is 1 ms too.

Coupling semantics, established here against plain-FMPy emulations that reproduce the
container BIT FOR BIT (on every recorded signal over 10 s; docs/INTEROP.md, "Coupling"):

- default ("parallel", also with `mt`): a Jacobi scheme. At each internal step both
  FMUs get the link buffers filled after the previous step, both doStep, then both
  outputs are read back. The controller's torque is evaluated lazily, after ITS previous
  doStep, so the plant's torque over [t_k, t_k+h] is tau(t_k, z_k, x(t_k - h)): a
  one-step delay of the measured state (time and hybrid-generator state are current).
  Our master has no delay (tau(t_k, z_k, x(t_k))). `mt` runs the two doSteps in threads
  and gives the identical result (bit for bit), slower here (thread hand-offs at 1 ms;
  docs/INTEROP.md, "fmucontainer").
- `sequential` with the plant first: Gauss-Seidel (plant steps, its outputs go to the
  controller, which then steps): the torque uses x(t_k), but the controller's hybrid
  generator integrates [t_k, t_k+h] with x(t_k+h) instead of x(t_k). No option of the
  container reproduces our master exactly.
- initialisation: the FMUs are initialised in the listed order and a loop is cut before
  the first one, whose inputs are the container's zero-initialised link buffers (not the
  FMU's start values). With the controller first it is initialised on zeros: its LQR
  designs use the design configuration (design_q0..2), not the inputs, and its hybrid
  trajectory is re-anchored on the plant's state at the first evaluation that sees it, so
  the run equals the plant-first container's bit for bit.

Tolerances (FMPy 0.3.32, toolbox 2.0, paper scenario: IFSM, 10 s, 1 ms; the measured
figures, which `pytest tests/test_fmucontainer.py -s` prints, are in docs/INTEROP.md,
"Coupling" and "fmucontainer"):
- container vs emulation: bit for bit; asserted <= 1e-12 (only the call sequence
  matters, the FMU binaries are the same).
- parallel container vs master: max |dq0|, |dq1|, |dq2| asserted > 1e-4 (the delay is
  real) and < DELAY_LIMIT (a margin over the one-step delay's effect). First nonzero
  difference at t = 2 ms (the first two plant steps use the same torques). Tracking error
  max_i |q_i - qd_i| for t >= 5.6 s: container and master both under the paper's
  0.0199 rad; asserted |diff| < 1e-3.
- sequential (plant first) vs master: max |dq| asserted < 5e-4 (a margin over the
  measured figure, which is below the parallel container's).
- parameters: with `auto_parameter` the container exposes every parameter of both FMUs
  as `<fmu id>.<name>` (`ifsmcontroller.mode` as an Integer, the enumeration's values
  1..4). mode = 3 (ISM) through the container changes q (asserted > 5e-3 rad), is
  reproduced bit for bit by the emulation with mode = 3 set on the bare controller, and
  differs from the master's ISM run by more than IFSM does (asserted < 1e-2 rad; ISM
  reacts more to the delay than IFSM).
- `fmpy validate`: one problem: the container copies the plant's state outputs with
  initial="exact" but lists every output in ModelStructure/InitialUnknowns (FMI 2.0.2
  Sec. 2.2.8 allows only initial="approx"/"calculated" there). A container that exposes
  no initial="exact" output validates cleanly; the states are then read from its local
  link variables (`flexiblespacerobot.q0`, ...), identical to the exposed outputs.
- the internal step is a fixed grid: communication steps of 2 ms give the 1 ms results
  exactly; a 0.5 ms communication step returns fmi2OK without advancing every other call.
"""

import json
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import fmu_manipulation_toolbox
import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu
from fmu_manipulation_toolbox.assembly import Assembly
from spacerobot.cosim import Master, wiring

STEP = 1e-3  # s: the paper's communication step, the container's internal step
STOP = 10.0  # s: the paper's scenario
LATE = 5.6  # s: the paper's IFSM system convergence time
THRESHOLD = 0.0199  # rad: the paper's tracking level
Q = ["q0", "q1", "q2"]
QD = ["qd0", "qd1", "qd2"]
TAU = ["tau0", "tau_m1", "tau_m2"]
RECORD = Q + QD + TAU
ISM = 3  # IfsmController's Mode enumeration: IFSM=1, IFSM_NV=2, ISM=3, ISM_NV=4
DELAY_LIMIT = 2.5e-3  # rad: the parallel container's max |dq| vs the master (see the module docstring)


# ---------------------------------------------------------------- helpers


def links(plant, controller):
    """Container links [from_fmu, port, to_fmu, port] of our master's wiring (cosim.wiring);
    FMUs are named by file name."""
    name = {"plant": Path(plant).name, "controller": Path(controller).name}
    return [[name[a], n, name[b], n] for a, b, n in wiring(plant, controller)]


def outputs_of(fmu, keep=lambda v: True):
    return [v.name for v in read_model_description(fmu).modelVariables if v.causality == "output" and keep(v)]


def description(plant, controller, name, order=("plant", "controller"), keep=lambda v: True, **options):
    """A JSON description: both FMUs in `order`, our master's links, every output (that `keep`
    accepts) exposed under its own name, the other inputs (d0.., ref_*) and every parameter
    exposed by the auto rules. `options`: mt, sequential, ..."""
    files = {"plant": plant, "controller": controller}
    return {
        "name": name,
        "step_size": STEP,
        "auto_link": False,  # the links are explicit: our master's (`links`)
        "auto_input": True,
        "auto_output": True,
        "auto_parameter": True,
        **options,
        "fmu": [Path(files[r]).name for r in order],
        "link": links(plant, controller),
        "output": [[Path(f).name, n, n] for f in (plant, controller) for n in outputs_of(f, keep)],
    }


def build(workdir: Path, desc: dict) -> Path:
    """Write the description next to the FMUs and build the container with the Python API."""
    json_file = workdir / Path(desc["name"]).with_suffix(".json").name
    json_file.write_text(json.dumps(desc, indent=1))
    Assembly(json_file.name, fmu_directory=workdir).make_fmu()
    return workdir / desc["name"]


def simulate(container, stop=STOP, output_interval=STEP, start_values=None, output=RECORD, **kw):
    """FMPy on the container. output_interval IS FMPy's communication step for CS."""
    r = simulate_fmu(
        str(container),
        stop_time=stop,
        output_interval=output_interval,
        start_values=start_values or {},
        output=output,
        **kw,
    )
    return {n: np.asarray(r[n]) for n in r.dtype.names}


def master(plant, controller, stop=STOP, controller_start=None):
    with Master(plant, controller, quiet=True) as m:
        r = m.run(stop_time=stop, step=STEP, record=RECORD, start_values={"controller": controller_start or {}})
    assert r.outcome.ok, str(r.outcome)
    return {"time": r.time, **{n: r[n] for n in RECORD}}


def _slave(path, name):
    md = read_model_description(path)
    fmu = FMU2Slave(
        guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name
    )
    fmu.instantiate()
    return md, fmu


def emulate(plant, controller, scheme, stop=STOP, h=STEP, controller_ints=None):
    """The container's coupling in a plain FMPy loop on the bare FMUs.

    scheme "jacobi" (the container's default): per step, set both FMUs' inputs from the buffers
    read after the previous step, doStep both, read both outputs into the buffers.
    scheme "gauss_seidel" (`sequential`, plant first): plant gets the torques, steps, its outputs
    go to the controller, which steps; then the torques are read.
    Initialisation as the container's (plant first): the controller's inputs get the plant's
    initial outputs before both exit initialisation.
    Records q at t_k, and the torques and qd the controller outputs at t_k."""
    mp, p = _slave(plant, "plant")
    mc, c = _slave(controller, "controller")
    try:
        vp = {v.name: v.valueReference for v in mp.modelVariables}
        vc = {v.name: v.valueReference for v in mc.modelVariables}
        wired = wiring(plant, controller)
        x_names = [n for a, _, n in wired if a == "plant"]
        u_names = [n for a, _, n in wired if a == "controller"]
        x_src, x_dst = [vp[n] for n in x_names], [vc[n] for n in x_names]
        u_src, u_dst = [vc[n] for n in u_names], [vp[n] for n in u_names]
        for name, value in (controller_ints or {}).items():
            c.setInteger([vc[name]], [value])
        for f in (p, c):
            f.setupExperiment(startTime=0.0)
            f.enterInitializationMode()
        x = p.getReal(x_src)
        c.setReal(x_dst, x)
        for f in (p, c):
            f.exitInitializationMode()
        u = c.getReal(u_src)
        n = int(round(stop / h))
        rec = {k: np.empty(n + 1) for k in ["time"] + RECORD}
        q_vr, qd_vr = [vp[k] for k in Q], [vc[k] for k in QD]
        for k in range(n + 1):
            t = k * h
            rec["time"][k] = t
            for name, value in zip(Q + QD + TAU, p.getReal(q_vr) + c.getReal(qd_vr) + list(u)):
                rec[name][k] = value
            if k == n:
                break
            p.setReal(u_dst, u)
            x = couple(scheme, p, c, t, h, x, x_src, x_dst)
            u = c.getReal(u_src)
        for f in (p, c):
            f.terminate()
    finally:
        for f in (p, c):
            f.freeInstance()
    return rec


def couple(scheme, p, c, t, h, x, x_src, x_dst):
    """One step of both FMUs (the plant's torques already set), the controller's inputs set
    from the plant's outputs `x` as the scheme says; the plant's outputs after the step.

    "jacobi": the controller gets the outputs read after the previous step, then both step;
    "gauss_seidel": the plant steps first and the controller gets its new outputs."""
    if scheme == "jacobi":
        c.setReal(x_dst, x)
        p.doStep(t, h)
        c.doStep(t, h)
        return p.getReal(x_src)
    if scheme == "gauss_seidel":
        p.doStep(t, h)
        x = p.getReal(x_src)
        c.setReal(x_dst, x)
        c.doStep(t, h)
        return x
    raise ValueError(scheme)


def diffs(a, b, names=Q):
    return [float(np.max(np.abs(np.asarray(a[n]) - np.asarray(b[n])))) for n in names]


def max_diff(a, b, names=Q):
    return max(diffs(a, b, names))


def late_error(r, after=LATE):
    late = np.asarray(r["time"]) >= after - 1e-9
    return max(float(np.max(np.abs(r[q][late] - r[qd][late]))) for q, qd in zip(Q, QD))


# ---------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def work(tmp_path_factory, plant_fmu, controller_fmu):
    """A directory with copies of the two FMUs (the container tool reads them from there)."""
    d = tmp_path_factory.mktemp("fmucontainer")
    shutil.copy(plant_fmu, d)
    shutil.copy(controller_fmu, d)
    return d


@pytest.fixture(scope="module")
def local(work, plant_fmu, controller_fmu):
    """The copied FMUs' paths (plant, controller)."""
    return str(work / Path(plant_fmu).name), str(work / Path(controller_fmu).name)


@pytest.fixture(scope="module")
def parallel(work, local):
    return build(work, description(*local, "Loop.fmu"))


@pytest.fixture(scope="module")
def parallel_run(parallel):
    return simulate(parallel)


@pytest.fixture(scope="module")
def master_run(plant_fmu, controller_fmu):
    return master(plant_fmu, controller_fmu)


# ---------------------------------------------------------------- tests


def test_the_toolboxs_auto_link_is_our_masters_wiring(work, local, parallel):
    """The toolbox's own by-name linking (auto_link) builds exactly the container of our
    master's 23 explicit links: the two rules agree on these FMUs."""
    assert len(links(*local)) == 23
    auto = description(*local, "LoopAuto.fmu")
    del auto["link"]
    auto["auto_link"] = True
    read = lambda fmu: zipfile.ZipFile(fmu).read("resources/container.txt")  # noqa: E731
    assert read(build(work, auto)) == read(parallel)


def test_container_layout_and_binary(parallel):
    """container.txt: not MT, not sequential, 1 ms; plant is FMU #0; the container's binary is the
    toolbox's precompiled linux64 container.so (nothing is compiled), the embedded FMUs unchanged."""
    with zipfile.ZipFile(parallel) as z:
        txt = z.read("resources/container.txt").decode()
        names = z.namelist()
        binary = z.read("binaries/linux64/Loop.so")
        embedded_md = z.read("resources/00/modelDescription.xml").decode()
    lines = [line for line in txt.splitlines() if not line.startswith("#")]
    assert lines[0].split() == ["0", "0", "0"]  # <MT> <Profiling> <Sequential>
    assert float(lines[1]) == STEP
    assert lines[3].startswith("FlexibleSpaceRobot.fmu")
    shipped = Path(fmu_manipulation_toolbox.__file__).parent / "resources" / "linux64" / "container.so"
    assert binary == shipped.read_bytes()
    assert [n for n in names if n.startswith("binaries/")] == ["binaries/linux64/Loop.so"]
    assert 'modelName="FlexibleSpaceRobot"' in embedded_md
    md = read_model_description(str(parallel))
    assert md.coSimulation is not None and md.modelExchange is None
    assert float(md.defaultExperiment.stepSize) == STEP
    kinds = {v.name: (v.causality, v.type) for v in md.modelVariables}
    assert kinds["ifsmcontroller.mode"] == ("parameter", "Integer")  # the enumeration, as Integer
    assert kinds["flexiblespacerobot.k_b"] == ("parameter", "Real")
    assert all(kinds[n] == ("input", "Real") for n in ("d0", "d1", "d2", "ref_q0"))
    assert all(kinds[n] == ("output", "Real") for n in Q + TAU)


def test_cli_builds_the_same_container_from_csv(work, local, parallel):
    """`fmucontainer -container loop.csv:0.001 -no-auto-link -auto-parameter` with the same routing
    as CSV writes the same container.txt as the Python API from JSON."""
    plant, controller = (Path(f).name for f in local)
    rows = ["rule;from_fmu;from_port;to_fmu;to_port", f"FMU;{plant};;;", f"FMU;{controller};;;"]
    rows += [f"LINK;{a};{b};{c};{d}" for a, b, c, d in links(*local)]
    rows += [f"OUTPUT;{f};{n};;{n}" for f in (plant, controller) for n in outputs_of(str(work / f))]
    (work / "LoopCsv.csv").write_text("\n".join(rows) + "\n")
    tool = Path(sys.executable).parent / "fmucontainer"
    proc = subprocess.run(
        [str(tool), "-container", "LoopCsv.csv:0.001", "-fmu-directory", str(work), "-no-auto-link", "-auto-parameter"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with zipfile.ZipFile(work / "LoopCsv.fmu") as a, zipfile.ZipFile(parallel) as b:
        assert a.read("resources/container.txt") == b.read("resources/container.txt")


def test_parallel_container_is_a_jacobi_loop(local, parallel_run):
    """The default container = the Jacobi emulation, bit for bit, over 10 s."""
    jac = emulate(*local, "jacobi")
    assert len(parallel_run["time"]) == len(jac["time"]) == 10001
    assert max_diff(parallel_run, jac, RECORD) <= 1e-12


def test_parallel_container_against_master(parallel_run, master_run):
    """One-step delay of the measured state: same q at 0 and 1 ms, different from 2 ms on;
    max |dq| < DELAY_LIMIT (the measured one: docs/INTEROP.md, "Coupling"), tracking after
    5.6 s within 1e-3 of the master's."""
    c, m = parallel_run, master_run
    assert np.allclose(c["time"], m["time"], rtol=0, atol=1e-9)
    dq = np.max([np.abs(c[q] - m[q]) for q in Q], axis=0)
    assert dq[0] == 0.0 and dq[1] == 0.0 and dq[2] > 0.0
    assert c["tau0"][0] == m["tau0"][0] and c["tau0"][1] != m["tau0"][1]
    e_c, e_m = late_error(c), late_error(m)
    print(f"parallel container: max |dq| vs master {diffs(c, m)} rad, late error {e_c} (master {e_m}) rad")
    assert 1e-4 < max_diff(c, m) < DELAY_LIMIT
    assert e_c < THRESHOLD and e_m < THRESHOLD
    assert abs(e_c - e_m) < 1e-3


def test_multithreaded_container_is_identical(work, local, parallel_run):
    """`mt`: each FMU steps in its own thread; same Jacobi scheme, same numbers."""
    mt = build(work, description(*local, "LoopMt.fmu", mt=True))
    assert zipfile.ZipFile(mt).read("resources/container.txt").decode().split("\n")[2].split() == ["1", "0", "0"]
    assert max_diff(simulate(mt), parallel_run, RECORD) <= 1e-12


def test_sequential_container_is_gauss_seidel(work, local, master_run):
    """`sequential`, plant first: the Gauss-Seidel emulation bit for bit; closer to the master
    than the parallel container (docs/INTEROP.md, "Coupling")."""
    seq = build(work, description(*local, "LoopSeq.fmu", sequential=True))
    r = simulate(seq)
    assert max_diff(r, emulate(*local, "gauss_seidel"), RECORD) <= 1e-12
    print(f"sequential container: max |dq| vs master {diffs(r, master_run)} rad, late error {late_error(r)} rad")
    assert max_diff(r, master_run) < 5e-4
    assert late_error(r) < THRESHOLD


def test_controller_first_runs_and_tracks(work, local, parallel_run):
    """Controller listed first: the loop is cut before it and the container initialises it on
    the zero link buffers (the inputs hold zeros at fmi2ExitInitializationMode). The LQR
    designs use the design configuration, not the inputs, so initialisation succeeds; the
    hybrid trajectory started on the zero state is re-anchored on the plant's state at the
    first evaluation that sees it (docs/CONTROLLER.md): the run is the plant-first
    container's, bit for bit (its difference to our master is the one-step delay:
    docs/INTEROP.md, "Coupling")."""
    first = build(work, description(*local, "LoopCtrlFirst.fmu", order=("controller", "plant")))
    r = simulate(first)
    assert late_error(r) < THRESHOLD, late_error(r)
    assert max(float(np.max(np.abs(r[n]))) for n in TAU) < 200.0  # N.m: no start-up kick
    assert max_diff(r, parallel_run, RECORD) <= 1e-12


def test_controller_mode_through_the_container(local, parallel, parallel_run, plant_fmu, controller_fmu):
    """`ifsmcontroller.mode` = 3 (ISM) set on the container reaches the controller: the result
    moves away from IFSM's, equals the emulation with mode = 3 bit for bit, and stays close to
    the master's ISM run (the measured figures: docs/INTEROP.md, "Coupling")."""
    r = simulate(parallel, start_values={"ifsmcontroller.mode": ISM})
    ism = master(plant_fmu, controller_fmu, controller_start={"mode": ISM})
    print(
        f"ISM in the container: {max_diff(r, parallel_run):.2e} rad from IFSM, {max_diff(r, ism):.2e} from the "
        f"master's ISM; late error t >= 6 s {late_error(r, 6.0):.4f} (master {late_error(ism, 6.0):.4f}) rad"
    )
    assert max_diff(r, parallel_run) > 5e-3
    assert max_diff(r, emulate(*local, "jacobi", controller_ints={"mode": ISM})) <= 1e-12
    assert max_diff(r, ism) < 1e-2


def test_fmpy_validate(work, local, parallel):
    """`fmpy validate`: the only problem is InitialUnknowns listing the plant's initial="exact"
    outputs (a toolbox bug); without exposing those the container validates and its local link
    variables give the same states."""
    problems = validate_fmu(str(parallel))
    assert len(problems) == 1 and problems[0].startswith("ModelStructure/InitialUnknowns"), problems
    expected, was = (set(s.split(", ")) for s in re.findall(r"\{([^}]*)\}", problems[0]))
    exact = set(outputs_of(local[0], lambda v: v.initial == "exact"))
    assert len(exact) == 20 and was - expected == exact
    clean = build(work, description(*local, "LoopClean.fmu", keep=lambda v: v.initial != "exact"))
    assert validate_fmu(str(clean)) == []
    links = ["flexiblespacerobot." + q for q in Q]
    a = simulate(clean, stop=1.0, output=links)
    b = simulate(parallel, stop=1.0, output=Q)
    assert max_diff({q: a[link] for q, link in zip(Q, links)}, b) == 0.0


def test_internal_step_is_a_fixed_grid(parallel, parallel_run):
    """Communication step 2 ms: two internal 1 ms steps, the 1 ms results exactly. 0.5 ms: the
    container returns fmi2OK without stepping every other call (outputs held, time lags)."""
    two = simulate(parallel, stop=1.0, output_interval=2e-3, output=Q)
    assert max_diff(two, {q: parallel_run[q][:1001:2] for q in Q}) == 0.0
    half = simulate(parallel, stop=0.01, output_interval=5e-4, output=Q)
    assert len(half["time"]) == 21
    for q in Q:
        np.testing.assert_array_equal(half[q][0::2], parallel_run[q][:11])  # t = k ms
        np.testing.assert_array_equal(half[q][1::2], parallel_run[q][:10])  # t = (k + 1/2) ms: held
