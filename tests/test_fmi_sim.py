"""FlexibleSpaceRobot.fmu run by a second importer: the Rust `fmi-sim` (crates.io, rust-fmi).

fmi-sim is installed with `cargo install fmi-sim --locked --version 0.7.0` (what
follows is this version's behaviour); the binary is taken from $FMI_SIM (only), else PATH,
else ~/.cargo/bin. If it is missing every test here FAILS with the install line (it is a
test dependency, not an optional one).

What fmi-sim 0.7.0 does (read from its source, confirmed by the tests below):

- `co-simulation`: doStep(t_k = k*h, h) with h = --output-interval, exactly h every step;
  before each step the inputs of the CSV are linearly interpolated at t_k and set (our FMU
  holds them over the step, canInterpolateInputs=false); outputs recorded at every t_k;
  --tolerance goes to fmi2SetupExperiment (overrides the plant's rtol).
- `model-exchange`: forward Euler only (`--solver euler`), fixed step = --output-interval
  (the --step and -n options are parsed but not used), inputs interpolated at the start
  of each Euler step; a repeated time in the input CSV is an input event (the row at the
  event time is recorded twice: before and after).

What is compared, and why the tolerances are what they are (the measured figures, which
`pytest tests/test_fmi_sim.py -s` prints, are in docs/INTEROP.md, "fmi-sim"):

1. CS, constant torques (tau0 = 0, tau_m1 = 2 N.m from an input CSV), bent link
   delta11 = 0.01 and the parameter k_b = 400 as start values (k_b reaches the FMU: the
   default k_b gives another trajectory within 0.5 s), 3 s at 1 ms, tolerance 1e-10:
   against our own fixed-step loop over the same FMU (spacerobot.plant Slave, the calls of
   spacerobot.cosim's Master) the 20 states and the energy agree BITWISE: same binary,
   same calls, same step sizes. Allowed: 1e-12.
   Against FMPy's simulate_fmu they differ slightly: FMPy's step is
   (k+1)h - kh, off from h by an ulp, which moves the FMU's error-controlled
   Dormand-Prince steps — an effect far inside rtol 1e-10; allowed 1e-9.
2. CS inputs between communication points: a ramp input is sampled at t_k and held —
   bitwise equal to our loop setting u(t_k); sampling at t_k + h/2 instead differs by
   more than 1e-4 rad (so the comparison can tell the two apart).
3. CS input step given as two CSV rows at the same time t = 0.5: fmi-sim sets the value
   BEFORE the step at t = 0.5 (left limit; its CS loop calls apply_input(after_event =
   false)), so the new torque acts from 0.501: bitwise equal to our loop switching at
   0.501, and more than 1e-2 off the switch at 0.5 — which is what FMPy does (FMPy ==
   switch at 0.5, asserted to 1e-12). A one-communication-step delay of input discontinuities.
4. ME with fmi-sim's explicit Euler against the CS solution at tolerance 1e-12 (whose own
   error is orders below the Euler errors), 0.5 s of scenario 1: Euler is first order, so
   the error halves with the step, h = 5e-5 s halved twice (`hs`; positions at ratio 2;
   velocities a little above it: the stiff link modes are still approaching the
   asymptotic regime) — and the Richardson combination 2 x(h/2) - x(h) is second order
   and lands on the CS trajectory. This cannot come out by accident: it needs fmi-sim's
   Euler, its input handling and our ME derivatives to be right. The tolerances are the
   measured ratios with a margin. The stiff, undamped link modes make forward Euler
   unstable at the plant's default 1 ms step and inaccurate at 1e-4 s: for ME through
   fmi-sim use --output-interval <= 5e-5 (it is also the Euler step).
5. ME input event (the same step at 0.5): the Richardson-extrapolated Euler solution
   (h = 5e-5 s and its half) is within 1e-4 of the CS switch at 0.5 and more than 1e-2
   from the switch at 0.501 — in ME fmi-sim handles the event at the right time.
6. The FMI 3.0 plant through fmi-sim's FMI 3.0 importer gives the FMI 2.0 plant's numbers:
   ME bitwise, CS within 1e-11 (the figure: docs/INTEROP.md, "fmi-sim").
"""

import functools
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from spacerobot.plant import STATES, Slave, simulate

H_CS = 1e-3
CONSTANT = {"tau0": 0.0, "tau_m1": 2.0}
START = {"delta11": 0.01, "k_b": 400.0}


def _install_hint():
    return (
        "fmi-sim not found ($FMI_SIM, PATH, ~/.cargo/bin). Install it with\n"
        "    cargo install fmi-sim --locked --version 0.7.0\n"
        "(default features; 0.7.0 does not compile without `fmi3`; needs libclang-dev for bindgen)\n"
        "or point FMI_SIM at the binary."
    )


@functools.cache
def find_fmi_sim():
    if os.environ.get("FMI_SIM"):
        candidates = [os.environ["FMI_SIM"]]  # explicit: no fallback
    else:
        candidates = [
            shutil.which("fmi-sim"),
            str(Path(os.environ.get("CARGO_HOME", Path.home() / ".cargo")) / "bin" / "fmi-sim"),
        ]
    for c in candidates:
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            # `--version` goes through clap's error path: exit code 1, "Error: fmi-sim X.Y.Z" on stderr
            done = subprocess.run([c, "--version"], capture_output=True, text=True)
            print(f"{c}: {(done.stdout + done.stderr).splitlines()[0].removeprefix('Error: ')}")
            return c
    return None


@pytest.fixture
def fmi_sim():
    """The binary; a missing one FAILS the test (pytest.fail in the test, not an error in
    a fixture's setup) with the install line."""
    return find_fmi_sim()


def require(binary):
    if binary is None:
        pytest.fail(_install_hint())
    return binary


def write_csv(path, rows, names):
    with open(path, "w") as f:
        f.write(",".join(["time"] + names) + "\n")
        for row in rows:
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    return path


def run(fmi_sim, fmu, tmp_path, interface, stop, interval, start=None, inputs=None, tolerance=None, tag="run"):
    """fmi-sim on the FMU; returns (time, states[n, 20], energy)."""
    out = tmp_path / f"{tag}.csv"
    cmd = [fmi_sim, "--model", fmu, "-o", str(out)]
    if inputs is not None:
        cmd += ["-i", str(inputs)]
    cmd += [interface, "-f", repr(stop), "--output-interval", repr(interval)]
    if tolerance is not None:
        cmd += ["--tolerance", repr(tolerance)]
    for name, value in (start or {}).items():
        cmd += ["--init-values", f"{name}={value!r}"]
    done = subprocess.run(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )  # stdout: a line per output row
    assert done.returncode == 0, f"{' '.join(cmd)}\n{done.stderr}"
    header = out.open().readline().strip().split(",")
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    return data[:, 0], data[:, [header.index(n) for n in STATES]], data[:, header.index("energy")]


def reference(fmu, u, stop, h=H_CS, tolerance=1e-10, start=None):
    """Our fixed-step loop (the calls of spacerobot.cosim): set u(t_k), doStep(k h, h)."""
    s = Slave(fmu)
    try:
        s.fmu.setupExperiment(tolerance=tolerance, startTime=0.0, stopTime=stop)
        s.set(start or {})
        s.fmu.enterInitializationMode()
        s.set(u(0.0))
        s.fmu.exitInitializationMode()
        x, e = [s.get(STATES)], [s.get(["energy"])[0]]
        for k in range(round(stop / h)):
            s.set(u(k * h))
            s.fmu.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            x.append(s.get(STATES))
            e.append(s.get(["energy"])[0])
        return np.array(x), np.array(e)
    finally:
        s.free()


def maxdiff(a, b):
    """max |a - b| over positions (first 10 states) and over velocities."""
    d = np.abs(a - b)
    return d[:, :10].max(), d[:, 10:].max()


def on_grid(t, x, h_out, h, stop):
    """Every (h_out/h)-th row of a run with output step h, after dropping the first of a
    repeated time (the pre-event row fmi-sim's ME records at an input event)."""
    keep = np.r_[t[1:] != t[:-1], True]
    t, x = t[keep][:: round(h_out / h)], x[keep][:: round(h_out / h)]
    assert np.allclose(t, np.arange(round(stop / h_out) + 1) * h_out, atol=1e-12)
    return x


def test_co_simulation_equals_our_master_and_fmpy(fmi_sim, plant_fmu, tmp_path):
    fmi_sim = require(fmi_sim)
    stop = 3.0
    csv = write_csv(tmp_path / "in.csv", [(0.0, *CONSTANT.values()), (stop, *CONSTANT.values())], list(CONSTANT))
    t, x, e = run(fmi_sim, plant_fmu, tmp_path, "co-simulation", stop, H_CS, START, csv, tolerance=1e-10)
    assert np.allclose(t, np.arange(round(stop / H_CS) + 1) * H_CS, rtol=0, atol=1e-12)
    assert np.abs(x[-1, STATES.index("q1")] - x[0, STATES.index("q1")]) > 0.5  # the torque moves joint 1
    assert np.abs(x[:, STATES.index("delta11")]).max() > 0.005  # the bent link vibrates

    ours, ours_e = reference(plant_fmu, lambda t: CONSTANT, stop, start=START)
    d_ours = max(maxdiff(x, ours))
    d_ours_e = np.abs(e - ours_e).max()

    fm = simulate(plant_fmu, stop_time=stop, step=H_CS, tolerance=1e-10, start_values=START, inputs=CONSTANT)
    fx = np.array([fm[n] for n in STATES]).T
    d_fmpy = maxdiff(x, fx)
    d_fmpy_e = np.abs(e - fm["energy"]).max()

    # the start value k_b = 400 reached the FMU: the default k_b gives another trajectory
    default_kb, _ = reference(plant_fmu, lambda t: CONSTANT, 0.5, start={"delta11": 0.01})
    d_kb = max(maxdiff(x[:501], default_kb))

    print(
        f"CS 3 s @ 1 ms, rtol 1e-10: max |fmi-sim - our loop| states {d_ours:.1e}, energy {d_ours_e:.1e}; "
        f"|fmi-sim - FMPy| positions {d_fmpy[0]:.1e}, velocities {d_fmpy[1]:.1e}, energy {d_fmpy_e:.1e}; "
        f"k_b 400 vs default over 0.5 s: {d_kb:.1e}"
    )
    assert d_ours <= 1e-12 and d_ours_e <= 1e-12
    assert max(d_fmpy) <= 1e-9 and d_fmpy_e <= 1e-9
    assert d_kb > 1e-3


def test_co_simulation_samples_and_holds_inputs(fmi_sim, plant_fmu, tmp_path):
    fmi_sim = require(fmi_sim)
    stop = 1.0
    csv = write_csv(tmp_path / "ramp.csv", [(0.0, 0.0, 0.0), (stop, 1.0, -3.0)], ["tau0", "tau_m1"])
    _, x, _ = run(fmi_sim, plant_fmu, tmp_path, "co-simulation", stop, H_CS, inputs=csv, tolerance=1e-10)
    held, _ = reference(plant_fmu, lambda t: {"tau0": t, "tau_m1": -3.0 * t}, stop)
    mid, _ = reference(plant_fmu, lambda t: {"tau0": t + H_CS / 2, "tau_m1": -3.0 * (t + H_CS / 2)}, stop)
    d_held, d_mid = maxdiff(x, held), maxdiff(x, mid)
    print(
        f"CS ramp: |fmi-sim - u(t_k) held| {max(d_held):.1e}; |fmi-sim - u(t_k + h/2) held| "
        f"positions {d_mid[0]:.1e}, velocities {d_mid[1]:.1e}"
    )
    assert max(d_held) <= 1e-12
    assert d_mid[0] > 1e-4


def step_csv(tmp_path):
    return write_csv(tmp_path / "step.csv", [(0.0, 0.0), (0.5, 0.0), (0.5, 2.0), (1.0, 2.0)], ["tau_m1"])


def switch_at(ts):
    return lambda t: {"tau_m1": 2.0 if t >= ts - 1e-9 else 0.0}


def test_co_simulation_applies_an_input_step_one_step_late(fmi_sim, plant_fmu, tmp_path):
    fmi_sim = require(fmi_sim)
    from fmpy import simulate_fmu

    _, x, _ = run(fmi_sim, plant_fmu, tmp_path, "co-simulation", 1.0, H_CS, inputs=step_csv(tmp_path), tolerance=1e-10)
    at_05, _ = reference(plant_fmu, switch_at(0.5), 1.0)
    at_0501, _ = reference(plant_fmu, switch_at(0.501), 1.0)
    signal = np.array([(0.0, 0.0), (0.5, 0.0), (0.5, 2.0), (1.0, 2.0)], dtype=[("time", float), ("tau_m1", float)])
    fm = simulate_fmu(
        plant_fmu, stop_time=1.0, output_interval=H_CS, relative_tolerance=1e-10, input=signal, output=STATES
    )
    fx = np.array([fm[n] for n in STATES]).T
    d = {
        "fmi-sim/0.501": max(maxdiff(x, at_0501)),
        "fmi-sim/0.5": max(maxdiff(x, at_05)),
        "FMPy/0.5": max(maxdiff(fx, at_05)),
        "FMPy/0.501": max(maxdiff(fx, at_0501)),
    }
    print(
        "CS input step at 0.5, max |run - our loop switching at t|: " + ", ".join(f"{k} {v:.1e}" for k, v in d.items())
    )
    assert d["fmi-sim/0.501"] <= 1e-12 and d["fmi-sim/0.5"] > 1e-2
    assert d["FMPy/0.5"] <= 1e-12 and d["FMPy/0.501"] > 1e-2


def test_model_exchange_euler_converges_to_co_simulation(fmi_sim, plant_fmu, tmp_path):
    fmi_sim = require(fmi_sim)
    stop, hs = 0.5, (5e-5, 2.5e-5, 1.25e-5)
    csv = write_csv(tmp_path / "in.csv", [(0.0, *CONSTANT.values()), (stop, *CONSTANT.values())], list(CONSTANT))
    xs = {}
    for h in hs:
        t, x, _ = run(fmi_sim, plant_fmu, tmp_path, "model-exchange", stop, h, START, csv, tag=f"me{h}")
        xs[h] = on_grid(t, x, H_CS, h, stop)
    ref, _ = reference(plant_fmu, lambda t: CONSTANT, stop, tolerance=1e-12, start=START)
    err = [maxdiff(xs[h], ref) for h in hs]  # (positions, velocities) per step
    rich = [maxdiff(2 * xs[b] - xs[a], ref) for a, b in zip(hs, hs[1:])]
    for i, kind in enumerate(("positions", "velocities")):
        print(
            f"ME forward Euler vs CS (rtol 1e-12), 0.5 s, {kind}: "
            + ", ".join(f"h={h:g}: {e[i]:.2e}" for h, e in zip(hs, err))
            + f"; ratios {err[0][i] / err[1][i]:.2f}, {err[1][i] / err[2][i]:.2f}; "
            f"Richardson {rich[0][i]:.2e}, {rich[1][i]:.2e} (ratio {rich[0][i] / rich[1][i]:.2f})"
        )
    # The bounds are margins over the measured ratios and errors in docs/INTEROP.md (fmi-sim, ME).
    for a, b in zip(err, err[1:]):
        assert 1.9 <= a[0] / b[0] <= 2.1  # first order
        assert 1.9 <= a[1] / b[1] <= 2.3  # the stiff modes' velocities approach it
    for i in (0, 1):
        assert 3.5 <= rich[0][i] / rich[1][i] <= 5.5  # the extrapolation is second order
    assert rich[1][0] <= 0.05 * err[2][0] and rich[1][1] <= 0.15 * err[2][1]
    assert err[2][0] <= 1e-4 and err[2][1] <= 5e-3


def test_model_exchange_handles_the_input_step_as_an_event(fmi_sim, plant_fmu, tmp_path):
    fmi_sim = require(fmi_sim)
    hs = (5e-5, 2.5e-5)
    xs = {}
    csv = step_csv(tmp_path)
    for h in hs:
        t, x, _ = run(fmi_sim, plant_fmu, tmp_path, "model-exchange", 1.0, h, inputs=csv, tag=f"me{h}")
        assert np.count_nonzero(t == 0.5) == 2  # recorded before and after the event
        xs[h] = on_grid(t, x, H_CS, h, 1.0)
    refs = {ts: reference(plant_fmu, switch_at(ts), 1.0, tolerance=1e-12)[0] for ts in (0.5, 0.501)}
    rich = {ts: max(maxdiff(2 * xs[hs[1]] - xs[hs[0]], r)) for ts, r in refs.items()}
    print(
        f"ME input step at 0.5, Richardson(h = 5e-5, 2.5e-5) vs CS switching at 0.5: {rich[0.5]:.1e}, "
        f"at 0.501: {rich[0.501]:.1e}"
    )
    assert rich[0.5] <= 1e-4 and rich[0.501] > 1e-2


def test_fmi3_fmu_gives_fmi_sim_the_fmi2_numbers(fmi_sim, plant_fmu, plant_fmu3, tmp_path):
    """6. The FMI 3.0 plant (dist/fmi3/) through fmi-sim's FMI 3.0 importer: CS as in 1
    (1 s) and ME with Euler (0.2 s at 5e-5 s) against the FMI 2.0 plant through fmi-sim's
    FMI 2.0 importer. ME is bitwise equal (the same derivatives at the same points); in CS
    fmi-sim's two importers advance time differently in the last bits, which moves the
    plant's error-controlled steps inside rtol 1e-10: allowed 1e-11."""
    fmi_sim = require(fmi_sim)
    stop = 1.0
    csv = write_csv(tmp_path / "in.csv", [(0.0, *CONSTANT.values()), (stop, *CONSTANT.values())], list(CONSTANT))
    cs = [
        run(fmi_sim, fmu, tmp_path, "co-simulation", stop, H_CS, START, csv, tolerance=1e-10, tag=f"cs{k}")
        for k, fmu in enumerate((plant_fmu, plant_fmu3))
    ]
    me = [
        run(fmi_sim, fmu, tmp_path, "model-exchange", 0.2, 5e-5, START, csv, tag=f"me{k}")
        for k, fmu in enumerate((plant_fmu, plant_fmu3))
    ]
    d_cs = np.abs(cs[0][1] - cs[1][1]).max()
    print(f"fmi-sim, FMI 3.0 vs FMI 2.0 plant: CS max |diff| {d_cs:.1e}; ME {np.abs(me[0][1] - me[1][1]).max():.1e}")
    assert np.array_equal(cs[0][0], cs[1][0]) and d_cs <= 1e-11
    assert np.array_equal(me[0][1], me[1][1]) and np.array_equal(me[0][2], me[1][2])
    assert np.abs(cs[1][1][-1, STATES.index("q1")] - cs[1][1][0, STATES.index("q1")]) > 0.1
