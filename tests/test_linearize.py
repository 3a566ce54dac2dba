"""spacerobot-linearize (spacerobot.linearize) and the plant's directional derivatives.

- At the paper's configuration (the FMU's start values: at rest) the linearisation has
  three rigid modes and docs/MODEL.md's seven natural frequencies (its `| ours [rad/s] |`
  row), through FMI 2.0 and 3.0 alike, and the two versions' matrices agree; `--at`
  moves the operating point.
- The command line writes the matrices, the modes and the three Bode plots; an FMU it
  cannot linearise, or an unknown --at name, is a clear error with a non-zero exit.
- An FMU we did not write, the Reference FMUs' VanDerPol (compiled here from
  tests/third_party/reference-fmus), gives its closed-form Jacobian.
- At random states and inputs, every column of the FMU's Jacobian (directional
  derivatives through FMPy) is the central difference of its derivatives and outputs;
  FMI 3.0's adjoint derivative is its transpose.
- CVode (FMPy's Model Exchange loop) with the FMU's Jacobian gives the run that CVode's
  own difference-quotient Jacobian gives, with fewer right-hand-side calls.
"""

import ctypes
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT
from spacerobot.linearize import ModelExchange, linearize

MODEL_MD = ROOT / "docs" / "MODEL.md"
SCRIPT = Path(sys.executable).parent / "spacerobot-linearize"


def model_md_frequencies() -> list[float]:
    """docs/MODEL.md's natural frequencies (the row `| ours [rad/s] | ... |`)."""
    rows = [line.strip() for line in MODEL_MD.read_text(encoding="utf-8").splitlines()]
    row = next(r for r in rows if r.startswith("| ours [rad/s] |"))
    return [float(c) for c in row.strip("|").split("|")[1:]]


@pytest.fixture(scope="module")
def fmus(plant_fmu, plant_fmu3):
    return {"2.0": plant_fmu, "3.0": plant_fmu3}


@pytest.fixture(scope="module")
def at_rest(fmus):
    return {version: linearize(path) for version, path in fmus.items()}


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_the_paper_configuration_has_model_md_frequencies(at_rest, version):
    lin = at_rest[version]
    assert lin.fmi_version == version and lin.A.shape == (20, 20) and lin.B.shape == (20, 6)
    modes = lin.modes()
    rigid = [m for m in modes if m.kind == "rigid"]
    elastic = [m for m in modes if m.kind != "rigid"]
    assert len(rigid) == 3, lin.table()
    assert [m.kind for m in elastic] == ["oscillatory"] * 7, lin.table()
    expected = model_md_frequencies()
    assert len(expected) == 7
    np.testing.assert_allclose([m.omega for m in elastic], expected, rtol=1e-3)
    assert max(abs(m.zeta) for m in elastic) < 1e-6, "the plant is undamped"
    lam = np.sort(np.abs(lin.eigenvalues()))
    assert lam[5] < 1e-6 * lam[-1] and lam[6] > 0.5 * expected[0], "six zero eigenvalues: three rigid modes"
    print(f"FMI {version}: {[f'{m.omega:.3f}' for m in elastic]} rad/s; |lambda| of the rigid modes <= {lam[5]:.1e}")


def test_fmi2_and_fmi3_give_the_same_matrices(at_rest):
    a, b = at_rest["2.0"], at_rest["3.0"]
    assert (a.states, a.inputs, a.outputs) == (b.states, b.inputs, b.outputs)
    for name in "ABCD":
        m2, m3 = getattr(a, name), getattr(b, name)
        assert np.abs(m2 - m3).max() <= 1e-12 * max(1.0, np.abs(m2).max()), name


def test_at_moves_the_operating_point(fmus, at_rest):
    """A four times stiffer base spring raises the slowest mode, the one the base's
    translation q_b takes part in; the rigid modes stay."""
    stiff = linearize(fmus["2.0"], at={"k_b": 2000.0})
    assert stiff.at == {"k_b": 2000.0}
    slowest = lambda lin: next(m for m in lin.modes() if m.kind == "oscillatory")
    before, after = slowest(at_rest["2.0"]), slowest(stiff)
    assert "q_b" in before.label and "q_b" in after.label, (before, after)
    assert after.omega > 1.5 * before.omega, (before, after)
    assert len([m for m in stiff.modes() if m.kind == "rigid"]) == 3


def run_script(*args, cwd=ROOT):
    return subprocess.run([str(SCRIPT), *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_the_command_line_writes_its_files(fmus, at_rest, tmp_path, version):
    from PIL import Image

    p = run_script(fmus[version], "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    for name in ("A.csv", "B.csv", "C.csv", "D.csv", "modes.csv", "modes.md", "bode.png"):
        assert (tmp_path / name).is_file(), name
    lin = at_rest[version]
    header = (tmp_path / "A.csv").read_text().splitlines()[0].split(",")
    assert header == ["", *lin.states]
    assert (tmp_path / "B.csv").read_text().splitlines()[0].split(",") == ["", *lin.inputs]
    np.testing.assert_array_equal(
        np.loadtxt(tmp_path / "A.csv", delimiter=",", skiprows=1, usecols=range(1, 21)), lin.A
    )
    table = (tmp_path / "modes.md").read_text()
    assert table.count("| rigid |") == 3 and table.count("| oscillatory |") == 7
    for w in model_md_frequencies():
        assert f"{w:.3f}" in p.stdout
    for pair in ("tau_m1 -> q1", "tau_m2 -> q2", "tau0 -> q_b"):
        assert pair in p.stdout
    with Image.open(tmp_path / "bode.png") as im:
        assert im.format == "PNG" and im.size[0] > 2 * im.size[1], "three pairs side by side"


def test_a_third_party_pair_and_a_bad_one(fmus, tmp_path):
    p = run_script(fmus["3.0"], "--bode", "d1:sigma1", "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    assert "d1 -> sigma1" in p.stdout and "tau_m1 -> q1" not in p.stdout
    p = run_script(fmus["3.0"], "--bode", "d1:nosuchoutput", "--out", tmp_path)
    assert p.returncode == 1 and "'nosuchoutput' is not one of the FMU's outputs" in p.stderr
    assert "Traceback" not in p.stderr


REFERENCE_FMUS = ROOT / "tests" / "third_party" / "reference-fmus"


def reference_vanderpol(version: str, dest: Path) -> Path:
    """The Reference FMUs' VanDerPol (tests/third_party/reference-fmus, vendored unchanged)
    compiled by the C compiler into a binary FMU of this FMI version, for this machine."""
    import fmpy

    v = version[0]
    platform = fmpy.platform if v == "2" else fmpy.platform_tuple
    unzipped = dest / f"VanDerPol{v}"
    binary = unzipped / "binaries" / platform / "VanDerPol.so"
    binary.parent.mkdir(parents=True)
    r = REFERENCE_FMUS
    sources = [r / "VanDerPol" / "model.c", r / "src" / "cosimulation.c", r / "src" / f"fmi{v}Functions.c"]
    headers = [r / "VanDerPol", r / "include", Path(fmpy.__file__).parent / "c-code"]
    command = ["cc", "-O2", "-shared", "-fPIC", "-DDISABLE_PREFIX", f"-DFMI_VERSION={v}"]
    command += [f"-I{h}" for h in headers] + [str(s) for s in sources] + ["-o", str(binary), "-lm"]
    subprocess.run(command, check=True)
    (unzipped / "modelDescription.xml").write_bytes((r / "VanDerPol" / f"FMI{v}.xml").read_bytes())
    fmu = dest / f"VanDerPol{v}.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        for f in unzipped.rglob("*"):
            z.write(f, f.relative_to(unzipped))
    return fmu


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_a_third_party_fmu_reference_vanderpol(version, tmp_path):
    """An FMU we did not write: the Reference FMUs' VanDerPol, whose Jacobian is known in
    closed form, through the command line and the library, at its start values and at
    another point."""
    fmu = reference_vanderpol(version, tmp_path)
    p = run_script(fmu, "--out", tmp_path / "out")
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "out" / "A.csv").read_text().splitlines()[1:] == ["der(x0),0,1", "der(x1),-1,-3"]
    for x0, x1, mu in [(2.0, 0.0, 1.0), (0.5, -1.5, 2.5)]:
        lin = linearize(fmu, at={"x0": x0, "x1": x1, "mu": mu})
        expected = [[0.0, 1.0], [-2 * mu * x0 * x1 - 1, mu * (1 - x0**2)]]
        np.testing.assert_allclose(lin.A, expected, rtol=1e-15, atol=0)
        assert lin.states == ["x0", "x1"] and lin.inputs == [] and lin.B.shape == (2, 0)
        # the eigenvalues of A, as the modes report them
        lam = np.linalg.eigvals(np.array(expected))
        omegas = sorted(m.omega for m in lin.modes())
        np.testing.assert_allclose(omegas, sorted(set(np.round(np.abs(lam), 12))), rtol=1e-12)


def test_the_demo_writes_the_linearisation(plant_fmu, tmp_path):
    demo = Path(sys.executable).parent / "spacerobot-demo"
    p = subprocess.run([demo, "--fmu", plant_fmu, "--out", tmp_path], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "open_loop.png").is_file()
    for name in ("A.csv", "B.csv", "C.csv", "D.csv", "modes.csv", "bode.png"):
        assert (tmp_path / "linearize" / name).is_file(), name
    assert (tmp_path / "linearize" / "modes.md").read_text().count("| oscillatory |") == 7
    assert "tau_m1 -> q1" in p.stdout


def without_directional_derivatives(fmu, folder: Path) -> Path:
    """A copy of `fmu` whose model description declares no directional derivatives."""
    out = folder / Path(fmu).name
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                data, n = re.subn(rb'(providesDirectionalDerivatives?)="true"', rb'\1="false"', data)
                assert n > 0, "the FMU declares directional derivatives"
            dst.writestr(item, data)
    return out


def without_binaries(fmu, folder: Path) -> Path:
    """A copy of the FMU without its binaries/ (it cannot be loaded on any platform)."""
    out = folder / f"nobinaries-{Path(fmu).name}"
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            if not item.filename.startswith("binaries/"):
                dst.writestr(item, src.read(item))
    return out


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_what_cannot_be_linearised_is_refused_clearly(fmus, controller_fmu, tmp_path, version):
    refusals = [
        ([controller_fmu], "has no Model Exchange interface"),
        ([fmus[version], "--at", "nosuchvar=1"], "the FMU has no variable 'nosuchvar'"),
        ([fmus[version], "--at", "k_b=stiff"], "k_b=stiff: not a"),
        ([without_directional_derivatives(fmus[version], tmp_path)], "does not provide directional derivatives"),
        ([without_binaries(fmus[version], tmp_path)], "cannot instantiate it for Model Exchange"),
    ]
    for args, message in refusals:
        p = run_script(*args, "--out", tmp_path / "out")
        assert p.returncode == 1, (args, p.stdout, p.stderr)
        assert message in p.stderr and "Traceback" not in p.stderr, (args, p.stderr)
    assert not (tmp_path / "out").exists(), "nothing written"
    p = run_script(fmus[version], "--at", "k_b", "--out", tmp_path / "out")
    assert p.returncode == 2 and "expected NAME=VALUE" in p.stderr


# -- the directional derivatives against central differences ---------------------------

POINTS = 1000


def random_point(rng, states, inputs):
    """A state and inputs: angles in [-pi, pi], modal amplitudes up to 3 cm, q_b up to
    5 cm, angular rates up to 1 rad/s, q_b and modal rates up to 0.1 m/s, torques up to
    3 N.m."""
    ranges = []
    for name in states:
        rate = name.endswith("_dot")
        base = name.removesuffix("_dot")
        if base.startswith("delta"):
            ranges.append(0.1 if rate else 0.03)
        elif base == "q_b":
            ranges.append(0.1 if rate else 0.05)
        else:
            ranges.append(1.0 if rate else np.pi)
    x = rng.uniform(-1, 1, len(states)) * np.array(ranges)
    u = rng.uniform(-3, 3, len(inputs))
    return x, u


class Point:
    """The FMPy calls of either version at one point in continuous-time mode."""

    def __init__(self, m: ModelExchange):
        self.m, self.fmu = m, m.fmu
        self.nx = len(m.states)
        self.get_real = self.fmu.getFloat64 if m.fmi3 else self.fmu.getReal
        self.set_real = self.fmu.setFloat64 if m.fmi3 else self.fmu.setReal
        self._der = self.fmu.getContinuousStateDerivatives if m.fmi3 else self.fmu.getDerivatives
        self.dx = np.zeros(self.nx)
        self.unknowns = m.derivatives + m.outputs
        self.outputs = [v.valueReference for v in m.outputs]
        self.inputs = [v.valueReference for v in m.inputs]

    def set(self, x, u):
        x = np.ascontiguousarray(x, dtype=float)
        self.fmu.setContinuousStates(x.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), self.nx)
        self.set_real(self.inputs, list(u))

    def values(self):
        """der(x) and y, as the unknowns are ordered."""
        self._der(self.dx.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), self.nx)
        return np.concatenate([self.dx, self.get_real(self.outputs)])


def central_difference(point, x, u, j, rate: bool):
    """The column of known j (a state for j < nx, else an input) by central differences,
    with the step h = c max(1, |value|). The rates enter der(x) and the energy
    quadratically and the inputs linearly, so a central difference by them has no
    truncation error, only rounding (which goes as 1/h): c = 1e-3. The coordinates enter
    through sines, cosines and polynomials, with a truncation error in h^2: c = 1e-5,
    where the two are about equal (below it rounding grows, above it truncation)."""
    nx = point.nx
    value = x[j] if j < nx else u[j - nx]
    h = (1e-3 if rate or j >= nx else 1e-5) * max(1.0, abs(value))
    f = []
    for sign in (1, -1):
        xs, us = x.copy(), u.copy()
        if j < nx:
            xs[j] += sign * h
        else:
            us[j - nx] += sign * h
        point.set(xs, us)
        f.append(point.values())
    point.set(x, u)
    return (f[0] - f[1]) / (2 * h)


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_directional_derivatives_are_the_central_differences(fmus, version):
    rng = np.random.default_rng(20261218)
    worst, worst_at = 0.0, None
    adjoint_worst = 0.0
    with ModelExchange(fmus[version]) as m:
        point = Point(m)
        knowns = m.states + m.inputs
        names = [v.name for v in knowns]
        for k in range(POINTS):
            x, u = random_point(rng, [v.name for v in m.states], point.inputs)
            point.set(x, u)
            J = m.jacobian(point.unknowns, knowns)  # [A B; C D]: what linearize() returns
            for j in range(len(knowns)):
                norm = np.linalg.norm(J[:, j])
                difference = central_difference(point, x, u, j, rate=names[j].endswith("_dot"))
                error = np.linalg.norm(J[:, j] - difference) / norm
                if error > worst:
                    worst, worst_at = error, (k, names[j], norm)
            if m.fmi3:
                seed = rng.standard_normal(len(point.unknowns))
                unknown_vrs, known_vrs = ([v.valueReference for v in vs] for vs in (point.unknowns, knowns))
                adjoint = np.array(m.fmu.getAdjointDerivative(unknown_vrs, known_vrs, seed, len(knowns)))
                adjoint_worst = max(adjoint_worst, np.linalg.norm(adjoint - J.T @ seed) / np.linalg.norm(J.T @ seed))
    print(f"FMI {version}: worst column error {worst:.2e} (point, known, column norm: {worst_at})")
    assert worst < 1e-6, worst_at
    if version == "3.0":
        print(f"FMI 3.0: worst adjoint error {adjoint_worst:.2e}")
        assert adjoint_worst < 1e-12


# -- CVode with and without the FMU's Jacobian -----------------------------------------


def cvode_solver(model_description, solvers: list, fmu_jacobian: bool):
    """FMPy's CVodeSolver, which appends itself to `solvers` (for its statistics once
    FMPy is done with it); with `fmu_jacobian`, with a Jacobian function
    (CVodeSetJacFn) that fills CVode's dense matrix column by column from
    getDirectionalDerivative of der(x) by each state."""
    from fmpy.sundials import CVodeSolver
    from fmpy.sundials.cvode_ls import SUNMatrix
    from fmpy.sundials.libraries import sundials_cvode, sundials_sunmatrixdense
    from fmpy.sundials.nvector_serial import NV_DATA_S
    from fmpy.sundials.sundials_nvector import N_Vector
    from fmpy.sundials.sundials_types import sunrealtype

    # CVLsJacFn: int (*)(t, y, fy, Jac, user_data, tmp1, tmp2, tmp3)
    jac_fn = ctypes.CFUNCTYPE(
        ctypes.c_int, sunrealtype, N_Vector, N_Vector, SUNMatrix, ctypes.c_void_p, N_Vector, N_Vector, N_Vector
    )
    sundials_cvode.CVodeSetJacFn.argtypes = [ctypes.c_void_p, jac_fn]
    matrix_data = sundials_sunmatrixdense.SUNDenseMatrix_Data
    matrix_data.argtypes, matrix_data.restype = [SUNMatrix], ctypes.POINTER(sunrealtype)
    derivatives = [d.variable.valueReference for d in model_description.derivatives]
    states = [d.variable.derivative.valueReference for d in model_description.derivatives]

    class Solver(CVodeSolver):
        def __init__(self, *args, **kw):
            super().__init__(*args, **kw)
            solvers.append(self)
            if fmu_jacobian:
                self.fmu = kw["get_dx"].__self__  # FMPy passes the FMU's bound getDerivatives
                self.jac_ = jac_fn(self.jac)  # kept from the garbage collector
                assert sundials_cvode.CVodeSetJacFn(self.cvode_mem, self.jac_) == 0

        def jac(self, t, y, fy, J, user_data, tmp1, tmp2, tmp3):
            self.set_time(t)
            self.set_x(NV_DATA_S(y), self.nx)
            columns = np.ctypeslib.as_array(matrix_data(J), (self.nx, self.nx))  # column-major: row j is column j
            for j, vr in enumerate(states):
                columns[j, :] = self.fmu.getDirectionalDerivative(derivatives, [vr], [1.0])
            return 0

    return Solver


def solver_statistics(solver) -> dict:
    from fmpy.sundials.libraries import sundials_cvode

    out = {}
    for name in ("NumSteps", "NumRhsEvals", "NumLinRhsEvals", "NumJacEvals"):
        value = ctypes.c_long()
        f = getattr(sundials_cvode, f"CVodeGet{name}")
        f.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_long)]
        assert f(solver.cvode_mem, ctypes.byref(value)) == 0
        out[name] = value.value
    return out


RTOL = 1e-8


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_cvode_with_the_fmus_jacobian_needs_fewer_rhs_calls(fmus, monkeypatch, version):
    """1 s of Model Exchange through FMPy's CVode (rtol 1e-8) from a bent link under a
    motor torque: CVode's difference-quotient Jacobian costs a right-hand side per state
    and evaluation; the FMU's directional derivatives cost none."""
    import fmpy.sundials
    from fmpy import read_model_description, simulate_fmu

    names = ["q1", "delta11", "delta21", "q_b", "energy"]
    kw = dict(
        fmi_type="ModelExchange",
        solver="CVode",
        stop_time=1.0,
        output_interval=1e-3,
        relative_tolerance=RTOL,
        start_values={"delta11": 0.01, "tau_m1": 2.0},
        output=names,
    )
    md = read_model_description(fmus[version])
    runs, stats = {}, {}
    for label, fmu_jacobian in (("difference quotients", False), ("FMU's Jacobian", True)):
        solvers = []
        monkeypatch.setattr(fmpy.sundials, "CVodeSolver", cvode_solver(md, solvers, fmu_jacobian))
        runs[label] = simulate_fmu(fmus[version], **kw)
        assert len(solvers) == 1
        stats[label] = solver_statistics(solvers[0])
    # FMPy gives CVode rtol and atol = rtol x the states' nominals (1 here): the runs agree
    # to a small multiple of that, the global error of either.
    a, b = runs.values()
    for n in names:
        gap, bound = np.abs(a[n] - b[n]).max(), 10 * RTOL * (np.abs(a[n]).max() + 1)
        print(f"FMI {version}: {n}: max |difference| {gap:.1e}, bound {bound:.1e}, range {np.ptp(a[n]):.1e}")
        assert gap <= bound, n
    total = {k: s["NumRhsEvals"] + s["NumLinRhsEvals"] for k, s in stats.items()}
    for k, s in stats.items():
        print(f"FMI {version}, {k}: {s}, right-hand sides in all {total[k]}")
    assert stats["FMU's Jacobian"]["NumLinRhsEvals"] == 0 and stats["FMU's Jacobian"]["NumJacEvals"] > 0
    assert total["FMU's Jacobian"] < total["difference quotients"]
