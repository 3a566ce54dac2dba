"""Tuning of the controller's gains at scale: optuna over K_c, K1/K2, Q_s, Q_f, the
elastic compensation kappa and the fixed-time gains, every candidate scored on Dask.

    spacerobot-tune --candidates 200 --draws 100 --out out/tune            # LocalCluster
    spacerobot-tune --candidates 200 --draws 100 --scheduler tcp://host:8786

Each candidate (a set of controller parameters) is scored by closed loops of the two FMUs
(IFSM, 10 s at 1 ms, the paper's scenario of Sec. 5, through spacerobot.cosim):

- the **paper's scenario** with the controller's nominal model equal to the plant:
  tracking = max |e_i| on 5.6-10 s (spacerobot.scoring's LATE), and the peaks over
  0-10 s of |q_b|, |sigma_k|, |delta_kj| and of the torques;
- **robustness** = the share of a fixed set of `--draws` nominal models that track
  (|e_i| < 0.0199 rad on 5.6-10 s): the lengths within +-2 %, the other 11 nominal_*
  parameters within +-20 % (spacerobot.sampling's draws, the same for every candidate).

optuna's multi-objective TPE sampler maximises robustness and minimises tracking and
|q_b|, under the paper's bounds as constraints (tracking < 0.0199 rad, max |q_b| <=
0.015 m): a candidate that misses them is "infeasible" and ranks after every feasible one.
The first candidate is the FMU's default set, so the study starts from the defaults and
can only add to them. Candidates are asked in batches (`--batch`, default 2 per worker),
their runs spread over the cluster as one task each, and told back in candidate order, so
a study is a function of its seed and settings only. A candidate whose paper run fails
skips its draws (robustness 0).

Writes OUT/candidates.csv (one row per candidate: the parameters, every score, the wall
time), OUT/pareto.png (tracking vs vibration vs robustness, the Pareto front marked) and
OUT/summary.md (the best feasible candidates and the chosen one: the most robust feasible
candidate, then the smallest tracking error).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import spacerobot
from spacerobot import runner, sampling, scoring
from spacerobot.scoring import LATE, THRESHOLD

Q_B_BOUND = 0.015  # m: the paper's base-vibration bound for IFSM (Sec. 5)
FAILED = 1.0  # rad, m: the score of a run that did not reach 10 s


@dataclass(frozen=True)
class Param:
    """One tuned controller parameter (its FMU name) and its search range."""

    name: str
    low: float
    high: float
    log: bool = True


#: The search space: the gains the paper leaves open and its fixed-time gains.
SPACE = [
    Param("kc1", 4.0, 40.0),
    Param("kc2", 4.0, 40.0),
    *(Param(f"k1_{i}", 1.0, 16.0) for i in range(3)),
    *(Param(f"k2_{i}", 1.0, 16.0) for i in range(3)),
    Param("qs_delta", 1e2, 1e6),
    Param("qs_e", 0.1, 100.0),
    Param("qs_delta_dot", 0.1, 1e3),
    Param("qs_e_dot", 0.1, 100.0),
    Param("qf_qb", 1e2, 1e6),
    Param("qf_qb_dot", 0.1, 1e3),
    Param("qf_sigma", 1.0, 1e4),
    Param("qf_sigma_dot", 0.1, 100.0),
    Param("elastic_compensation", 0.3, 1.0, log=False),
    Param("gamma1", 5.0, 200.0),
    Param("beta1", 0.5, 20.0),
    Param("gamma2", 0.5, 20.0),
    Param("beta2", 0.5, 20.0),
]

SCORES = [
    "tracking",
    "max_q_b",
    "max_sigma",
    "max_delta",
    "max_tau",
    "robustness",
    "robust_outcomes",
    "feasible",
    "paper_outcome",
    "paper_status",
]


def defaults(controller: str, space=SPACE) -> dict[str, float]:
    """The FMU's start values of the tuned parameters."""
    from fmpy import read_model_description

    start = {v.name: v.start for v in read_model_description(controller).modelVariables}
    missing = [p.name for p in space if p.name not in start]
    if missing:
        raise ValueError(f"{controller} has no parameters {missing}")
    return {p.name: float(start[p.name]) for p in space}


def suggest(trial, space=SPACE) -> dict[str, float]:
    return {p.name: trial.suggest_float(p.name, p.low, p.high, log=p.log) for p in space}


#: Draws per Dask task: a task costs a few milliseconds of scheduling, a run about ten.
DRAW_CHUNK = 10


def draws(n: int, seed: int, controller: str) -> list[dict]:
    """The fixed nominal models of the robustness score (no disturbance)."""
    return sampling.draw_cases(n, seed, controller=controller, d_max=0.0)


def paper_case(controller: str) -> dict:
    """The paper's scenario: the nominal model is the plant."""
    case = {"index": -1, "seed": -1, **sampling.nominal_parameters(controller), "d_shape": "constant"}
    case.update({f"{n}_amp": 0.0 for n in sampling.D_INPUTS})
    return case


def tracks(row) -> bool:
    """A sweep row's class is "tracks" (spacerobot.scoring.row_class)."""
    return scoring.row_class(row) == scoring.TRACKS


def score(paper: dict, robust: list[dict]) -> dict:
    """A candidate's scores from its paper run and its draws' runs."""
    ok = paper["status"] == "ok"

    def val(key):
        return paper[key] if ok and not math.isnan(paper[key]) else FAILED

    s = {
        "tracking": val("late_e"),
        "max_q_b": val("max_q_b"),
        "max_sigma": val("max_sigma"),
        "max_delta": val("max_delta"),
        "max_tau": paper["max_tau"] if ok else float("nan"),
        "robustness": scoring.tracking_share(robust).value if robust else 0.0,
        # the draws' classes, e.g. "tracks 96, off_track 3, diverged 1"
        "robust_outcomes": ", ".join(f"{c} {k}" for c, k in _class_counts(robust)),
        "paper_outcome": scoring.row_class(paper),
        "paper_status": paper["status"],
    }
    s["feasible"] = bool(ok and scoring.tracks([s["tracking"]]) and s["max_q_b"] <= Q_B_BOUND)
    return s


def _class_counts(rows):
    """(class name, count) of the classes that occur in `rows`, in report order."""
    counts = [(name, sum(scoring.row_class(r) == name for r in rows)) for name, _ in scoring.CLASSES]
    return [(name, k) for name, k in counts if k]


@dataclass
class TuneResult:
    rows: list[dict]
    info: dict


def tune(
    candidates: int,
    n_draws: int,
    seed: int = 0,
    plant: str | None = None,
    controller: str | None = None,
    scheduler: str | None = None,
    n_workers: int | None = None,
    batch: int | None = None,
    progress: bool = True,
    step: float = runner.STEP,
) -> TuneResult:
    """`candidates` candidates scored on the paper's scenario and `n_draws` nominal models,
    every run at the communication step `step` (the host's rate the gains are tuned for)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    plant = str(Path(plant or spacerobot.plant_fmu()).resolve())
    controller = str(Path(controller or spacerobot.controller_fmu()).resolve())
    base = defaults(controller)
    paper = paper_case(controller)
    nominal = draws(n_draws, seed, controller)
    sampler = optuna.samplers.TPESampler(seed=seed, multivariate=True)
    study = optuna.create_study(directions=["maximize", "minimize", "minimize"], sampler=sampler)
    study.enqueue_trial(base)
    rows = []
    t0 = time.perf_counter()
    bar = _progress_bar(candidates * (1 + n_draws)) if progress else None
    with runner.connect(scheduler, n_workers) as client:
        client.wait_for_workers(1, timeout=60)
        workers = len(client.scheduler_info()["workers"])
        size = batch or 2 * workers

        def submit(cases, params):
            return client.submit(
                runner.task,
                "run_chunk",
                plant,
                controller,
                cases,
                runner.STOP,
                step,
                settings=params,
                pure=False,
            )

        while len(rows) < candidates:
            trials = [study.ask() for _ in range(min(size, candidates - len(rows)))]
            rows += _run_batch(study, trials, submit, paper, nominal, bar)
    if bar is not None:
        bar.close()
    front = {t.number for t in study.best_trials}
    for r in rows:
        r["pareto"] = r["candidate"] in front
    info = {
        "candidates": candidates,
        "draws": n_draws,
        "seed": seed,
        "runs": sum(1 + (n_draws if r["paper_status"] == "ok" else 0) for r in rows),
        "wall": time.perf_counter() - t0,
        "workers": workers,
        "scheduler": scheduler or f"LocalCluster({workers} workers)",
        "length_spread": sampling.LENGTH_SPREAD,
        "spread": sampling.SPREAD,
        "step": step,
    }
    return TuneResult(rows, info)


def _progress_bar(total):
    """A tqdm bar of `total` runs on stderr."""
    from tqdm import tqdm

    return tqdm(total=total, unit="run", desc="tune", file=sys.stderr)


def _tick(bar, futures, runs=1):
    """Advance the progress bar (if any) by `runs` as each future finishes."""
    for f in futures:
        f.add_done_callback(lambda _: bar.update(runs) if bar is not None else None)


def _run_batch(study, trials, submit, paper, nominal, bar):
    """One batch of optuna trials: each candidate's paper run, then its runs on the drawn models
    `nominal` only if its paper run reached 10 s; the scores told to optuna; the rows."""
    from distributed import wait

    rows = []
    params = [suggest(t) for t in trials]
    started = time.perf_counter()
    firsts = [submit([paper], p) for p in params]
    _tick(bar, firsts)
    wait(firsts)
    paper_rows = [f.result()[0] for f in firsts]
    # The draws only for candidates whose paper run reached 10 s, in chunks of DRAW_CHUNK.
    parts = [nominal[i : i + DRAW_CHUNK] for i in range(0, len(nominal), DRAW_CHUNK)]
    rest = [[submit(c, p) for c in parts] if r["status"] == "ok" else [] for r, p in zip(paper_rows, params)]
    for fs in rest:
        for f, part in zip(fs, parts):
            _tick(bar, [f], len(part))
    for trial, p, pr, fs in zip(trials, params, paper_rows, rest):
        robust = [row for f in fs for row in f.result()]
        if bar is not None and not fs:
            bar.update(len(nominal))
        s = score(pr, robust)
        # optuna's constraints (<= 0: satisfied): the paper's bounds.
        trial.set_constraint("tracking", s["tracking"] - THRESHOLD)
        trial.set_constraint("max_q_b", s["max_q_b"] - Q_B_BOUND)
        study.tell(trial, [s["robustness"], s["tracking"], s["max_q_b"]])
        rows.append({"candidate": trial.number, **p, **s, "wall": time.perf_counter() - started})
    return rows


def chosen(rows) -> dict | None:
    """The most robust feasible candidate (then the smallest tracking error, then the first)."""
    feasible = [r for r in rows if r["feasible"]]
    return min(feasible, key=lambda r: (-r["robustness"], r["tracking"], r["candidate"])) if feasible else None


# ---------------------------------------------------------------------------- outputs


def write_csv(rows, path):
    cols = ["candidate", *(p.name for p in SPACE), *SCORES, "pareto", "wall"]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in rows:
            w.writerow([repr(r[c]) if isinstance(r[c], float) else r[c] for c in cols])


def plot(rows, path, info):
    """pareto.png: tracking vs vibration vs robustness, the feasible candidates and the front marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = {k: np.array([r[k] for r in rows], dtype=float) for k in ("tracking", "max_q_b", "robustness")}
    feasible = np.array([r["feasible"] for r in rows])
    front = np.array([r["pareto"] for r in rows])
    first = np.array([r["candidate"] == 0 for r in rows])
    pairs = [("tracking", "max_q_b"), ("tracking", "robustness"), ("max_q_b", "robustness")]
    labels = {
        "tracking": f"tracking: max |e_i|, {LATE:g}–10 s [rad]",
        "max_q_b": "vibration: max |q_b| [m]",
        "robustness": "robustness: share of draws that track",
    }
    bounds = {"tracking": THRESHOLD, "max_q_b": Q_B_BOUND}
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for ax, (a, b) in zip(axes, pairs):
        ax.scatter(x[a][~feasible], x[b][~feasible], s=10, c="0.7", label="misses the paper's bounds")
        ax.scatter(x[a][feasible], x[b][feasible], s=14, c="tab:blue", label="meets them")
        ax.scatter(x[a][front], x[b][front], s=40, facecolors="none", edgecolors="tab:red", label="Pareto front")
        ax.scatter(x[a][first], x[b][first], s=90, marker="*", c="k", label="the FMU's defaults")
        for k, axis in ((a, "x"), (b, "y")):
            if k in bounds:
                (ax.axvline if axis == "x" else ax.axhline)(bounds[k], color="tab:green", lw=0.8, ls="--")
        for k, setter in ((a, ax.set_xscale), (b, ax.set_yscale)):
            if k != "robustness":
                setter("log")
        ax.set_xlabel(labels[a])
        ax.set_ylabel(labels[b])
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, loc="best")
    fig.suptitle(
        f"Tuning: {len(rows)} candidates (optuna TPE, multi-objective, seed {info['seed']}), robustness on "
        f"{info['draws']} nominal models (lengths ±{info['length_spread'] * 100:g} %, other nominal_* "
        f"±{info['spread'] * 100:g} %), no disturbance, IFSM, 10 s at {info['step'] * 1e3:g} ms step",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def summary_markdown(result: TuneResult, command: str) -> str:
    rows, info = result.rows, result.info
    best = chosen(rows)
    feasible = [r for r in rows if r["feasible"]]
    base = next(r for r in rows if r["candidate"] == 0)
    out = [
        "# Tuning of the controller's gains",
        "",
        f"`{command}` ({time.strftime('%Y-%m-%d %H:%M')}): {len(rows)} candidates, each scored on the paper's "
        f"scenario and on {info['draws']} nominal models (lengths ±{info['length_spread'] * 100:g} %, the other "
        f"nominal_* ±{info['spread'] * 100:g} %, seed {info['seed']}); {info['runs']} closed loops of 10 s at a "
        f"{info['step'] * 1e3:g} ms step in "
        f"{info['wall']:.1f} s on {info['scheduler']}.",
        "",
        f"{len(feasible)} candidates meet the paper's bounds (tracking < {THRESHOLD} rad after {LATE:g} s, "
        f"max |q_b| ≤ {Q_B_BOUND} m).",
        "",
        "| candidate | robustness [95 % interval] | draws by outcome | tracking [rad] | max abs q_b [m] | "
        "max abs σ [rad] | max abs δ [m] | max abs τ [N.m] | meets the bounds |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    top = sorted(feasible, key=lambda r: (-r["robustness"], r["tracking"]))[:10]
    for r in [base] + [r for r in top if r is not base]:
        name = f"{r['candidate']}" + (" (defaults)" if r is base else "") + (" (chosen)" if r is best else "")
        out.append(
            f"| {name} | {_robustness(r, info['draws'])} | {r['robust_outcomes'] or '—'} | {r['tracking']:.4g} | "
            f"{r['max_q_b']:.4g} | {r['max_sigma']:.3g} | {r['max_delta']:.3g} | {r['max_tau']:.4g} | "
            f"{'yes' if r['feasible'] else 'no'} |"
        )
    if best is not None:
        out += ["", f"Chosen: candidate {best['candidate']}:", ""]
        out += [f"- `{p.name}` = {best[p.name]:.6g} (default {base[p.name]:.6g})" for p in SPACE]
    else:
        out += ["", "No candidate meets the paper's bounds."]
    return "\n".join(out) + "\n"


def _robustness(row, draws: int) -> str:
    """A candidate's robustness with its 95 % Wilson interval (its draws ran if its paper run did)."""
    if not row["robust_outcomes"]:
        return "— (no draws: the paper run failed)"
    lo, hi = scoring.Share(round(row["robustness"] * draws), draws).interval
    return f"{row['robustness']:.3f} [{lo:.3f}, {hi:.3f}]"


def write_outputs(result: TuneResult, out, command) -> str:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(result.rows, out / "candidates.csv")
    plot(result.rows, out / "pareto.png", result.info)
    text = summary_markdown(result, command)
    (out / "summary.md").write_text(text, encoding="utf-8")
    return text


def main(argv=None):
    head, _, rest = __doc__.partition("\n\n")
    p = argparse.ArgumentParser(description=head, epilog=rest, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--candidates", type=int, default=200, help="number of candidates (default 200)")
    p.add_argument("--draws", type=int, default=100, help="nominal models of the robustness score (default 100)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sampler and of the draws (default 0)")
    p.add_argument("--out", default="out/tune", help="output directory (default out/tune)")
    p.add_argument(
        "--scheduler", metavar="tcp://HOST:PORT", help="an existing Dask scheduler (default: a LocalCluster)"
    )
    p.add_argument("--n-workers", type=int, help="LocalCluster worker processes (default: the number of cores)")
    p.add_argument("--batch", type=int, help="candidates asked at a time (default: 2 per worker)")
    p.add_argument(
        "--step",
        type=float,
        default=runner.STEP,
        help=f"communication step of every run [s] (default {runner.STEP:g}): tune the gains for a host's rate",
    )
    p.add_argument("--plant", help=f"the plant FMU ({spacerobot.FMU_HELP})")
    p.add_argument("--controller", help=f"the controller FMU ({spacerobot.FMU_HELP})")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    if args.candidates < 1 or args.draws < 1 or args.seed < 0:
        p.error("--candidates and --draws must be >= 1, --seed >= 0")
    if not (args.step > 0 and abs(round(runner.STOP / args.step) * args.step - runner.STOP) <= 1e-9 * runner.STOP):
        p.error(f"--step must be > 0 and divide the stop time {runner.STOP:g} s")
    args.plant = spacerobot.fmu_argument(p, args.plant, spacerobot.plant_fmu)
    args.controller = spacerobot.fmu_argument(p, args.controller, spacerobot.controller_fmu)
    command = "spacerobot-tune " + " ".join(argv if argv is not None else sys.argv[1:])
    result = tune(
        args.candidates,
        args.draws,
        args.seed,
        args.plant,
        args.controller,
        args.scheduler,
        args.n_workers,
        args.batch,
        progress=not args.no_progress,
        step=args.step,
    )
    print(write_outputs(result, args.out, command.strip()))
    print(f"wrote {Path(args.out) / 'candidates.csv'}, pareto.png, summary.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
