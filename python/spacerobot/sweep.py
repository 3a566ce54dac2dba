"""Monte Carlo robustness study of the closed loop (plant + IfsmController, IFSM) on Dask.

    spacerobot-sweep --runs 1000 --out out/sweep                  # embedded LocalCluster
    spacerobot-sweep --runs 1000 --scheduler tcp://host:8786      # an existing scheduler

Case i (i = 0, 1, ...) draws, from numpy's default_rng(SeedSequence([seed, i])) and so from
(seed, i) only:
  - every `nominal_*` Real parameter of the controller FMU (read from its model
    description: the controller's internal model of the robot), uniform within
    +-spread (default 20 %) of its default, the lengths l0, l1, l2 (unit m) within
    +-length_spread (default 2 %): lengths are measured on a real robot, masses, inertias
    and stiffnesses estimated; the plant stays at the paper's values, so this is model
    uncertainty as in spacerobot.reproduce's "IFSM m0x.. EIx.." runs;
  - a disturbance torque on each of the plant inputs d0, d1, d2 with an amplitude uniform
    in [0, d_max] (default 5 N.m), held constant from t = 0 (the reading of the paper's
    d = diag(5, 5, 5) in spacerobot.reproduce and docs/RESULTS.md); `--disturbance sine`
    uses a sin(t) instead (reproduce.py's check), `mixed` draws one of the two per case.
Each case is the paper's scenario otherwise: controller mode IFSM, 10 s at 1 ms.

Metrics per case (definitions in spacerobot.scoring): the outcome class (tracks, off_track,
diverged, fmu_error, timeout: every report counts these), the status behind it (ok, or the
plant's / controller's discard / error with the variable it names, nonfinite, timeout ...),
convergence time tconv_i = first time after which |e_i| stays below 0.0199 rad
(scoring.convergence_time) and the system's tconv = max_i tconv_i, the late tracking
error max |e_i| over t >= 5.6 s (scoring.LATE), the final |e_i|, the peak base
vibration max |q_b| (whole run and t >= 2 s, scoring.STEADY), the peak link modal
coordinates |delta11| .. |delta22| after the transient (t >= 2 s) and the peak torque.
Metrics that need the whole run are empty for a run that ended early.

Dask: one code path for both the embedded `distributed.LocalCluster` (processes,
threads_per_worker=1, --n-workers, default: the number of cores) and an existing
scheduler (--scheduler). Each case is one task. A worker process keeps ONE instance of
each FMU per worker thread (a cosim.Session, fmi2Reset between cases) in spacerobot.runner's
cache keyed by the FMU paths and their mtime/size; a reused instance gives the same
results bit for bit as a fresh one (tests/test_sweep.py). Every worker imports this
package (installed into the worker's Python: `pip install -e python/`), and the FMU paths
must be valid there: true on this machine and on a shared file system; with remote
workers, put the FMUs at the same path there. Writes OUT/sweep.csv (one row per case, floats
written with repr: exact), OUT/sweep.png (distributions by class, the classes stacked, the
tracking share per decile of the top causes) and OUT/summary.md (also printed): first the
tracking share with its 95 % Wilson interval, then the classes with their peaks,
percentiles, and a logistic regression of failure on every drawn quantity
(spacerobot.causes). `--sensitivity morris|sobol` runs SALib's design instead
(spacerobot.sensitivity).

From Python: `spacerobot.sweep.sweep(runs, seed, ..., scheduler=None | "tcp://...")` returns the
rows; a script that starts the LocalCluster needs the `if __name__ == "__main__":` guard
(the workers are spawned processes).

The command and its API; the parts are modules of their own: spacerobot.sampling (the
draws), spacerobot.runner (Dask, the sessions, one case), spacerobot.sweep_report (the CSV
and the summary) and spacerobot.sweep_plots (sweep.png; matplotlib is imported only there,
when the figure is drawn).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from spacerobot import FMU_HELP, controller_fmu, fmu_argument, plant_fmu, sensitivity
from spacerobot.runner import (
    CASE_TIMEOUT,
    INFO_COLUMNS,
    METRIC_COLUMNS,
    OUTCOME_COLUMNS,
    RECORD,
    SweepResult,
    case_metrics,
    connect,
    disturbance_of,
    run_case,
    run_cases,
    session_for,
    sweep,
    task,
)
from spacerobot.sampling import (
    D_INPUTS,
    D_MAX,
    DISTURBANCES,
    LENGTH_SPREAD,
    SPREAD,
    draw_case,
    draw_cases,
    lengths,
    nominal_parameters,
)
from spacerobot.scenarios import STEP, STOP
from spacerobot.sweep_report import read_csv, summary_markdown, write_csv, write_outputs

#: The sweep's API, from the modules it is made of.
__all__ = [
    "DISTURBANCES",
    "D_INPUTS",
    "D_MAX",
    "INFO_COLUMNS",
    "LENGTH_SPREAD",
    "METRIC_COLUMNS",
    "OUTCOME_COLUMNS",
    "RECORD",
    "SPREAD",
    "SweepResult",
    "case_metrics",
    "connect",
    "disturbance_of",
    "draw_case",
    "draw_cases",
    "lengths",
    "nominal_parameters",
    "read_csv",
    "run_case",
    "run_cases",
    "session_for",
    "summary_markdown",
    "sweep",
    "task",
    "write_csv",
    "write_outputs",
]


def main(argv=None):
    head, _, rest = __doc__.partition("\n\n")
    p = argparse.ArgumentParser(description=head, epilog=rest, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=int, default=1000, help="number of cases (default 1000)")
    p.add_argument("--first", type=int, default=0, help="index of the first case (default 0)")
    p.add_argument("--seed", type=int, default=0, help="seed (>= 0; default 0): case i depends on (seed, i) only")
    p.add_argument("--out", default="out/sweep", help="output directory (default out/sweep)")
    p.add_argument(
        "--scheduler", metavar="tcp://HOST:PORT", help="an existing Dask scheduler (default: a LocalCluster)"
    )
    p.add_argument(
        "--n-workers",
        "--workers",
        type=int,
        dest="n_workers",
        help="LocalCluster worker processes (default: the number of cores)",
    )
    p.add_argument("--stop", type=float, default=STOP, help=f"stop time [s] (default {STOP:g}, the paper's)")
    p.add_argument("--step", type=float, default=STEP, help=f"communication step [s] (default {STEP:g})")
    p.add_argument(
        "--spread",
        type=float,
        default=SPREAD,
        help="relative half-width of the draws of the nominal_* parameters that are no lengths (default 0.2)",
    )
    p.add_argument(
        "--length-spread",
        type=float,
        default=LENGTH_SPREAD,
        help="relative half-width of the draws of the nominal lengths l0, l1, l2 (default 0.02)",
    )
    p.add_argument("--d-max", type=float, default=D_MAX, help="largest disturbance amplitude [N.m] (default 5)")
    p.add_argument(
        "--disturbance",
        choices=DISTURBANCES,
        default="constant",
        help="constant (the paper's reading, default), sine (a sin t) or mixed (one of the two per case)",
    )
    p.add_argument(
        "--timeout",
        type=float,
        default=CASE_TIMEOUT,
        help=f"wall-clock limit of one run [s] (default {CASE_TIMEOUT:g}): past it the run's outcome is timeout",
    )
    p.add_argument(
        "--sensitivity",
        choices=sensitivity.METHODS,
        help="instead of random draws, a global sensitivity analysis (SALib) of the late error, max |q_b| and "
        "max |tau| to the drawn quantities: morris (screening, --runs // (D + 1) trajectories) or sobol "
        "(first-order and total indices, N (D + 2) runs); see spacerobot.sensitivity",
    )
    p.add_argument("--plant", help=f"the plant FMU ({FMU_HELP})")
    p.add_argument("--controller", help=f"the controller FMU ({FMU_HELP})")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    if args.runs < 1 or args.seed < 0 or args.first < 0:
        p.error("--runs must be >= 1, --seed and --first >= 0")
    if not (args.timeout > 0):
        p.error("--timeout must be > 0")
    if args.scheduler and args.n_workers:
        p.error("--n-workers sizes the embedded LocalCluster; with --scheduler the workers are the scheduler's")
    args.plant = fmu_argument(p, args.plant, plant_fmu)
    args.controller = fmu_argument(p, args.controller, controller_fmu)
    command = ("spacerobot-sweep " + " ".join(argv if argv is not None else sys.argv[1:])).strip()
    # What both a sweep and a sensitivity design take from the command line.
    study = dict(
        plant=args.plant,
        controller=args.controller,
        stop_time=args.stop,
        step=args.step,
        spread=args.spread,
        d_max=args.d_max,
        disturbance=args.disturbance,
        length_spread=args.length_spread,
        scheduler=args.scheduler,
        n_workers=args.n_workers,
        progress=not args.no_progress,
        case_timeout=args.timeout,
    )
    if args.sensitivity:
        return _sensitivity(p, args, command, study)
    result = sweep(args.runs, args.seed, args.first, **study)
    text = write_outputs(result, args.out, command)
    print(text)
    print(f"wrote {Path(args.out) / 'sweep.csv'}, sweep.png, summary.md")
    return 0


def _sensitivity(p, args, command, study):
    """`--sensitivity`: SALib's design run as the sweep's cases, and its indices."""
    if args.first:
        p.error("--first does not apply to a sensitivity design")
    try:
        s, result = sensitivity.run(args.sensitivity, args.runs, args.seed, **study)
    except ValueError as e:
        p.error(str(e))
    print(sensitivity.write_outputs(s, result, args.out, command))
    print(f"wrote {Path(args.out) / 'sensitivity.csv'}, sensitivity.png, sensitivity.md, runs.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
