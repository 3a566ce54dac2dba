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

Metrics per case (definitions in spacerobot.scoring): outcome (ok, or the
plant's / controller's discard / error with the variable it names, nonfinite, ...),
convergence time tconv_i = first time after which |e_i| stays below 0.0199 rad
(scoring.convergence_time) and the system's tconv = max_i tconv_i, the late tracking
error max |e_i| over t >= 5.6 s (scoring.LATE), the final |e_i|, the peak base
vibration max |q_b| (whole run and t >= 2 s, scoring.STEADY), the peak link modal
coordinates |delta11| .. |delta22| after the transient (t >= 2 s) and the peak torque.
Metrics that need the whole run are empty for a run that ended early.

Dask: one code path for both the embedded `distributed.LocalCluster` (processes,
threads_per_worker=1, --n-workers, default: the number of cores) and an existing
scheduler (--scheduler). Each case is one task. A worker process keeps ONE instance of
each FMU per worker thread (a cosim.Session, fmi2Reset between cases) in a module-level
cache keyed by the FMU paths and their mtime/size; a reused instance gives the same
results bit for bit as a fresh one (tests/test_sweep.py). Every worker imports this
package (installed into the worker's Python: `pip install -e python/`), and the FMU paths
must be valid there: true on this machine and on a shared file system; with remote
workers, put the FMUs at the same path there. Writes OUT/sweep.csv (one row per case, floats
written with repr: exact), OUT/sweep.png (distributions, outcome counts) and
OUT/summary.md (counts, percentiles; also printed).

From Python: `spacerobot.sweep.sweep(runs, seed, ..., scheduler=None | "tcp://...")` returns the
rows; a script that starts the LocalCluster needs the `if __name__ == "__main__":` guard
(the workers are spawned processes).
"""

from __future__ import annotations

import argparse
import atexit
import csv
import math
import os
import sys
import threading
import time
import uuid
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np  # noqa: E402

from spacerobot import FMU_HELP, controller_fmu, fmu_argument, plant_fmu  # noqa: E402
from spacerobot.cosim import Master  # noqa: E402
from spacerobot.reproduce import STEP, STOP  # noqa: E402
from spacerobot.scoring import (  # noqa: E402
    JOINT_DEFLECTIONS,
    LATE,
    LINK_MODES,
    STEADY,
    THRESHOLD,
    TORQUES,
    convergence_times,
    final_error,
    late_errors,
    nan_if_none,
    peak,
    peak_of,
    system_convergence_time,
    tracks,
)

SPREAD = 0.2  # +-20 % of each nominal parameter's default (masses, inertias, stiffnesses: estimated)
LENGTH_SPREAD = 0.02  # +-2 % of the nominal lengths (l0, l1, l2: measured on a real robot)
D_MAX = 5.0  # N.m: the paper's disturbance amplitude
DISTURBANCES = ("constant", "sine", "mixed")
D_INPUTS = ("d0", "d1", "d2")
RECORD = ["e0", "e1", "e2", "q_b", "sigma1", "sigma2", *LINK_MODES, *TORQUES]

OUTCOME_COLUMNS = ["status", "t_end", "fmu", "variable"]
METRIC_COLUMNS = (
    [
        "tconv0",
        "tconv1",
        "tconv2",
        "tconv",
        "late_e0",
        "late_e1",
        "late_e2",
        "late_e",
        "final_e",
        "max_q_b",
        "steady_q_b",
    ]
    + [f"steady_{n}" for n in LINK_MODES]
    + ["max_sigma", "max_delta", "max_tau", "steady_tau"]
)
# Not deterministic across machines / clusters (excluded from comparisons):
INFO_COLUMNS = ["message", "wall", "worker", "instance_run"]


# ---------------------------------------------------------------------------- cases


def nominal_parameters(controller: str | None = None) -> dict[str, float]:
    """The controller's `nominal_*` Real parameters and their defaults, in model-description
    order (controller: the FMU's path, default `spacerobot.controller_fmu()`)."""
    from fmpy import read_model_description

    controller = controller or controller_fmu()
    md = read_model_description(controller)
    out = {
        v.name: float(v.start)
        for v in md.modelVariables
        if v.name.startswith("nominal_") and v.type == "Real" and v.causality == "parameter"
    }
    if not out:
        raise ValueError(f"{controller} has no nominal_* Real parameters")
    return out


def lengths(controller: str | None = None) -> set[str]:
    """The `nominal_*` parameters that are lengths (unit m): l0, l1, l2."""
    from fmpy import read_model_description

    return {
        v.name
        for v in read_model_description(controller or controller_fmu()).modelVariables
        if v.name.startswith("nominal_") and v.unit == "m"
    }


def draw_case(
    seed: int,
    index: int,
    nominal: dict[str, float],
    spread: float = SPREAD,
    d_max: float = D_MAX,
    disturbance: str = "constant",
    length_spread: float = LENGTH_SPREAD,
    length_names: frozenset[str] = frozenset({"nominal_l0", "nominal_l1", "nominal_l2"}),
) -> dict:
    """Case `index`: a function of (seed, index) (and of the fixed settings) only. Each
    nominal parameter is its default times 1 + s u with u uniform in [-1, 1] and s =
    `length_spread` for the lengths, `spread` for the others."""
    if disturbance not in DISTURBANCES:
        raise ValueError(f"disturbance must be one of {DISTURBANCES}, not {disturbance!r}")
    rng = np.random.default_rng(np.random.SeedSequence([seed, index]))
    u = rng.uniform(-1.0, 1.0, len(nominal))
    factors = [1.0 + (length_spread if name in length_names else spread) * x for name, x in zip(nominal, u)]
    amplitudes = rng.uniform(0.0, d_max, len(D_INPUTS))
    sine = bool(rng.integers(2))  # drawn always, so that the other draws do not depend on the mode
    shape = disturbance if disturbance != "mixed" else ("sine" if sine else "constant")
    case = {"index": int(index), "seed": int(seed)}
    case.update({name: float(x * f) for (name, x), f in zip(nominal.items(), factors)})
    case["d_shape"] = shape
    case.update({f"{n}_amp": float(a) for n, a in zip(D_INPUTS, amplitudes)})
    return case


def draw_cases(n: int, seed: int = 0, first: int = 0, controller: str | None = None, **kw) -> list[dict]:
    """Cases first .. first+n-1 of `seed` (draw_case) for the controller FMU's nominal_* parameters."""
    controller = controller or controller_fmu()
    nominal = nominal_parameters(controller)
    kw.setdefault("length_names", frozenset(lengths(controller)))
    return [draw_case(seed, i, nominal, **kw) for i in range(first, first + n)]


def disturbance_of(case):
    amps = tuple(case[f"{n}_amp"] for n in D_INPUTS)
    if case["d_shape"] == "constant":
        return lambda t: amps
    if case["d_shape"] == "sine":
        return lambda t: tuple(a * math.sin(t) for a in amps)
    raise ValueError(f"unknown disturbance shape {case['d_shape']!r}")


# ---------------------------------------------------------------------------- one case (on a worker)

_LOCAL = threading.local()  # .sessions: {(plant, controller, stamps): cosim.Session}, per thread
_MASTERS: list[Master] = []  # every Master this process made, closed at exit
_LOCK = threading.Lock()


def _stamp(path):
    st = os.stat(path)
    return st.st_mtime_ns, st.st_size


def session_for(plant: str, controller: str):
    """This thread's cosim.Session for the two FMUs (instantiated once, fmi2Reset per run)."""
    sessions = getattr(_LOCAL, "sessions", None)
    if sessions is None:
        sessions = _LOCAL.sessions = {}
    key = (plant, controller, _stamp(plant), _stamp(controller))
    s = sessions.get(key)
    if s is None:
        for old in [k for k in sessions if k[:2] == key[:2]]:  # an FMU was rebuilt: drop the stale instances
            _forget(sessions, old)
        m = Master(plant, controller, quiet=True)
        with _LOCK:
            _MASTERS.append(m)
        s = sessions[key] = m.session()
    return s


def _forget(sessions, key):
    s = sessions.pop(key, None)
    if s is not None:
        with _LOCK:
            if s.master in _MASTERS:
                _MASTERS.remove(s.master)
        s.master.close()


@atexit.register
def _close_all():
    with _LOCK:
        masters = list(_MASTERS)
        _MASTERS.clear()
    for m in masters:
        try:
            m.close()
        except Exception:
            pass


def case_metrics(r) -> dict:
    """The metrics of one Result (spacerobot.scoring's definitions); NaN where the run ended early."""
    t = r.time
    complete = r.outcome.ok
    nan = float("nan")
    m = {
        "status": r.outcome.status,
        "t_end": float(r.outcome.time if r.outcome.time is not None else t[-1]),
        "fmu": r.outcome.fmu or "",
        "variable": r.outcome.variable or "",
    }
    tconv = convergence_times(r) if complete else [None] * 3
    late = late_errors(r) if complete else [nan] * 3
    for i in range(3):
        m[f"tconv{i}"] = nan_if_none(tconv[i])
    m["tconv"] = nan_if_none(system_convergence_time(tconv))  # all |e_i| below from then on
    for i in range(3):
        m[f"late_e{i}"] = late[i]
    m["late_e"] = max(late) if complete else nan
    m["final_e"] = final_error(r) if complete else nan
    m["max_q_b"] = peak(t, r["q_b"])
    m["steady_q_b"] = peak(t, r["q_b"], STEADY) if complete else nan
    for n in LINK_MODES:
        m[f"steady_{n}"] = peak(t, r[n], STEADY) if complete else nan
    m["max_sigma"] = peak_of(r, JOINT_DEFLECTIONS)
    m["max_delta"] = peak_of(r, LINK_MODES)
    m["max_tau"] = peak_of(r, TORQUES)
    m["steady_tau"] = peak_of(r, TORQUES, STEADY) if complete else nan
    return m


def run_case(
    plant: str,
    controller: str,
    case: dict,
    stop_time: float = STOP,
    step: float = STEP,
    reuse: bool = True,
    settings: dict | None = None,
) -> dict:
    """One closed loop: the drawn nominal parameters into the controller (mode IFSM, and
    `settings`: other controller parameters, e.g. gains), the disturbance into d0..d2; the
    row of the CSV. Never raises for a failing case."""
    row = dict(case)
    params = {k: v for k, v in case.items() if k.startswith("nominal_")}
    params.update(settings or {})
    t0 = time.perf_counter()
    try:
        if reuse:
            session = session_for(plant, controller)
            run, instance_run = session.run, session.runs + 1
        else:
            master = Master(plant, controller, quiet=True)
            run, instance_run = master.run, 1
        try:
            r = run(
                stop_time=stop_time,
                step=step,
                start_values={"controller": {"mode": "IFSM", **params}},
                record=RECORD,
                disturbance=disturbance_of(case),
            )
        finally:
            if not reuse:
                master.close()
        row.update(case_metrics(r))
        row["message"] = " ".join(r.outcome.message.split())[:300]
    except Exception as e:  # a bug or a broken FMU, not a case outcome: report it in the row
        if reuse:
            sessions = getattr(_LOCAL, "sessions", {})
            for key in [k for k in sessions if k[:2] == (plant, controller)]:
                _forget(sessions, key)
        row.update({c: float("nan") for c in METRIC_COLUMNS})
        row.update(
            status="exception", t_end=float("nan"), fmu="", variable="", message=f"{type(e).__name__}: {e}"[:300]
        )
        instance_run = 0
    row["wall"] = time.perf_counter() - t0
    row["worker"] = f"{os.uname().nodename}:{os.getpid()}"
    row["instance_run"] = instance_run
    return row


# ---------------------------------------------------------------------------- Dask


def task(name, *args, **kw):
    """What a worker runs: the function `name` of this module (every worker imports the
    installed package, so its per-thread FMU sessions live in one module)."""
    return globals()[name](*args, **kw)


def worker_check(plant, controller):
    """On a worker: the modules import and both FMUs are there (a clear error otherwise)."""
    missing = [p for p in (plant, controller) if not os.path.isfile(p)]
    return {"host": os.uname().nodename, "pid": os.getpid(), "missing": missing}


@contextmanager
def connect(scheduler: str | None = None, n_workers: int | None = None):
    """A distributed.Client: to `scheduler` if given, else to an embedded LocalCluster
    (n_workers processes, default the number of cores, one thread each)."""
    import logging

    from distributed import Client, LocalCluster

    cluster = None
    if scheduler:
        client = Client(scheduler, timeout="30s")
    else:
        cluster = LocalCluster(
            n_workers=n_workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.ERROR,
        )  # a free port
        client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


@dataclass
class SweepResult:
    rows: list[dict]
    info: dict = field(default_factory=dict)


def run_cases(
    client,
    cases,
    plant=None,
    controller=None,
    stop_time=STOP,
    step=STEP,
    progress=True,
    wait_for_workers=1,
    timeout=60.0,
    run_timeout=None,
) -> SweepResult:
    """Run `cases` as one task each on `client`'s workers; rows in case order.

    timeout: for the first worker to be there; run_timeout: for all the cases (None: no
    limit; a TimeoutError after it, the unfinished tasks cancelled)."""
    from distributed import as_completed

    plant, controller = str(Path(plant or plant_fmu()).resolve()), str(Path(controller or controller_fmu()).resolve())
    client.wait_for_workers(wait_for_workers, timeout=timeout)
    checks = client.run(task, "worker_check", plant, controller)  # also imports the modules on every worker
    bad = {w: c["missing"] for w, c in checks.items() if c["missing"]}
    if bad:
        raise FileNotFoundError(f"FMUs missing on workers (paths must be valid there): {bad}")
    tag = uuid.uuid4().hex[:8]
    t0 = time.perf_counter()
    futures = {
        client.submit(
            task, "run_case", plant, controller, case, stop_time, step, key=f"sweep-{tag}-{case['index']}", pure=False
        ): case
        for case in cases
    }
    rows = {}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(futures), unit="run", desc="sweep", file=sys.stderr)
    try:
        for future in as_completed(futures, timeout=run_timeout):
            case = futures[future]
            try:
                row = future.result()
            except Exception as e:  # the worker process died (e.g. a crash inside an FMU) or similar
                row = dict(
                    case,
                    **{c: float("nan") for c in METRIC_COLUMNS},
                    status="exception",
                    t_end=float("nan"),
                    fmu="",
                    variable="",
                    message=f"{type(e).__name__}: {e}"[:300],
                    wall=float("nan"),
                    worker="",
                    instance_run=0,
                )
            rows[row["index"]] = row
            future.release()
            if bar is not None:
                bar.update()
    except TimeoutError:
        client.cancel([f for f in futures if not f.done()])
        raise
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t0
    ordered = [rows[c["index"]] for c in cases]
    simulated = float(sum(r["t_end"] for r in ordered if not math.isnan(r["t_end"])))
    info = {
        "workers": len(checks),
        "simulated": simulated,  # workers: those there at the start
        "worker_processes": sorted(f"{c['host']}:{c['pid']}" for c in checks.values()),
        "wall": wall,
        "runs_per_s": len(cases) / wall if wall > 0 else float("nan"),
        "stop_time": stop_time,
        "step": step,
        "plant": plant,
        "controller": controller,
    }
    return SweepResult(ordered, info)


def sweep(
    runs: int,
    seed: int = 0,
    first: int = 0,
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
    run_timeout: float | None = None,
) -> SweepResult:
    """Cases first .. first+runs-1 of `seed`, on a LocalCluster or on `scheduler` (same code
    path). plant, controller: the FMUs' paths (default: `spacerobot.plant_fmu()` and
    `controller_fmu()`)."""
    plant, controller = plant or plant_fmu(), controller or controller_fmu()
    cases = draw_cases(
        runs,
        seed,
        first,
        controller,
        spread=spread,
        length_spread=length_spread,
        d_max=d_max,
        disturbance=disturbance,
    )
    t0 = time.perf_counter()
    with connect(scheduler, n_workers) as client:
        result = run_cases(client, cases, plant, controller, stop_time, step, progress, run_timeout=run_timeout)
    result.info.update(
        seed=seed,
        first=first,
        spread=spread,
        length_spread=length_spread,
        d_max=d_max,
        disturbance=disturbance,
        scheduler=scheduler or f"LocalCluster({n_workers or os.cpu_count()} workers)",
        total_wall=time.perf_counter() - t0,
    )
    return result


# ---------------------------------------------------------------------------- outputs


def columns(rows):
    first = rows[0]
    params = [k for k in first if k.startswith("nominal_")]
    return (
        ["index", "seed"]
        + params
        + ["d_shape"]
        + [f"{n}_amp" for n in D_INPUTS]
        + OUTCOME_COLUMNS
        + METRIC_COLUMNS
        + INFO_COLUMNS
    )


def _cell(x):
    if isinstance(x, float):
        return "" if math.isnan(x) else repr(x)  # repr: the shortest string that reads back exactly
    return x


def write_csv(rows, path):
    cols = columns(rows)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for row in rows:
            w.writerow([_cell(row[c]) for c in cols])


def read_csv(path):
    """Rows as dicts, numbers as float/int (empty = NaN): the inverse of write_csv."""
    text = {"seed", "index", "d_shape", "status", "fmu", "variable", "message", "worker", "instance_run"}
    out = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            r = {}
            for k, v in row.items():
                if k in ("index", "seed", "instance_run"):
                    r[k] = int(v)
                elif k in text:
                    r[k] = v
                else:
                    r[k] = float(v) if v != "" else float("nan")
            out.append(r)
    return out


def outcome_label(row):
    return row["status"] + (f" ({row['variable']})" if row["variable"] else "")


def _arr(rows, key):
    return np.array([r[key] for r in rows], dtype=float)


def summary_markdown(result: SweepResult, command: str) -> str:
    rows, info = result.rows, result.info
    n = len(rows)
    ok = [r for r in rows if r["status"] == "ok"]
    counts = {}
    for r in rows:
        counts[outcome_label(r)] = counts.get(outcome_label(r), 0) + 1
    tconv = _arr(ok, "tconv")
    late = _arr(ok, "late_e")
    out = [
        "# Monte Carlo sweep of the closed loop (IFSM)",
        "",
        f"`{command}` ({time.strftime('%Y-%m-%d %H:%M')}): {n} cases (index {info['first']} … "
        f"{info['first'] + n - 1}, seed {info['seed']}), {info['stop_time']:g} s at a {info['step'] * 1e3:g} ms "
        f"step; the controller's nominal lengths uniform within ±{info['length_spread'] * 100:g} % and every "
        f"other nominal_* parameter within ±{info['spread'] * 100:g} % of its default "
        f"(plant at the paper's values); disturbance on d0, d1, d2: {info['disturbance']}, amplitude uniform in "
        f"[0, {info['d_max']:g}] N.m per channel.",
        f"Dask: {info['scheduler']}, {info['workers']} worker processes; {info['wall']:.1f} s for the runs "
        f"({info['runs_per_s']:.2f} runs/s; {info['simulated']:.0f} s simulated, as the runs that are discarded "
        f"stop early: {info['simulated'] / info['wall']:.1f} simulated s per s), {info['total_wall']:.1f} s "
        "including the cluster's start.",
        "",
        "## Outcomes",
        "",
        "| outcome | cases | share |",
        "|---|---|---|",
    ]
    for label, c in sorted(counts.items(), key=lambda kv: -kv[1]):
        out.append(f"| {label} | {c} | {100 * c / n:.1f} % |")
    settled = int(np.sum(~np.isnan(tconv)))
    n_track = sum(tracks([x]) for x in late)
    track = (
        f"{n_track} track (max |e_i| < {THRESHOLD} rad for t ≥ {LATE:g} s)"
        if info["stop_time"] > LATE
        else f"none has a late error (the runs end before {LATE:g} s)"
    )
    out += [
        "",
        f"Of the {len(ok)} runs that reached the stop time, {settled} settle (all |e_i| below "
        f"{THRESHOLD} rad up to the end) and {track}.",
        "",
    ]
    if ok:
        out += [
            "## Percentiles over the runs that reached the stop time",
            "",
            "| metric | unit | min | 5 % | 50 % | 95 % | max | n |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for key, unit, what in (
            ("tconv", "s", "convergence time max_i t_i (settled runs)"),
            ("late_e", "rad", f"late tracking error max_i max_(t≥{LATE:g} s) |e_i|"),
            ("final_e", "rad", "final tracking error max_i |e_i(T)|"),
            ("max_q_b", "m", "peak base vibration max |q_b|"),
            ("steady_q_b", "m", f"max |q_b|, t ≥ {STEADY:g} s"),
            *((f"steady_{k}", "m", f"max |{k}|, t ≥ {STEADY:g} s") for k in LINK_MODES),
            ("max_tau", "N.m", "peak torque max |τ|"),
            ("steady_tau", "N.m", f"max |τ|, t ≥ {STEADY:g} s"),
        ):
            x = _arr(ok, key)
            x = x[~np.isnan(x)]
            if len(x) == 0:
                out.append(f"| {what} | {unit} | — | — | — | — | — | 0 |")
                continue
            p = np.percentile(x, [0, 5, 50, 95, 100])
            out.append(f"| {what} | {unit} | " + " | ".join(f"{v:.4g}" for v in p) + f" | {len(x)} |")
    sens = sensitivity(rows)
    if sens:
        out += [
            "",
            "## Which drawn quantity goes with failure (Pearson correlation over all cases)",
            "",
            "| quantity | corr. with outcome ≠ ok | corr. with late error (ok runs) |",
            "|---|---|---|",
        ]
        for name, cf, cl in sens[:8]:
            out.append(f"| {name} | " + " | ".join("—" if math.isnan(c) else f"{c:+.2f}" for c in (cf, cl)) + " |")
    return "\n".join(out) + "\n"


def _corr(x, y):
    k = ~(np.isnan(x) | np.isnan(y))
    if k.sum() < 3 or np.std(x[k]) == 0 or np.std(y[k]) == 0:
        return float("nan")
    return float(np.corrcoef(x[k], y[k])[0, 1])


def sensitivity(rows):
    """[(drawn quantity, corr. with failure, corr. with late_e over ok runs)], most related to failure first."""
    names = [k for k in rows[0] if k.startswith("nominal_")] + [f"{n}_amp" for n in D_INPUTS]
    fail = np.array([r["status"] != "ok" for r in rows], dtype=float)
    ok = [r for r in rows if r["status"] == "ok"]
    res = []
    for name in names:
        cf = _corr(_arr(rows, name), fail)
        cl = _corr(_arr(ok, name), np.log10(_arr(ok, "late_e"))) if len(ok) >= 3 else float("nan")
        res.append((name, cf, cl))
    res.sort(key=lambda x: -(abs(x[1]) if not math.isnan(x[1]) else abs(x[2]) if not math.isnan(x[2]) else -1))
    return res


def _bins(x, logx):
    """30 bins over the finite (and, on a log axis, positive) values of x; 10 if there are none."""
    x = x[~np.isnan(x)]
    if logx:
        x = x[x > 0]
    if len(x) == 0:
        return 10
    lo, hi = float(x.min()), float(x.max())
    if logx:
        return np.logspace(np.log10(lo), np.log10(hi) + 1e-9, 30)
    return np.linspace(lo, hi + 1e-9 * max(1.0, abs(hi)), 30)


def _log_axis(ax):
    """A log x axis with ticks at 1, 2, 5 per decade, labelled as plain numbers."""
    import matplotlib.ticker

    ax.set_xscale("log")
    ax.xaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())


def _hist(ax, series, title, xlabel, logx=False, vline=None, note=""):
    """series: [(label, values, colour)], stacked."""
    series = [(lab, x[~np.isnan(x)], c) for lab, x, c in series]
    series = [(lab, x[x > 0] if logx else x, c) for lab, x, c in series]
    series = [(lab, x, c) for lab, x, c in series if len(x)]
    if series:
        bins = _bins(np.concatenate([x for _, x, _ in series]), logx)
        ax.hist(
            [x for _, x, _ in series],
            bins=bins,
            stacked=True,
            color=[c for *_, c in series],
            label=[lab for lab, *_ in series],
            alpha=0.85,
        )
        if len(series) > 1:
            ax.legend(fontsize=7, loc="upper left")
    if logx:
        _log_axis(ax)
    if vline is not None:
        ax.axvline(vline, color="k", ls=":", lw=1)
    ax.set_title(title, fontsize=10)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("cases")
    if note:
        ax.text(0.98, 0.95, note, transform=ax.transAxes, ha="right", va="top", fontsize=8)
    ax.grid(True, alpha=0.3)


def _metric_histograms(axes, rows):
    """Panels (0, 0) ... (1, 0): convergence time, peak base vibration, late error, link vibration."""
    ok = [r for r in rows if r["status"] == "ok"]
    failed = [r for r in rows if r["status"] != "ok"]
    tconv = _arr(ok, "tconv")
    _hist(
        axes[0, 0],
        [("ok", tconv, "C0")],
        "convergence time (all |e_i| < 0.0199 rad after it)",
        "t_conv [s]",
        note=f"{int(np.sum(np.isnan(tconv)))} of {len(ok)} ok runs never settle",
    )
    _hist(
        axes[0, 1],
        [("ok", _arr(ok, "max_q_b") * 1e3, "C0"), ("not ok (up to its end)", _arr(failed, "max_q_b") * 1e3, "C3")],
        "peak base vibration max |q_b|",
        "max |q_b| [mm]",
        logx=True,
    )
    _hist(
        axes[0, 2],
        [("ok", _arr(ok, "late_e"), "C0")],
        f"late tracking error max_i max_(t≥{LATE:g} s) |e_i|",
        "[rad]",
        logx=True,
        vline=THRESHOLD,
        note="dotted: 0.0199 rad",
    )
    _hist(
        axes[1, 0],
        [(f"|{k}|", _arr(ok, f"steady_{k}") * 1e3, c) for k, c in (("delta11", "C0"), ("delta21", "C1"))],
        f"link vibration max |δ11|, |δ21| for t ≥ {STEADY:g} s (ok runs)",
        "[mm]",
        logx=True,
    )


def _outcome_bars(ax, rows):
    """Panel (1, 1): the number of cases per outcome, most frequent first."""
    counts = {}
    for r in rows:
        counts[outcome_label(r)] = counts.get(outcome_label(r), 0) + 1
    labels = sorted(counts, key=lambda k: -counts[k])
    ax.bar(range(len(labels)), [counts[k] for k in labels], color=["C2" if k == "ok" else "C3" for k in labels])
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, rotation=20, ha="right", fontsize=8)
    ax.set_title(f"outcomes of {len(rows)} cases", fontsize=10)
    ax.set_ylabel("cases")
    ax.grid(True, axis="y", alpha=0.3)


def _failure_share(ax, rows, controller):
    """Panel (1, 2): share of runs that do not reach the stop time, in 5 bins of the 3 drawn
    quantities most related to it."""
    defaults = nominal_parameters(controller)
    fail = np.array([r["status"] != "ok" for r in rows], dtype=float)
    for j, (name, cf, _) in enumerate(sensitivity(rows)[:3]):
        x = _arr(rows, name) / defaults.get(name, 1.0)
        edges = np.linspace(x.min(), x.max() + 1e-12, 6)
        which = np.clip(np.digitize(x, edges) - 1, 0, 4)
        share = [fail[which == b].mean() if np.any(which == b) else np.nan for b in range(5)]
        centres = (edges[:-1] + edges[1:]) / 2
        ax.plot(centres, share, "o-", color=f"C{j}", label=f"{name}, r = {cf:+.2f}")
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel("drawn value / default (amplitudes: N.m)")
    ax.set_ylabel("share not ok")
    ax.set_title("failure share vs the 3 most related draws", fontsize=10)
    ax.legend(fontsize=7, loc="best")
    ax.grid(True, alpha=0.3)


def plot(result: SweepResult, path):
    """sweep.png: the metrics' histograms, the outcomes and the failure share vs the most related draws."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = result.rows
    fig, axes = plt.subplots(2, 3, figsize=(14, 7.5))
    _metric_histograms(axes, rows)
    _outcome_bars(axes[1, 1], rows)
    _failure_share(axes[1, 2], rows, result.info["controller"])
    info = result.info
    fig.suptitle(
        f"Monte Carlo sweep: {len(rows)} cases, seed {info['seed']}, nominal lengths "
        f"±{info['length_spread'] * 100:g} %, other nominal_* ±{info['spread'] * 100:g} %, "
        f"d ({info['disturbance']}) ∈ [0, {info['d_max']:g}] N.m, IFSM, {info['stop_time']:g} s at "
        f"{info['step'] * 1e3:g} ms",
        fontsize=11,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_outputs(result: SweepResult, out, command="spacerobot-sweep"):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(result.rows, out / "sweep.csv")
    plot(result, out / "sweep.png")
    text = summary_markdown(result, command)
    (out / "summary.md").write_text(text)
    return text


# ---------------------------------------------------------------------------- main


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
    p.add_argument("--plant", help=f"the plant FMU ({FMU_HELP})")
    p.add_argument("--controller", help=f"the controller FMU ({FMU_HELP})")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    if args.runs < 1 or args.seed < 0 or args.first < 0:
        p.error("--runs must be >= 1, --seed and --first >= 0")
    if args.scheduler and args.n_workers:
        p.error("--n-workers sizes the embedded LocalCluster; with --scheduler the workers are the scheduler's")
    args.plant = fmu_argument(p, args.plant, plant_fmu)
    args.controller = fmu_argument(p, args.controller, controller_fmu)
    command = "spacerobot-sweep " + " ".join(argv if argv is not None else sys.argv[1:])
    result = sweep(
        args.runs,
        args.seed,
        args.first,
        args.plant,
        args.controller,
        args.stop,
        args.step,
        args.spread,
        args.d_max,
        args.disturbance,
        args.length_spread,
        args.scheduler,
        args.n_workers,
        progress=not args.no_progress,
    )
    text = write_outputs(result, args.out, command.strip())
    print(text)
    print(f"wrote {Path(args.out) / 'sweep.csv'}, sweep.png, summary.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
