"""The native engine for Python: `spacerobot._engine.System` (the Rust crate `cosim`,
through pyo3), and what turns `Master.run()`'s arguments into one call of it and its
answer into a `Result`.

The whole loop runs in Rust with the GIL released: opening the FMUs (here: the folders
FMPy extracted), wiring by name, start values by type, Gauss-Seidel from the plant,
signals given as data (spacerobot.signals) or as Python callables, recording with
decimation, and the outcome of a failure. `System` is also the step-by-step API:

    s = System([("plant", "dist/FlexibleSpaceRobot.fmu"), ("controller", "dist/IfsmController.fmu")])
    s.set_coupling("jacobi", connectors="zero")       # or "gauss-seidel", first="controller"
    s.init(stop_time=10.0, start_values={"controller": {"mode": "IFSM"}})
    s.step(1e-3); s.get("q0"); h = s.save_state(); s.restore_state(h)
"""

from __future__ import annotations

import time

from spacerobot import signals as sig
from spacerobot._engine import FmuFailure, System, named_in  # noqa: F401 (re-exported)
from spacerobot.results import ROLES, LogLine, Outcome, Result, bounds_of


def open_system(master) -> System:
    """A System of the Master's two FMUs (on the folders they are extracted to)."""
    return System([(role, master.models[role].unzipdir) for role in ROLES])


def _log(lines) -> list[LogLine]:
    return [LogLine(*line) for line in lines]


def _signals(feeds):
    """The Master's feeds {role: [(names, f)]} as the engine's [(role, names, signal)]."""
    return [(role, list(names), sig.native(f)) for role, fs in feeds.items() for names, f in fs]


def run(master, system: System, keep: bool, feeds, unwired, **kw) -> Result:
    """One run on `system` (`keep`: keep its instances for the next run)."""
    wall0 = time.perf_counter()
    record = list(dict.fromkeys(kw.get("record") or ()))
    r = system.run(
        kw["stop_time"],
        kw["step"],
        start_time=kw["start_time"],
        tolerance=kw.get("tolerance"),
        start_values=kw.get("start_values") or {},
        signals=_signals(feeds),
        record=record,
        bounds=bounds_of(kw.get("bounds")),
        decimate=kw.get("decimate", 1),
        logging_on=kw.get("logging_on", False),
        keep=keep,
        timeout=kw.get("timeout"),
    )
    log = _log(r["log"])
    if kw.get("echo_log"):
        for line in log:
            print(line)
    o = r["outcome"]
    outcome = Outcome(o["status"], o["time"], o["member"], o["function"], o["variable"], o["message"], _log(o["log"]))
    if outcome.fmu and not outcome.log:
        outcome.log = [line for line in log if line.instance == outcome.fmu]
    data = {"time": r["time"], **dict(zip(record, r["columns"]))}
    return Result(
        data=data,
        outcome=outcome,
        wired=list(master.wired),
        unwired=unwired,
        steps=r["steps"],
        step_size=kw["step"],
        wall_time=time.perf_counter() - wall0,
        fmu_time=dict(zip(ROLES, r["fmu_time"])),
        log=log,
        engine="native",
    )


class Session:
    """Persistent instances of a Master's two FMUs in the native engine, reused across runs
    through fmi2Reset (the semantics of the FMPy Session: a member that ended in fmi2Fatal,
    whose reset fails or whose logging changes is instantiated anew). `instantiations` and
    `resets` count the calls per role. One Session per thread."""

    def __init__(self, master):
        self.master = master
        self.system = open_system(master)
        self.runs = 0
        self.closed = False

    def run(self, *args, **kw) -> Result:
        """One co-simulation on the reused instances; the arguments of `Master.run()` (but `reuse`)."""
        if self.closed:
            raise RuntimeError("the session is closed")
        self.runs += 1
        return self.master._run(self, *args, **kw)

    @property
    def instantiations(self):
        return {r: self.system.lifecycle_counts(r)[0] for r in ROLES}

    @property
    def resets(self):
        return {r: self.system.lifecycle_counts(r)[1] for r in ROLES}

    def close(self):
        self.system.terminate()
        self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
