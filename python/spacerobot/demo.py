"""`make demo`: the open-loop scenario on dist/FlexibleSpaceRobot.fmu.

The paper's configuration with link B1 bent (delta11 = 1 cm), a 2 N.m pulse on motor 1
for 0.5 s, then free motion to 10 s, co-simulated at 1 ms through FMPy. Writes
out/open_loop.png and out/open_loop.txt and prints the summary; then the linearisation
at the paper's configuration (spacerobot-linearize: the FMU's directional derivatives)
into out/linearize/ (A.csv ... D.csv, modes.csv, modes.md, bode.png).
"""

import argparse
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from spacerobot import FMU_HELP, fmu_argument, plant_fmu  # noqa: E402
from spacerobot import linearize as linearisation  # noqa: E402
from spacerobot.plant import INPUTS, STATES, simulate  # noqa: E402

PULSE = (0.5, 1.0, 2.0)  # start [s], end [s], tau_m1 [N.m]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="out")
    parser.add_argument("--fmu", help=f"the plant FMU ({FMU_HELP})")
    args = parser.parse_args(argv)
    fmu = fmu_argument(parser, args.fmu, plant_fmu)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    t0, t1, amp = PULSE
    # Every input gets a column (FMPy warns about missing ones); only tau_m1 is non-zero.
    pulse = [(0.0, 0.0), (t0, 0.0), (t0, amp), (t1, amp), (t1, 0.0), (10.0, 0.0)]
    signal = np.array(
        [(t, 0.0, u, 0.0, 0.0, 0.0, 0.0) for t, u in pulse],
        dtype=[("time", np.float64)] + [(n, np.float64) for n in INPUTS],
    )
    start = time.perf_counter()
    outputs = STATES + ["energy", "sigma1", "sigma2"]
    r = simulate(fmu, stop_time=10.0, step=1e-3, start_values={"delta11": 0.01}, output=outputs)
    r_pulse = simulate(fmu, stop_time=10.0, step=1e-3, start_values={"delta11": 0.01}, inputs=signal, output=outputs)
    wall = time.perf_counter() - start

    t = r_pulse["time"]
    after = t >= t1 + 1e-3
    e = r_pulse["energy"]
    lines = [
        "FlexibleSpaceRobot open loop: delta11(0) = 0.01 m, tau_m1 = 2 N.m on [0.5, 1.0] s, 10 s at 1 ms",
        f"energy at t = 0: {e[0]:.6f} J, after the pulse: {e[after][0]:.6f} J "
        f"(relative drift in free motion afterwards: {np.ptp(e[after]) / e[after][0]:.2e})",
        f"free vibration without the pulse: relative energy drift {np.ptp(r['energy']) / r['energy'][0]:.2e}",
        f"max |q_b| = {np.max(np.abs(r_pulse['q_b'])) * 1e3:.3f} mm, "
        f"max |delta11| = {np.max(np.abs(r_pulse['delta11'])) * 1e3:.3f} mm, "
        f"max |sigma1| = {np.max(np.abs(r_pulse['sigma1'])):.4f} rad",
        f"final q0, q1, q2 = {r_pulse['q0'][-1]:.4f}, {r_pulse['q1'][-1]:.4f}, {r_pulse['q2'][-1]:.4f} rad",
        f"wall time for both 10 s runs (20,000 communication steps through FMPy): {wall:.2f} s",
    ]
    plot(r_pulse, out / "open_loop.png")
    (out / "open_loop.txt").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {out / 'open_loop.png'} and {out / 'open_loop.txt'}")
    print()
    try:
        linearisation.run(fmu, out / "linearize")
    except linearisation.LinearizeError as e:
        parser.exit(1, f"spacerobot-demo: the linearisation: {e}\n")


def plot(r, path):
    t = r["time"]
    fig, ax = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    for n in ["q0", "q1", "q2"]:
        ax[0, 0].plot(t, r[n], label=n)
    ax[0, 0].set_ylabel("angle [rad]")
    ax[0, 1].plot(t, r["q_b"] * 1e3, label="q_b")
    for n in ["delta11", "delta12", "delta21", "delta22"]:
        ax[0, 1].plot(t, r[n] * 1e3, label=n)
    ax[0, 1].set_ylabel("deformation [mm]")
    for n in ["sigma1", "sigma2"]:
        ax[1, 0].plot(t, r[n], label=n)
    ax[1, 0].set_ylabel("joint deflection [rad]")
    ax[1, 1].plot(t, r["energy"], label="energy")
    ax[1, 1].set_ylabel("energy [J]")
    for a in ax.flat:
        a.legend(loc="best", fontsize=8)
        a.grid(True, alpha=0.3)
    for a in ax[1]:
        a.set_xlabel("time [s]")
    fig.suptitle("FlexibleSpaceRobot, open loop: link B1 bent by 1 cm, 2 N.m pulse on motor 1 (0.5-1.0 s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
