"""spacerobot.sweep (the Monte Carlo sweep on Dask) and cosim's instance reuse (fmi2Reset).

What is compared, and why the comparisons are exact:
- A sweep through a REAL `dask scheduler` and two `dask worker` processes (started here
  on 127.0.0.1, free ports, `--nworkers 1 --nthreads 1`, no dashboard, stopped at the end
  also on failure) against the same cases on an embedded LocalCluster with one worker:
  every outcome and metric must be equal bit for bit. The two runs distribute the cases
  differently, and each worker reuses one instance per FMU across its cases (fmi2Reset),
  so the reuse history differs: any state that survived a reset would show. Neither
  FMU has randomness or depends on wall time, so there is nothing to tolerate.
- A few of those rows against `run_case(reuse=False)` in this process (fresh instances,
  no Dask): equal bit for bit too.
- Reuse = fresh at the level of cosim.Master: a sequence of runs on one Session (default,
  a diverging IFSM-NV run, drawn parameters with a disturbance, an fmi2Error at
  initialisation, a run stopped by a bound, the default again) against a fresh instance
  per run: every recorded sample and the outcome identical; one instantiation per FMU.
- The command line (`spacerobot-sweep ... --scheduler ...`): its CSV has one row per
  case, the expected columns, and reads back (floats are written with repr) equal to the
  rows of the in-process sweep; the plot and summary.md are written.
- The draws: case i depends on (seed, i) only, within +-20 % and [0, 5] N.m.
- `--sensitivity morris --runs 200`: SALib's indices with intervals for every score and factor.
Runs here stop at 6 s (the command's default is the paper's 10 s) to keep the file fast;
of the 20 cases of seed 7, runs that are discarded before 6 s and runs that reach it both occur.
"""

import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from spacerobot import scoring, sweep
from spacerobot.cosim import Master

STOP = 6.0  # s, shorter than the paper's 10 s: the test budget
# Nominal models drawn within +-40 % (lengths too), so that the 20 cases have both outcomes:
# at the sweep's own spreads nearly every case tracks.
SPREADS = {"spread": 0.4, "length_spread": 0.4}
SEED = 7
N = 20
# s for all 20 cases, a wide margin over their measured time (docs/PERFORMANCE.md, "Monte Carlo sweep on Dask"):
# a hung worker fails the test instead of hanging it
RUN_TIMEOUT = 120.0
HERE = Path(__file__).resolve().parent
DASK = Path(sys.executable).with_name("dask")


# ------------------------------------------------------------------ helpers


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def equal(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b


def differences(rows_a, rows_b):
    """(index, column, a, b) for every deterministic cell that differs."""
    assert len(rows_a) == len(rows_b)
    out = []
    for a, b in zip(rows_a, rows_b):
        cols = [c for c in a if c not in sweep.INFO_COLUMNS]
        assert set(cols) == {c for c in b if c not in sweep.INFO_COLUMNS}
        out += [(a["index"], c, a[c], b[c]) for c in cols if not equal(a[c], b[c])]
    return out


def stop_process_group(proc, timeout=15.0):
    """SIGTERM to the dask CLI process this test started (it closes its worker process
    gracefully), then SIGKILL to its whole process group if anything is left after `timeout`."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout)
    # Children of the group (the nanny's worker process) must be gone too.
    deadline = time.monotonic() + timeout
    while True:
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            return
        if time.monotonic() > deadline:
            os.killpg(proc.pid, signal.SIGKILL)
            time.sleep(0.5)
            return
        time.sleep(0.1)


# ------------------------------------------------------------------ a real scheduler and two workers


@pytest.fixture(scope="module")
def scheduler(request, tmp_path_factory):
    """tcp://127.0.0.1:PORT of a `dask scheduler` with two `dask worker` processes (1 process, 1 thread each)."""
    if not DASK.exists():
        pytest.fail(f"{DASK} is missing: pip install 'distributed' (tests/requirements.txt)")
    tmp = tmp_path_factory.mktemp("dask")
    (tmp / "tmp").mkdir()
    env = dict(os.environ, TMPDIR=str(tmp / "tmp"))  # the workers' extracted FMUs land here
    env.pop("PYTHONPATH", None)  # the workers import the installed package, not a path
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = []

    def start(name, args):
        log = open(tmp / f"{name}.log", "w")
        p = subprocess.Popen(
            [str(DASK), *args], cwd=tmp, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
        )
        procs.append((name, p, tmp / f"{name}.log"))
        return p

    def stop_all():
        for _, p, _ in reversed(procs):  # workers first, then the scheduler
            stop_process_group(p)

    request.addfinalizer(stop_all)
    start(
        "scheduler",
        ["scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard", "--idle-timeout", "600"],
    )
    for k in range(2):
        start(
            f"worker{k}",
            [
                "worker",
                address,
                "--nworkers",
                "1",
                "--nthreads",
                "1",
                "--host",
                "127.0.0.1",
                "--no-dashboard",
                "--death-timeout",
                "60",
                "--local-directory",
                str(tmp / f"w{k}"),
            ],
        )
    from distributed import Client

    deadline = time.monotonic() + 60
    while True:
        dead = [(n, log.read_text()) for n, p, log in procs if p.poll() is not None]
        assert not dead, f"a dask process exited: {dead}"
        try:
            with Client(address, timeout="2s") as c:
                c.wait_for_workers(2, timeout=max(1.0, deadline - time.monotonic()))
                break
        except (OSError, TimeoutError):
            if time.monotonic() > deadline:
                logs = {n: log.read_text()[-2000:] for n, _, log in procs}
                pytest.fail(f"the scheduler and 2 workers did not come up in 60 s: {logs}")
            time.sleep(0.5)
    yield {"address": address, "procs": procs, "tmp": tmp / "tmp", "stop": stop_all}


@pytest.fixture(scope="module")
def distributed_run(scheduler, plant_fmu, controller_fmu):
    return sweep.sweep(
        N,
        SEED,
        plant=plant_fmu,
        controller=controller_fmu,
        stop_time=STOP,
        **SPREADS,
        scheduler=scheduler["address"],
        progress=False,
        run_timeout=RUN_TIMEOUT,
    )


# ------------------------------------------------------------------ (1) distributed = LocalCluster = serial


def test_a_real_scheduler_gives_the_localcluster_results_bit_for_bit(
    distributed_run, scheduler, plant_fmu, controller_fmu
):
    ext = distributed_run
    assert len(ext.rows) == N and [r["index"] for r in ext.rows] == list(range(N))
    assert ext.info["workers"] == 2
    pids = {int(w.split(":")[1]) for w in ext.info["worker_processes"]}
    assert os.getpid() not in pids and len(pids) == 2
    # Both workers ran cases, each on ONE instance pair: its cases are runs 1, 2, ... of it.
    by_worker = {}
    for r in ext.rows:
        by_worker.setdefault(r["worker"], []).append(r["instance_run"])
    assert len(by_worker) == 2, by_worker
    for runs in by_worker.values():
        assert sorted(runs) == list(range(1, len(runs) + 1)), by_worker
    statuses = {r["status"] for r in ext.rows}
    assert "ok" in statuses and statuses - {"ok"}, f"the 20 cases should have both outcomes: {statuses}"
    assert "exception" not in statuses, [r["message"] for r in ext.rows if r["status"] == "exception"]

    local = sweep.sweep(
        N,
        SEED,
        plant=plant_fmu,
        controller=controller_fmu,
        stop_time=STOP,
        **SPREADS,
        n_workers=1,
        progress=False,
        run_timeout=RUN_TIMEOUT,
    )
    assert local.info["workers"] == 1
    assert max(r["instance_run"] for r in local.rows) == N  # one worker: all 20 on one instance pair
    assert differences(ext.rows, local.rows) == []

    # Fresh instances in this process, no Dask: a discarded case, an ok one, and the last case.
    picks = [
        next(r for r in ext.rows if r["status"] != "ok"),
        next(r for r in ext.rows if r["status"] == "ok"),
        ext.rows[-1],
    ]
    cases = sweep.draw_cases(N, SEED, controller=controller_fmu, **SPREADS)
    serial = [sweep.run_case(plant_fmu, controller_fmu, cases[r["index"]], STOP, reuse=False) for r in picks]
    assert differences(picks, serial) == []


# ------------------------------------------------------------------ (2) the command: CSV, plot, summary


def test_the_command_writes_csv_plot_and_summary(distributed_run, scheduler, tmp_path, plant_fmu, controller_fmu):
    out = tmp_path / "sweep"
    cmd = [
        str(Path(sys.executable).with_name("spacerobot-sweep")),
        "--runs",
        str(N),
        "--seed",
        str(SEED),
        "--stop",
        str(STOP),
        "--spread",
        str(SPREADS["spread"]),
        "--length-spread",
        str(SPREADS["length_spread"]),
        "--scheduler",
        scheduler["address"],
        "--out",
        str(out),
        "--no-progress",
        "--plant",
        plant_fmu,
        "--controller",
        controller_fmu,
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-4000:]

    rows = sweep.read_csv(out / "sweep.csv")
    assert len(rows) == N
    names = [v.name for v in read_model_description(controller_fmu).modelVariables if v.name.startswith("nominal_")]
    assert len(names) == 14
    expected = (
        ["index", "seed"]
        + names
        + ["d_shape", "d0_amp", "d1_amp", "d2_amp"]
        + sweep.OUTCOME_COLUMNS
        + sweep.METRIC_COLUMNS
        + sweep.INFO_COLUMNS
    )
    assert list(rows[0]) == expected
    # The CSV reads back exactly as the in-process sweep of the same cases.
    assert differences(rows, distributed_run.rows) == []

    from PIL import Image

    with Image.open(out / "sweep.png") as im:
        assert im.format == "PNG" and im.size[0] >= 1000 and im.size[1] >= 600
    summary = (out / "summary.md").read_text()
    assert summary in done.stdout
    # The class of each row, from its status and late errors, is the CSV's outcome column.
    late = lambda r: [r[f"late_e{i}"] for i in range(3)]  # noqa: E731
    assert [r["outcome"] for r in rows] == [scoring.outcome_class(r["status"], late(r)) for r in rows]
    # The first line is the tracking share with its interval; the table lists every class.
    k = sum(r["outcome"] == "tracks" for r in rows)
    assert summary.splitlines()[2].startswith(f"**Tracks: {scoring.Share(k, N)}**"), summary[:400]
    for name, label in scoring.CLASSES:
        assert f"| {label} | {sum(r['outcome'] == name for r in rows)} | " in summary, label
    assert "## Percentiles" in summary and f"{N} cases" in summary
    assert "## What goes with failure" in summary


def test_a_morris_screening_gives_indices_with_intervals(tmp_path, plant_fmu, controller_fmu):
    """`spacerobot-sweep --sensitivity morris --runs 200`: SALib's design run on a LocalCluster,
    the indices of every score and factor, with their intervals."""
    out = tmp_path / "morris"
    cmd = [str(Path(sys.executable).with_name("spacerobot-sweep")), "--sensitivity", "morris", "--runs", "200"]
    cmd += [
        "--n-workers",
        "2",
        "--out",
        str(out),
        "--no-progress",
        "--plant",
        plant_fmu,
        "--controller",
        controller_fmu,
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-4000:]
    import csv

    with open(out / "sensitivity.csv", newline="") as f:
        table = list(csv.DictReader(f))
    factors = {r["factor"] for r in table}
    assert len(factors) == 17  # the 14 nominal_* and the 3 disturbance amplitudes
    mu = [r for r in table if r["index"] == "mu_star"]
    assert {r["score"] for r in mu} == {"late_e", "max_q_b", "max_tau"} and len(mu) == 3 * 17
    assert all(math.isfinite(float(r["value"])) and float(r["conf95"]) >= 0 for r in mu)
    assert any(float(r["value"]) > 0 for r in mu)
    runs = sweep.read_csv(out / "runs.csv")
    assert len(runs) == 11 * 18  # r = 200 // (17 + 1) trajectories of D + 1 points
    text = (out / "sensitivity.md").read_text()
    assert text in done.stdout and "Morris, r = 11 trajectories: 198 runs" in text


# ------------------------------------------------------------------ (3) reuse through fmi2Reset = fresh


def test_a_reused_instance_gives_a_fresh_instances_results_bit_for_bit(plant_fmu, controller_fmu):
    record = sweep.RECORD + ["q0", "q1", "q2", "qh0", "qh1", "qh2", "s0", "s1", "s2", "qd0", "sigma1", "T_fixed"]
    case = sweep.draw_cases(1, SEED, controller=controller_fmu)[0]
    drawn = {k: v for k, v in case.items() if k.startswith("nominal_")}
    runs = [
        ("default", {}, None, None),
        ("IFSM-NV (discarded at 0.19 s)", {"mode": "IFSM_NV"}, None, None),
        ("drawn parameters, disturbance", {"mode": "IFSM", **drawn}, sweep.disturbance_of(case), None),
        ("fmi2Error at initialisation", {"nominal_m0": -1.0}, None, None),
        ("stopped by a bound", {}, None, {"q_b": 5e-3}),
        ("default again", {}, None, None),
    ]
    seen = set()
    with Master(plant_fmu, controller_fmu, quiet=True) as m:
        for label, ctl, dist, bounds in runs:
            kw = dict(
                stop_time=2.0,
                step=1e-3,
                start_values={"controller": ctl},
                record=record,
                disturbance=dist,
                bounds=bounds,
            )
            reused = m.run(reuse=True, **kw)
            fresh = m.run(**kw)
            seen.add(fresh.outcome.status)
            for a in ("status", "time", "fmu", "function", "variable", "message"):
                assert getattr(reused.outcome, a) == getattr(fresh.outcome, a), (label, a)
            assert reused.steps == fresh.steps, label
            assert set(reused.data) == set(fresh.data)
            for k in fresh.data:
                assert np.array_equal(reused[k], fresh[k]), (label, k)  # bit-identical (no NaN in recordings)
        s = m.session()
        assert s.instantiations == {"plant": 1, "controller": 1}
        assert s.resets == {"plant": len(runs) - 1, "controller": len(runs) - 1}
    assert seen == {"ok", "discard", "error", "bound"}, seen


# ------------------------------------------------------------------ the draws


def test_case_i_depends_on_seed_and_i_only(controller_fmu):
    nominal = sweep.nominal_parameters(controller_fmu)
    md = {
        v.name: float(v.start)
        for v in read_model_description(controller_fmu).modelVariables
        if v.name.startswith("nominal_")
    }
    assert nominal == md
    a = sweep.draw_cases(12, 3, controller=controller_fmu)
    b = sweep.draw_cases(4, 3, first=8, controller=controller_fmu)
    assert a[8:] == b
    assert sweep.draw_cases(12, 3, controller=controller_fmu) == a
    c = sweep.draw_cases(12, 4, controller=controller_fmu)
    assert all(x["nominal_m0"] != y["nominal_m0"] for x, y in zip(a, c))
    factors = np.array([[case[n] / nominal[n] for n in nominal] for case in a + c])
    assert np.all((factors >= 0.8) & (factors <= 1.2)) and factors.min() < 0.85 and factors.max() > 1.15
    amps = np.array([[case[f"d{j}_amp"] for j in range(3)] for case in a + c])
    assert np.all((amps >= 0) & (amps <= 5)) and amps.max() > 4
    assert {case["d_shape"] for case in a} == {"constant"}
    mixed = sweep.draw_cases(12, 3, controller=controller_fmu, disturbance="mixed")
    assert {case["d_shape"] for case in mixed} == {"constant", "sine"}
    assert [x["nominal_m0"] for x in mixed] == [x["nominal_m0"] for x in a]  # the shape is drawn last


# ------------------------------------------------------------------ last: stopping cleans up


def test_the_workers_stop_cleanly_and_leave_no_extracted_fmus(scheduler, distributed_run):
    scheduler["stop"]()
    for name, p, _log in scheduler["procs"]:
        assert p.poll() is not None, name
    left = [d for d in scheduler["tmp"].iterdir() if (d / "modelDescription.xml").exists()]
    assert left == [], left
