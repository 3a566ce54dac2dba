"""Running cases (spacerobot.sampling's dicts) as closed loops, one Dask task each: the
sweep's and the tuner's runs.

`run_case` is one closed loop and its row (spacerobot.scoring's metrics); `run_cases` and
`sweep` spread cases over a `connect`ed client's workers. A worker process keeps one
cosim.Session (one instance of each FMU, fmi2Reset between cases) per worker thread, keyed
by the FMU paths and their mtime/size; `task` is what the workers run, by the name of a
function of this module (every worker imports the installed package).
"""

from __future__ import annotations

import atexit
import math
import os
import sys
import threading
import time
import uuid
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from spacerobot import controller_fmu, plant_fmu
from spacerobot.cosim import Master
from spacerobot.disturbances import disturbance
from spacerobot.sampling import D_INPUTS, D_MAX, LENGTH_SPREAD, SPREAD, draw_cases
from spacerobot.scenarios import STEP, STOP
from spacerobot.scoring import (
    JOINT_DEFLECTIONS,
    LINK_MODES,
    STEADY,
    TORQUES,
    convergence_times,
    final_error,
    late_errors,
    nan_if_none,
    outcome_class,
    peak,
    peak_of,
    system_convergence_time,
)

#: s: the default wall-clock limit of one run, far above what a run takes on either engine
#: (docs/PERFORMANCE.md): past it the run's class is "timeout".
CASE_TIMEOUT = 60.0

RECORD = ["e0", "e1", "e2", "q_b", "sigma1", "sigma2", *LINK_MODES, *TORQUES]

# outcome: spacerobot.scoring's class; status: how the run ended (the engine's status).
OUTCOME_COLUMNS = ["outcome", "status", "t_end", "fmu", "variable"]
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


def disturbance_of(case):
    """The case's disturbance on d0, d1, d2 (spacerobot.disturbances, by its d_shape)."""
    return disturbance(case["d_shape"], [case[f"{n}_amp"] for n in D_INPUTS])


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
        "outcome": "",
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
    m["outcome"] = outcome_class(r.outcome.status, late)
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
    timeout: float | None = CASE_TIMEOUT,
) -> dict:
    """One closed loop: the drawn nominal parameters into the controller (mode IFSM, and
    `settings`: other controller parameters, e.g. gains), the disturbance into d0..d2; the
    row of the CSV. Never raises for a failing case. timeout: the run's wall-clock limit [s]."""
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
                timeout=timeout,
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
        row.update(_exception_columns(e))
        instance_run = 0
    row["wall"] = time.perf_counter() - t0
    row["worker"] = f"{os.uname().nodename}:{os.getpid()}"
    row["instance_run"] = instance_run
    return row


def _exception_columns(e: BaseException) -> dict:
    """The outcome and metric columns of a case that raised `e` instead of running (a bug, a
    broken FMU or a lost worker): class FMU error, status "exception", no metrics."""
    return {
        **{c: float("nan") for c in METRIC_COLUMNS},
        "outcome": outcome_class("exception", []),
        "status": "exception",
        "t_end": float("nan"),
        "fmu": "",
        "variable": "",
        "message": f"{type(e).__name__}: {e}"[:300],
    }


def run_chunk(
    plant: str,
    controller: str,
    cases: list[dict],
    stop_time: float = STOP,
    step: float = STEP,
    settings=None,
    timeout: float | None = CASE_TIMEOUT,
):
    """`run_case` for each of `cases` (one Dask task for several runs: a task costs the
    scheduler and the worker a few milliseconds, a run of the native engine about ten)."""
    return [run_case(plant, controller, c, stop_time, step, settings=settings, timeout=timeout) for c in cases]


def chunks(items: list, workers: int, per_worker: int = 8, largest: int = 16) -> list[list]:
    """`items` in consecutive chunks: about `per_worker` chunks per worker (so that the
    workers stay busy to the end), at most `largest` items each."""
    size = max(1, min(largest, math.ceil(len(items) / max(1, workers * per_worker))))
    return [items[i : i + size] for i in range(0, len(items), size)]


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


def _lost(case, e):
    """The row of a case whose task did not come back."""
    return dict(
        case,
        **_exception_columns(e),
        wall=float("nan"),
        worker="",
        instance_run=0,
    )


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
    case_timeout=CASE_TIMEOUT,
) -> SweepResult:
    """Run `cases` on `client`'s workers, in chunks of consecutive cases (`chunks`, one
    task each); rows in case order.

    timeout: for the first worker to be there; run_timeout: for all the cases (None: no
    limit; a TimeoutError after it, the unfinished tasks cancelled); case_timeout: the
    wall-clock limit of each run (its class is "timeout" past it)."""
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
            task,
            "run_chunk",
            plant,
            controller,
            chunk,
            stop_time,
            step,
            timeout=case_timeout,
            key=f"sweep-{tag}-{chunk[0]['index']}",
            pure=False,
        ): chunk
        for chunk in chunks(list(cases), len(checks))
    }
    rows = {}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(cases), unit="run", desc="sweep", file=sys.stderr)
    try:
        for future in as_completed(futures, timeout=run_timeout):
            chunk = futures[future]
            try:
                got = future.result()
            except Exception as e:  # the worker process died (e.g. a crash inside an FMU) or similar
                got = [_lost(case, e) for case in chunk]
            for row in got:
                rows[row["index"]] = row
            future.release()
            if bar is not None:
                bar.update(len(chunk))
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
        "case_timeout": case_timeout,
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
    case_timeout: float | None = CASE_TIMEOUT,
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
    study = dict(
        seed=seed, first=first, spread=spread, length_spread=length_spread, d_max=d_max, disturbance=disturbance
    )
    return run_study(
        cases,
        plant,
        controller,
        stop_time,
        step,
        scheduler,
        n_workers,
        progress,
        run_timeout,
        case_timeout,
        study,
    )


def run_study(
    cases, plant, controller, stop_time, step, scheduler, n_workers, progress, run_timeout, case_timeout, study: dict
) -> SweepResult:
    """`cases` on a `connect`ed cluster (run_cases); the result's info gets `study` (how the
    cases were drawn: seed, first, spreads, d_max, disturbance), the scheduler and the wall
    time with the cluster's start. The sweep's and the sensitivity analysis's runs."""
    t0 = time.perf_counter()
    with connect(scheduler, n_workers) as client:
        result = run_cases(
            client,
            cases,
            plant,
            controller,
            stop_time,
            step,
            progress,
            run_timeout=run_timeout,
            case_timeout=case_timeout,
        )
    result.info.update(
        study,
        scheduler=scheduler or f"LocalCluster({n_workers or os.cpu_count()} workers)",
        total_wall=time.perf_counter() - t0,
    )
    return result
