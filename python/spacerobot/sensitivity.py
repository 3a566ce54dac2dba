"""Global sensitivity of a sweep's continuous scores to the drawn quantities, with SALib:

    spacerobot-sweep --sensitivity morris --runs 200    # screening, a small budget
    spacerobot-sweep --sensitivity sobol --runs 16384   # Sobol indices, 1024 base samples

The factors are the sweep's drawn quantities over the sweep's own ranges: the controller's
14 `nominal_*` parameters, uniform within +-length_spread (lengths) or +-spread (the others)
of their defaults, and, with d_max > 0, the amplitudes of d0, d1, d2 in [0, d_max] (shape:
--disturbance, constant or sine). The design is SALib's, its points are run as the
sweep's cases (spacerobot.runner on the same Dask cluster), and SALib's own estimators give
the indices and their 95 % confidence intervals (bootstrap):

- **sobol**: a Saltelli design from a Sobol sequence (SALib.sample.sobol) of N base
  samples, N (D + 2) runs for D factors (first-order and total indices, no second-order);
  N is the largest power of 2 that --runs affords. First-order S1 = the share of the
  variance that the factor explains alone, total ST = with all its interactions. The
  bootstrap intervals shrink as 1/sqrt(N): docs/RESULTS.md gives them at N = 1,024.
- **morris**: r elementary-effect trajectories on a 4-level grid (SALib.sample.morris),
  r (D + 1) runs, r = --runs // (D + 1); r = 10 ... 50 is the usual screening budget. mu*
  = the mean absolute elementary effect (in the score's unit per range of the factor,
  the factor scaled to [0, 1]), sigma = its spread (non-linearity and interactions).

The scores, each as its log10 (a run that leaves the trajectory has errors and peaks
decades above the others, which would otherwise make every index the variance of a few
outliers): the late tracking error max_i max_(t >= 5.6 s) |e_i| (spacerobot.scoring), the
peak base vibration max |q_b| and the peak torque max |tau|. A run that does not reach the
stop time has no late error: it gets the largest late error of the runs that do (censored;
the report counts them), so that the estimators, which need a value for every point of
the design, still see it as bad.

Writes OUT/sensitivity.csv (method, score, factor, index, value, 95 % interval),
OUT/sensitivity.png (the indices with their intervals, one panel per score),
OUT/sensitivity.md (printed too) and OUT/runs.csv (the design's runs, as sweep.csv).
"""

from __future__ import annotations

import csv
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spacerobot import controller_fmu, plant_fmu, runner
from spacerobot.sampling import D_INPUTS, D_MAX, LENGTH_SPREAD, SPREAD, sampler
from spacerobot.scenarios import STEP, STOP
from spacerobot.sweep_report import disturbance_text, write_csv

METHODS = ("morris", "sobol")
#: Levels of the Morris grid (SALib's default).
MORRIS_LEVELS = 4
#: The scores: (column, name in the report, transform of the column).
SCORES = (
    ("late_e", "log10 late error [log10 rad]", np.log10),
    ("max_q_b", "log10 max |q_b| [log10 m]", np.log10),
    ("max_tau", "log10 max |τ| [log10 N.m]", np.log10),
)


@dataclass
class Sensitivity:
    """The indices of every score: {score: {index name: (values per factor, 95 % half-widths)}}."""

    method: str
    factors: list[str]
    runs: int
    base: int  # Sobol: N base samples; Morris: r trajectories
    indices: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = field(default_factory=dict)
    censored: dict[str, int] = field(default_factory=dict)
    info: dict = field(default_factory=dict)


def problem(controller: str, spread: float, length_spread: float, d_max: float) -> dict:
    """SALib's problem: the drawn quantities and their ranges (module docstring)."""
    names, bounds = [], []
    for name, start, s in sampler(controller, spread, length_spread).parameters:
        names.append(name)
        bounds.append(sorted([start * (1 - s), start * (1 + s)]))
    if d_max > 0:
        names += [f"{n}_amp" for n in D_INPUTS]
        bounds += [[0.0, d_max]] * len(D_INPUTS)
    return {"num_vars": len(names), "names": names, "bounds": bounds}


def design_size(method: str, runs: int, factors: int) -> int:
    """Sobol: the base samples N (a power of 2) with N (D + 2) <= runs; Morris: the
    trajectories r with r (D + 1) <= runs. A ValueError if runs afford too few."""
    if method == "sobol":
        n = 2 ** int(math.floor(math.log2(max(1, runs // (factors + 2)))))
        if n * (factors + 2) > runs or n < 8:
            raise ValueError(f"sobol needs N (D + 2) runs with N >= 8: at least {8 * (factors + 2)} for D = {factors}")
        return n
    if method == "morris":
        r = runs // (factors + 1)
        if r < 2:
            raise ValueError(f"morris needs r (D + 1) runs with r >= 2: at least {2 * (factors + 1)} for D = {factors}")
        return r
    raise ValueError(f"method must be one of {METHODS}, not {method!r}")


def sample(method: str, prob: dict, base: int, seed: int) -> np.ndarray:
    """SALib's design: one row per run."""
    if method == "sobol":
        from SALib.sample import sobol

        return sobol.sample(prob, base, calc_second_order=False, scramble=True, seed=seed)
    from SALib.sample import morris

    return morris.sample(prob, base, num_levels=MORRIS_LEVELS, seed=seed)


def cases(x: np.ndarray, prob: dict, seed: int, disturbance: str) -> list[dict]:
    """The design's points as the sweep's cases (index = the point's row)."""
    out = []
    for i, point in enumerate(x):
        case = {"index": i, "seed": seed, **dict(zip(prob["names"], map(float, point))), "d_shape": disturbance}
        for n in D_INPUTS:
            case.setdefault(f"{n}_amp", 0.0)
        out.append(case)
    return out


def scores(rows) -> tuple[dict[str, np.ndarray], dict[str, int]]:
    """{score column: values per run (transformed)} and {score column: runs censored}."""
    values, censored = {}, {}
    for key, _, transform in SCORES:
        y = np.array([r[key] for r in rows], dtype=float)
        bad = ~np.isfinite(y)
        censored[key] = int(bad.sum())
        if bad.all():
            raise ValueError(f"no run has a {key}: nothing to analyse")
        y[bad] = np.max(y[~bad])
        values[key] = transform(y)
    return values, censored


def analyse(method: str, prob: dict, x: np.ndarray, y: np.ndarray, seed: int) -> dict[str, tuple]:
    """SALib's estimators of one score: {index: (values, 95 % half-widths)}."""
    if method == "sobol":
        from SALib.analyze import sobol

        s = sobol.analyze(prob, y, calc_second_order=False, conf_level=0.95, seed=seed)
        return {"S1": (s["S1"], s["S1_conf"]), "ST": (s["ST"], s["ST_conf"])}
    from SALib.analyze import morris

    s = morris.analyze(prob, x, y, conf_level=0.95, num_levels=MORRIS_LEVELS, seed=seed)
    return {
        "mu_star": (np.asarray(s["mu_star"]), np.asarray(s["mu_star_conf"])),
        "sigma": (np.asarray(s["sigma"]), None),
    }


def run(
    method: str,
    runs: int,
    seed: int = 0,
    plant: str | None = None,
    controller: str | None = None,
    stop_time: float = STOP,
    step: float = STEP,
    spread: float = SPREAD,
    d_max: float = D_MAX,
    disturbance: str = "constant",
    length_spread: float = LENGTH_SPREAD,
    scheduler: str | None = None,
    n_workers: int | None = None,
    progress: bool = True,
    case_timeout: float | None = runner.CASE_TIMEOUT,
) -> tuple[Sensitivity, runner.SweepResult]:
    """The design's runs on the Dask cluster and SALib's indices of every score."""
    if disturbance not in ("constant", "sine"):
        raise ValueError("a sensitivity analysis needs one disturbance shape: constant or sine")
    plant, controller = str(plant or plant_fmu()), str(controller or controller_fmu())
    prob = problem(controller, spread, length_spread, d_max)
    base = design_size(method, runs, prob["num_vars"])
    x = sample(method, prob, base, seed)
    study = dict(seed=seed, first=0, spread=spread, length_spread=length_spread, d_max=d_max, disturbance=disturbance)
    result = runner.run_study(
        cases(x, prob, seed, disturbance),
        plant,
        controller,
        stop_time,
        step,
        scheduler,
        n_workers,
        progress,
        None,
        case_timeout,
        study,
    )
    values, censored = scores(result.rows)
    out = Sensitivity(method, prob["names"], len(x), base, censored=censored, info=result.info)
    for key, _, _ in SCORES:
        out.indices[key] = analyse(method, prob, x, values[key], seed)
    return out, result


def write_table(s: Sensitivity, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["method", "score", "factor", "index", "value", "conf95"])
        for score, by_index in s.indices.items():
            for index, (value, conf) in by_index.items():
                for j, factor in enumerate(s.factors):
                    half = "" if conf is None else repr(float(conf[j]))
                    w.writerow([s.method, score, factor, index, repr(float(value[j])), half])


def _title(s: Sensitivity) -> str:
    i = s.info
    design = f"Sobol, N = {s.base} base samples" if s.method == "sobol" else f"Morris, r = {s.base} trajectories"
    return (
        f"{design}: {s.runs} runs, seed {i['seed']}, nominal lengths ±{i['length_spread'] * 100:g} %, other "
        f"nominal_* ±{i['spread'] * 100:g} %, {disturbance_text(i)}, IFSM, "
        f"{i['stop_time']:g} s at {i['step'] * 1e3:g} ms step"
    )


def markdown(s: Sensitivity, command: str) -> str:
    i = s.info
    out = [
        f"# Global sensitivity ({s.method}, SALib)",
        "",
        f"`{command}` ({time.strftime('%Y-%m-%d %H:%M')}): {_title(s)}.",
        f"Dask: {i['scheduler']}; {i['wall']:.1f} s for the runs ({i['runs_per_s']:.1f} runs/s), "
        f"{i['total_wall']:.1f} s with the cluster's start.",
        "Runs without a late error (did not reach the stop time), given the largest one: "
        + ", ".join(f"{k} {c}" for k, c in s.censored.items())
        + ".",
    ]
    for key, label, _ in SCORES:
        by_index = s.indices[key]
        names = list(by_index)
        first = by_index[names[0]][0]
        order = np.argsort(-np.nan_to_num(first, nan=-np.inf), kind="stable")
        head = " | ".join(f"{n} [95 %]" if by_index[n][1] is not None else n for n in names)
        out += ["", f"## {label}", "", f"| factor | {head} |", "|---|" + "---|" * len(names)]
        for j in order:
            cells = []
            for n in names:
                value, conf = by_index[n]
                cells.append(f"{value[j]:.3g}" + ("" if conf is None else f" ± {conf[j]:.2g}"))
            out.append(f"| {s.factors[j]} | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def plot(s: Sensitivity, path):
    """sensitivity.png: per score, the indices of every factor with their 95 % intervals."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(SCORES), figsize=(5.2 * len(SCORES), 0.32 * len(s.factors) + 2.2), sharey=True)
    y = np.arange(len(s.factors))
    for ax, (key, label, _) in zip(axes, SCORES):
        by_index = s.indices[key]
        names = [n for n in by_index if by_index[n][1] is not None]  # the indices with intervals
        width = 0.8 / len(names)
        for k, n in enumerate(names):
            value, conf = by_index[n]
            ax.barh(y + (k - (len(names) - 1) / 2) * width, value, height=width, xerr=conf, capsize=2, label=n)
        ax.set_title(label, fontsize=10)
        ax.set_xlabel("first-order S1 and total ST" if s.method == "sobol" else "mu* (per range of the factor)")
        ax.grid(True, axis="x", alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
    axes[0].set_yticks(y)
    axes[0].set_yticklabels(s.factors, fontsize=8)
    axes[0].invert_yaxis()
    fig.suptitle(_title(s), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_outputs(s: Sensitivity, result: runner.SweepResult, out, command: str) -> str:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(result.rows, out / "runs.csv")
    write_table(s, out / "sensitivity.csv")
    plot(s, out / "sensitivity.png")
    text = markdown(s, command)
    (out / "sensitivity.md").write_text(text, encoding="utf-8")
    return text
