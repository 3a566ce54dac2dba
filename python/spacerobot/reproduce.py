"""`make demo`: the paper's Sec. 5 closed-loop scenarios on dist/*.fmu, through FMPy.

dist/FlexibleSpaceRobot.fmu and dist/IfsmController.fmu wired by name (spacerobot.cosim),
10 s at a 1 ms communication step: IFSM, IFSM-NV, ISM, ISM-NV; IFSM and ISM with the
disturbance d = diag(5, 5, 5) (read as a constant 5 N.m on d0, d1, d2; 5 sin(t) as a
check); the communication step (1, 2, 5, 10 ms), model uncertainty (controller
nominal m0, EI1 = EI2 off by +-20 %) and ISM's boundary layer (0, 0.05 besides the default
0.02 rad/s). Every law at the FMU's defaults (ISM: the paper's lambda = 1, epsilon = 2).
Writes out/fig03.png ... out/fig13.png (the paper's
Figures 3-13), out/fig14_comm_step.png, out/fig15_uncertainty.png, out/claims.md (the
claims table), out/metrics.json and out/ifsm.gif (the IFSM run animated by
spacerobot.animate, deformations magnified x50); prints the table and the run times.

The parts are modules of their own: spacerobot.scenarios (the runs), spacerobot.claims
(the metrics, the claim rows and claims.md) and spacerobot.figures (the PNGs; matplotlib
is imported only there, when the figures are drawn). Their names are re-exported here.
"""

from __future__ import annotations

import argparse
import json
import shutil
import time
from pathlib import Path

from spacerobot import FMU_HELP, controller_fmu, fmu_argument, plant_fmu
from spacerobot.claims import claims, claims_markdown, metrics
from spacerobot.cosim import Master
from spacerobot.scenarios import (
    BOUNDARY_LAYERS,
    D_AMPLITUDE,
    MODES,
    PAPER_LAW,
    RECORD,
    STEP,
    STOP,
    run_all,
    scenarios,
    t_fixed,
    uncertainty_cases,
)

__all__ = [
    "BOUNDARY_LAYERS",
    "D_AMPLITUDE",
    "MODES",
    "PAPER_LAW",
    "RECORD",
    "STEP",
    "STOP",
    "claims",
    "claims_markdown",
    "main",
    "metrics",
    "run_all",
    "scenarios",
    "t_fixed",
    "uncertainty_cases",
]

#: The animation of the IFSM run, in --out (and --docs).
ANIMATION = "ifsm.gif"
#: The runs whose wall times the claims' "Run times" section reports.
TIMED = ("IFSM", "ISM", "IFSM d=5", "ISM d=5")


def run_everything(plant: str, controller: str):
    """Every scenario's Result by name, and T_fixed (Eq. (35)) at the paper's printed
    gains, with beta2 = 3 and at the defaults."""
    with Master(plant, controller, quiet=True) as master:
        print(
            f"wired {len(master.wired)} variables by name; unwired inputs: "
            + "; ".join(f"{r}: {', '.join(n) or 'none'}" for r, n in master.unwired_by_wiring.items())
        )
        R = run_all(master)
        printed = {k: PAPER_LAW[k] for k in ("gamma1", "beta1", "gamma2", "beta2")}
        tfix = {
            "paper": t_fixed(master, **printed),
            "beta2=3": t_fixed(master, **{**printed, "beta2": 3.0}),
            "defaults": t_fixed(master),
        }
    return R, tfix


def draw(R, out: Path, plant: str) -> tuple[list[Path], float, float]:
    """The PNGs and the animation of the IFSM run (ANIMATION) into `out` (matplotlib imported
    here): their paths, the seconds spent plotting and animating."""
    from spacerobot.animate import animate_run
    from spacerobot.figures import figures

    t0 = time.perf_counter()
    paths = figures(R, out)
    t1 = time.perf_counter()
    paths.append(animate_run(R["IFSM"].data, out / ANIMATION, plant=plant))
    return paths, t1 - t0, time.perf_counter() - t1


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out")
    parser.add_argument("--plant", help=f"the plant FMU ({FMU_HELP})")
    parser.add_argument("--controller", help=f"the controller FMU ({FMU_HELP})")
    parser.add_argument("--docs", metavar="DIR", help="also copy the PNGs and the GIF to DIR (e.g. docs/figures)")
    args = parser.parse_args(argv)
    plant = fmu_argument(parser, args.plant, plant_fmu)
    controller = fmu_argument(parser, args.controller, controller_fmu)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    R, tfix = run_everything(plant, controller)
    t_runs = time.perf_counter() - start
    M = {name: metrics(r) for name, r in R.items()}
    paths, t_plots, t_animation = draw(R, out, plant)
    walls = [R[n].wall_time for n in TIMED]
    fmu = [sum(R[n].fmu_time.values()) for n in TIMED]
    timing = {
        "per_run": f"{min(walls):.2f}–{max(walls):.2f} s wall, "
        f"of which {min(fmu):.2f}–{max(fmu):.2f} s inside FMU calls",
        "runs": t_runs,
        "plots": t_plots,
        "animation": t_animation,
        "n_runs": len(R) + 2,
        "total": time.perf_counter() - start,
    }
    command = f"spacerobot-reproduce --out {args.out}" + (f" --docs {args.docs}" if args.docs else "")
    text = claims_markdown(claims(M, tfix), M, tfix, timing, command)
    (out / "claims.md").write_text(text)
    (out / "metrics.json").write_text(json.dumps({"runs": M, "T_fixed": tfix, "timing": timing}, indent=1, default=str))
    if args.docs:
        docs = Path(args.docs)
        docs.mkdir(parents=True, exist_ok=True)
        for p in paths:
            shutil.copy(p, docs / p.name)
    print(text)
    print(f"wrote {len(paths)} figures, {out / 'claims.md'} and {out / 'metrics.json'} in {timing['total']:.1f} s")


if __name__ == "__main__":
    main()
