"""Both FMUs checked and run by modelica/fmusim, the FMI standard's reference simulator.

fmusim 0.8.0 (Rust, github.com/modelica/fmusim) is not on crates.io, and its fmi-rs
dependency downloads SUNDIALS and libxml2 while it builds, so it cannot be installed here
the way fmi-sim is. Build it from git mirrors of its four repositories with

    ../shared/tools/build_fmusim.sh FMUSIM_GIT FMI_RS_GIT SUNDIALS_GIT LIBXML2_GIT WORKDIR

(bare git directories of modelica/fmusim, CATIA-Systems/fmi-rs, LLNL/sundials and
GNOME/libxml2; the binary lands in WORKDIR/src/target/release/fmusim) and point $FMUSIM at
it. Without $FMUSIM every test here SKIPS with that line (CI cannot fetch the sources); a
$FMUSIM that is not an executable FAILS.

What is checked (the figures, printed with `pytest -s`, are in docs/INTEROP.md, fmusim):

1. `fmusim validate` passes on every FMU in dist/. fmusim expects every entry of
   <Derivatives> among the <InitialUnknowns>; the plant's derivatives of the positions are
   therefore the calculated locals der(q_b) ... der(qm2) (docs/CONFORMANCE.md, section 8).
   Before them (the rates q_b_dot ... qm2_dot as the derivatives, initial="exact") the
   plant failed with "The initial unknowns do not match the expected set of variables".
2. Co-Simulation, free vibration (delta11 = 0.01, no input), 2 s at 1 ms: fmusim's result
   equals FMPy's simulate_fmu BIT FOR BIT, with the tolerance left undefined (the plant's
   rtol 1e-8) and with --tolerance 1e-10 --set-tolerance (FMPy relative_tolerance=1e-10):
   both call doStep(k h, h) on the same binary. Allowed: 0.
3. Model Exchange with fmusim's CVode (its default solver; rtol = the tolerance, atol =
   tolerance x nominal 1), the same 2 s, against FMPy's CS result, at fmusim's default
   tolerance (the DefaultExperiment's 1e-8; allowed 2e-6 rad and 5e-4 rad/s) and at
   --tolerance 1e-12 against CS at 1e-12 (allowed 1e-9 and 1e-7): the difference falls with
   CVode's tolerance, so it is CVode's error, and our ME derivatives and the CS integrator
   describe the same trajectory.
"""

import functools
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import DIST
from spacerobot.plant import STATES, simulate

STOP = 2.0
H = 1e-3
START = {"delta11": 0.01}  # the bent link 1 vibrates freely
RECORDED = STATES + ["sigma1", "sigma2", "sigma1_dot", "sigma2_dot", "energy"]

BUILD_HINT = (
    "fmusim not available: set FMUSIM to the fmusim binary. Build it (fmusim 0.8.0, the FMI "
    "standard's reference simulator) with\n"
    "    ../shared/tools/build_fmusim.sh FMUSIM_GIT FMI_RS_GIT SUNDIALS_GIT LIBXML2_GIT WORKDIR\n"
    "from bare git mirrors of modelica/fmusim, CATIA-Systems/fmi-rs, LLNL/sundials and "
    "GNOME/libxml2; then FMUSIM=WORKDIR/src/target/release/fmusim"
)


@functools.cache
def _fmusim():
    path = os.environ.get("FMUSIM")
    if not path:
        return None
    if not (Path(path).is_file() and os.access(path, os.X_OK)):
        pytest.fail(f"FMUSIM={path} is not an executable file.\n{BUILD_HINT}")
    version = subprocess.run([path, "--version"], capture_output=True, text=True, check=True)
    print(f"{path}: {version.stdout.strip()}")
    return path


@pytest.fixture
def fmusim():
    path = _fmusim()
    if path is None:
        pytest.skip(BUILD_HINT)
    return path


def run(fmusim, fmu, tmp_path, interface, tolerance=None, tag="run"):
    """`fmusim simulate` of the free vibration; returns (time, the RECORDED columns)."""
    out = tmp_path / f"{tag}.csv"
    cmd = [fmusim, "simulate", "--interface-type", interface, "--stop-time", repr(STOP)]
    cmd += ["--output-interval", repr(H), "--output-file", str(out)]
    if tolerance is not None:
        cmd += ["--tolerance", repr(tolerance)]
        if interface == "cs":
            cmd += ["--set-tolerance"]  # else CS leaves it undefined in fmi2SetupExperiment
    for name, value in START.items():
        cmd += ["--start-value", f"{name}={value!r}"]
    done = subprocess.run(cmd + [fmu], capture_output=True, text=True)
    assert done.returncode == 0, f"{' '.join(cmd)}\n{done.stdout}{done.stderr}"
    header = out.open().readline().strip().split(",")
    data = np.loadtxt(out, delimiter=",", skiprows=1)  # fmusim writes the shortest round-trip decimals
    return data[:, 0], data[:, [header.index(n) for n in RECORDED]]


def fmpy_cs(fmu, tolerance=None):
    r = simulate(fmu, stop_time=STOP, step=H, tolerance=tolerance, start_values=START, output=RECORDED)
    return r["time"], np.array([r[n] for n in RECORDED]).T


def maxdiff(a, b):
    """max |a - b| over the positions (first 10 states) and over the velocities."""
    d = np.abs(a[:, :20] - b[:, :20])
    return d[:, :10].max(), d[:, 10:].max()


def test_fmusim_validate_passes_on_every_fmu_in_dist(fmusim):
    fmus = sorted(DIST.glob("*.fmu"))
    assert {f.name for f in fmus} >= {"FlexibleSpaceRobot.fmu", "IfsmController.fmu"}, fmus
    for fmu in fmus:
        done = subprocess.run([fmusim, "validate", str(fmu)], capture_output=True, text=True)
        log = done.stdout + done.stderr
        print(f"fmusim validate {fmu.name}: exit {done.returncode}")
        assert done.returncode == 0 and "error" not in log.lower(), f"{fmu.name}:\n{log}"


@pytest.mark.parametrize("tolerance", [None, 1e-10])
def test_co_simulation_equals_fmpy_bit_for_bit(fmusim, plant_fmu, tmp_path, tolerance):
    t, x = run(fmusim, plant_fmu, tmp_path, "cs", tolerance)
    ft, fx = fmpy_cs(plant_fmu, tolerance)
    assert np.abs(x[:, STATES.index("delta11")]).max() > 0.005  # it vibrates
    assert np.array_equal(t, ft)
    d = np.abs(x - fx).max(axis=0)
    print(f"CS {STOP} s @ {H} s, tolerance {tolerance}: max |fmusim - FMPy| over {len(RECORDED)} outputs {d.max():.1e}")
    assert d.max() == 0.0, dict(zip(RECORDED, d))


def test_model_exchange_with_cvode_approaches_co_simulation(fmusim, plant_fmu, tmp_path):
    t, x = run(fmusim, plant_fmu, tmp_path, "me", tag="me_default")
    ft, fx = fmpy_cs(plant_fmu)
    assert np.allclose(t, ft, rtol=0, atol=1e-12)
    pos, vel = maxdiff(x, fx)
    t12, x12 = run(fmusim, plant_fmu, tmp_path, "me", 1e-12, tag="me_1e-12")
    _, fx12 = fmpy_cs(plant_fmu, 1e-12)
    pos12, vel12 = maxdiff(x12, fx12)
    print(
        f"ME (CVode) {STOP} s vs FMPy CS: default tolerance 1e-8: positions {pos:.1e}, velocities {vel:.1e}; "
        f"tolerance 1e-12 (CS at 1e-12): positions {pos12:.1e}, velocities {vel12:.1e}"
    )
    assert pos <= 2e-6 and vel <= 5e-4
    assert pos12 <= 1e-9 and vel12 <= 1e-7
