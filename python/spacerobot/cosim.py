"""A small fixed-step FMI 2.0 Co-Simulation master for two FMUs wired by name (FMPy).

    spacerobot-cosim dist/FlexibleSpaceRobot.fmu dist/IfsmController.fmu \\
        --set controller.mode=3 --stop 10 --step 1e-3 --record q0,e0,tau0 --csv run.csv

Any two FMI 2.0 CS FMUs work: every output of one FMU is connected to the input of the
other FMU that has the same name (and type); nothing is assumed about the models beyond
their model descriptions. One FMU is the "plant" (outputs read first), the other the
"controller" (may have direct feedthrough). Each communication point t_k = t0 + k*h:

    read plant outputs -> set controller inputs -> read controller outputs
    -> set plant inputs (and external signals, e.g. disturbances) -> record -> doStep both

An FMU error (FMICallException), a non-finite value or a user bound ends the run early
and becomes an `Outcome` (status, time, FMU, variable, message, captured log lines)
instead of a traceback. The log is captured through FMPy's logger proxy.

By default every `Master.run()` instantiates both FMUs and frees them at the end. For
many runs of the same pair (parameter studies, spacerobot.sweep) `Master.run(..., reuse=True)`
or a `Master.session()` keeps ONE instance of each FMU and calls fmi2Reset between runs
(FMPy's parameter-variation pattern: instantiate once, then per run reset,
setupExperiment, start values, enter/exit initialisation, step); the results are the
same as with fresh instances (tests/test_sweep.py checks bit-identity).
"""

from __future__ import annotations

import argparse
import ctypes
import itertools
import math
import re
import shutil
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException, printLogMessage
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Real,
    fmi2ValueReference,
)

ROLES = ("plant", "controller")
STATUS_LABELS = ["ok", "warning", "discard", "error", "fatal", "pending"]


@dataclass
class LogLine:
    """One message an FMU sent to the logger callback."""

    instance: str
    status: str
    category: str
    message: str

    def __str__(self):
        return f"[{self.instance}] {self.status.upper()} {self.category}: {self.message}"


@dataclass
class Outcome:
    """How a run ended.

    status: "ok" (reached the stop time), "warning" never (warnings are only logged),
    "discard" / "error" / "fatal" (an FMI call returned that status), "nonfinite" (an
    exchanged or recorded value was NaN/inf), "bound" (a user bound was violated).
    """

    status: str = "ok"
    time: float | None = None  # communication point at which it happened
    fmu: str | None = None  # role: "plant" or "controller"
    function: str | None = None  # the FMI function that failed, if any
    variable: str | None = None  # the variable named by the FMU's log or by the check
    message: str = ""
    log: list[LogLine] = field(default_factory=list)  # the log lines of the failing FMU

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def diverged(self) -> bool:
        return not self.ok

    def __str__(self):
        if self.ok:
            return "ok"
        where = f" in {self.fmu}" if self.fmu else ""
        what = f" ({self.variable})" if self.variable else ""
        when = f" at t = {self.time:.4f} s" if self.time is not None else ""
        return f"{self.status}{where}{when}{what}: {self.message}"


@dataclass
class Result:
    """Recorded signals (`result["q0"]`, `result.time`), the outcome and timings."""

    data: dict[str, np.ndarray]
    outcome: Outcome
    wired: list[tuple[str, str, str]]  # (from role, to role, name)
    unwired: dict[str, list[str]]  # role -> inputs that nothing feeds
    steps: int  # doStep pairs completed
    step_size: float
    wall_time: float  # whole run incl. instantiation and initialisation [s]
    fmu_time: dict[str, float]  # role -> time spent inside that FMU's calls [s]
    log: list[LogLine]

    @property
    def time(self) -> np.ndarray:
        return self.data["time"]

    def __getitem__(self, name):
        return self.data[name]

    def __contains__(self, name):
        return name in self.data

    def summary(self) -> str:
        fmu = ", ".join(f"{r} {t:.2f} s" for r, t in self.fmu_time.items())
        return (
            f"{self.outcome}; {self.steps} steps of {self.step_size:g} s; wall {self.wall_time:.2f} s "
            f"(inside FMU calls: {fmu})"
        )


class _Logger:
    """Log lines of the FMUs of one run, captured through one process-wide logger.

    FMPy's logger proxy (which formats the varargs in C) keeps ONE global target: every
    call of addLoggerProxy replaces it for all FMUs in the process. So the target is a
    single module-level dispatcher, installed once and never freed, that routes each
    message by the componentEnvironment of the instance (one id per run) and prints any
    other message as FMPy's default logger does.
    """

    _active: dict[int, _Logger] = {}
    _ids = itertools.count(1)

    def __init__(self, echo=False):
        self.lines: list[LogLine] = []
        self.echo = echo
        self.id = next(self._ids)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = _DISPATCH
        self.callbacks.allocateMemory = _CALLOC
        self.callbacks.freeMemory = _FREE
        self.callbacks.componentEnvironment = self.id
        _add_logger_proxy(self.callbacks)
        self._active[self.id] = self

    def close(self):
        self._active.pop(self.id, None)

    def append(self, instance, status, category, message):
        line = LogLine(
            instance=(instance or b"").decode("utf-8", "replace"),
            status=STATUS_LABELS[status] if 0 <= status < len(STATUS_LABELS) else str(status),
            category=(category or b"").decode("utf-8", "replace"),
            message=(message or b"").decode("utf-8", "replace"),
        )
        self.lines.append(line)
        if self.echo:
            print(line)

    def of(self, instance):
        return [line for line in self.lines if line.instance == instance]


def _dispatch(env, instance, status, category, message):
    logger = _Logger._active.get(env or 0)
    if logger is None:
        printLogMessage(env, instance, status, category, message)
    else:
        logger.append(instance, status, category, message)


_DISPATCH = fmi2CallbackLoggerTYPE(_dispatch)  # module level: alive as long as the process
_CALLOC = fmi2CallbackAllocateMemoryTYPE(calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(free)


def _add_logger_proxy(callbacks):
    try:
        from fmpy.logging import addLoggerProxy
    except Exception as e:  # pragma: no cover - FMPy without its compiled logger proxy
        print(f"cosim: FMPy's logger proxy is unavailable ({e}); log messages keep their format strings")
        return
    addLoggerProxy(ctypes.byref(callbacks))


class _Model:
    """A model description with name lookups (no instance)."""

    def __init__(self, path, role):
        self.path = str(path)
        self.role = role
        self.md = read_model_description(self.path)
        if self.md.fmiVersion != "2.0" or self.md.coSimulation is None:
            raise ValueError(f"{path}: not an FMI 2.0 Co-Simulation FMU")
        self.unzipdir = extract(self.path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.outputs = [v.name for v in self.md.modelVariables if v.causality == "output"]
        self.inputs = [v.name for v in self.md.modelVariables if v.causality == "input"]
        # Longest first, so that "q0_dot" is named before "q0" when both occur in a message.
        self._names_by_length = sorted(self.vars, key=len, reverse=True)

    def variable_in(self, text):
        """The model variable named earliest in `text` (whole-word match), if any."""
        best = None
        for name in self._names_by_length:
            m = re.search(r"(?<![\w(])" + re.escape(name) + r"(?![\w)])", text)
            if m and (best is None or m.start() < best[0]):
                best = (m.start(), name)
        return best[1] if best else None

    def unit(self, name):
        v = self.vars[name]
        return v.unit or (v.declaredType.unit if v.declaredType is not None else None)

    def cleanup(self):
        shutil.rmtree(self.unzipdir, ignore_errors=True)


class _Instance:
    """An FMU2Slave with preallocated ctypes buffers and timed calls."""

    def __init__(self, model: _Model, logger: _Logger, logging_on: bool):
        self.model = model
        self.role = model.role
        self.elapsed = 0.0
        self.fmu = FMU2Slave(
            guid=model.md.guid,
            unzipDirectory=model.unzipdir,
            modelIdentifier=model.md.coSimulation.modelIdentifier,
            instanceName=model.role,
        )
        self.call(self.fmu.instantiate, callbacks=logger.callbacks, loggingOn=logging_on)

    def call(self, f, *args, **kw):
        t = time.perf_counter()
        try:
            return f(*args, **kw)
        finally:
            self.elapsed += time.perf_counter() - t

    def real_buffer(self, names):
        """(vr array, value array, numpy view of the values) for fast get/set of `names`."""
        n = len(names)
        vrs = (fmi2ValueReference * n)(*[self.model.vars[x].valueReference for x in names])
        values = (fmi2Real * n)()
        view = np.ctypeslib.as_array(values) if n else np.zeros(0)
        return vrs, values, view

    def get_real(self, buf):
        vrs, values, view = buf
        if len(vrs):
            self.call(self.fmu.fmi2GetReal, self.fmu.component, vrs, len(vrs), values)
        return view

    def set_real(self, buf):
        vrs, values, _ = buf
        if len(vrs):
            self.call(self.fmu.fmi2SetReal, self.fmu.component, vrs, len(vrs), values)

    def set_start(self, name, value):
        """A start value or parameter, typed from the model description (Enumeration items by name)."""
        v = self.model.vars.get(name)
        if v is None:
            raise KeyError(f"{self.role} has no variable {name!r}")
        vr = [v.valueReference]
        if v.type == "Real":
            self.call(self.fmu.setReal, vr, [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            if isinstance(value, str) and v.declaredType is not None:
                items = {i.name: int(i.value) for i in v.declaredType.items}
                if value not in items:
                    raise KeyError(f"{self.role}.{name}: {value!r} is not one of {sorted(items)}")
                value = items[value]
            self.call(self.fmu.setInteger, vr, [int(value)])
        elif v.type == "Boolean":
            self.call(self.fmu.setBoolean, vr, [bool(value)])
        elif v.type == "String":
            self.call(self.fmu.setString, vr, [str(value)])
        else:
            raise TypeError(f"{self.role}.{name}: unsupported type {v.type}")

    def get_value(self, name):
        v = self.model.vars[name]
        vr = [v.valueReference]
        if v.type == "Real":
            return self.call(self.fmu.getReal, vr)[0]
        if v.type in ("Integer", "Enumeration"):
            return self.call(self.fmu.getInteger, vr)[0]
        if v.type == "Boolean":
            return self.call(self.fmu.getBoolean, vr)[0]
        return self.call(self.fmu.getString, vr)[0]

    def free(self, terminate=True):
        if terminate:
            try:
                self.call(self.fmu.terminate)
            except Exception:
                pass  # after fmi2Error only fmi2FreeInstance is allowed
        try:
            self.call(self.fmu.freeInstance)
        except Exception:
            pass


class Session:
    """Persistent instances of a Master's two FMUs, reused across runs through fmi2Reset.

    `session.run(...)` takes the arguments of `Master.run()`. The first run instantiates
    both FMUs; every later run calls fmi2Reset on each (allowed also after fmi2Error and
    fmi2Discard, not after fmi2Fatal: FMI 2.0 Sec. 4.2.4) instead, then proceeds as a fresh run
    (setupExperiment, start values, initialisation, steps). At the end of a run each
    instance is terminated (as a fresh run does before freeing it), except one that
    returned fmi2Error (its only allowed calls are reset and free) or fmi2Fatal (freed
    and instantiated anew at the next run, as is one whose reset fails or whose
    `logging_on` changes). `instantiations` and `resets` count the calls per role.
    Not thread-safe: use one Session per thread. `close()` (or Master.close()) frees
    the instances.
    """

    def __init__(self, master: Master):
        self.master = master
        self.logger = _Logger()
        self.instances: dict[str, _Instance] = {}
        self._logging_on: dict[str, bool] = {}
        self.instantiations = {r: 0 for r in ROLES}
        self.resets = {r: 0 for r in ROLES}
        self.runs = 0
        self.closed = False

    def run(self, *args, **kw) -> Result:
        """One co-simulation on the reused instances; the arguments of `Master.run()` (but `reuse`)."""
        if self.closed:
            raise RuntimeError("the session is closed")
        return self.master._run(self, *args, **kw)

    def _begin(self, echo_log):
        self.logger.lines = []
        self.logger.echo = echo_log
        self.runs += 1

    def _acquire(self, role, logging_on):
        """The instance of `role`, reset (or instantiated); raises FMICallException if that fails."""
        i = self.instances.get(role)
        if i is not None and self._logging_on[role] != logging_on:
            self._drop(role, terminate=False)
            i = None
        if i is not None:
            i.elapsed = 0.0
            try:
                i.call(i.fmu.reset)
                self.resets[role] += 1
                return i
            except FMICallException:
                self._drop(role, terminate=False)  # instantiate anew below
        i = _Instance(self.master.models[role], self.logger, logging_on)
        self.instances[role] = i
        self._logging_on[role] = logging_on
        self.instantiations[role] += 1
        return i

    def _end(self, outcome, phase):
        """After a run: terminate what may be terminated, free what ended in fmi2Fatal."""
        for role, i in list(self.instances.items()):
            failed = outcome.fmu == role and outcome.status in ("error", "fatal")
            if failed and outcome.status == "fatal":
                self._drop(role, terminate=False)
            elif not failed and phase == "step":
                try:
                    i.call(i.fmu.terminate)
                except FMICallException:
                    pass  # the next run resets it (or instantiates anew if that fails)

    def _drop(self, role, terminate):
        i = self.instances.pop(role, None)
        if i is not None:
            i.free(terminate=terminate)

    def close(self):
        for role in list(self.instances):
            self._drop(role, terminate=False)
        self.logger.close()
        self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class _Stop(Exception):
    def __init__(self, outcome):
        self.outcome = outcome


class Master:
    """Two CS FMUs, the wiring between them, and `run()` for repeated co-simulations.

    `record` names are resolved to the FMU that outputs them (else the one that has the
    variable); "plant.x" / "controller.x" pick one explicitly.
    """

    def __init__(self, plant: str, controller: str, quiet: bool = False):
        self.models = {"plant": _Model(plant, "plant"), "controller": _Model(controller, "controller")}
        self.quiet = quiet
        self._session: Session | None = None
        self.wired: list[tuple[str, str, str]] = []
        self.unit_mismatch: list[str] = []
        for src, dst in (("plant", "controller"), ("controller", "plant")):
            a, b = self.models[src], self.models[dst]
            for name in a.outputs:
                if name in b.inputs:
                    if a.vars[name].type != b.vars[name].type:
                        self.unit_mismatch.append(
                            f"{name}: type {a.vars[name].type} -> {b.vars[name].type} (not wired)"
                        )
                        continue
                    self.wired.append((src, dst, name))
                    ua, ub = a.unit(name), b.unit(name)
                    if ua and ub and ua != ub:
                        self.unit_mismatch.append(f"{name}: unit {ua} ({src}) -> {ub} ({dst})")
        fed = {(dst, n) for _, dst, n in self.wired}
        self.unwired_by_wiring = {r: [n for n in m.inputs if (r, n) not in fed] for r, m in self.models.items()}
        for msg in self.unit_mismatch:
            self._warn(f"cosim: warning: {msg}")

    def _warn(self, msg):
        if not self.quiet:
            print(msg)

    def session(self) -> Session:
        """The Master's persistent Session (created on first use): what `run(reuse=True)` uses."""
        if self._session is None or self._session.closed:
            self._session = Session(self)
        return self._session

    def close(self):
        if self._session is not None:
            self._session.close()
        for m in self.models.values():
            m.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def resolve(self, name):
        """(role, variable) for a record name."""
        if "." in name and name.split(".", 1)[0] in ROLES:
            role, var = name.split(".", 1)
            if var not in self.models[role].vars:
                raise KeyError(f"{role} has no variable {var!r}")
            return role, var
        for role in ROLES:
            if name in self.models[role].outputs:
                return role, name
        for role in ROLES:
            if name in self.models[role].vars:
                return role, name
        raise KeyError(f"neither FMU has a variable {name!r}")

    def run(
        self,
        stop_time: float = 10.0,
        step: float = 1e-3,
        start_time: float = 0.0,
        start_values: Mapping[str, Mapping[str, object]] | None = None,
        record: Sequence[str] = (),
        disturbance: Callable[[float], Sequence[float]] | None = None,
        disturbance_inputs: Sequence[str] = ("d0", "d1", "d2"),
        signals: Mapping[str, Callable[[float], float]] | None = None,
        bounds: Mapping[str, float | tuple[float, float]] | None = None,
        tolerance: float | None = None,
        logging_on: bool = False,
        echo_log: bool = False,
        decimate: int = 1,
        reuse: bool = False,
    ) -> Result:
        """Co-simulate from start_time to stop_time with communication step `step`.

        start_values: {"plant": {...}, "controller": {...}} set before initialisation.
        disturbance: t -> values for the plant inputs `disturbance_inputs` (held over a step).
        signals: {"plant.x" or "controller.x" or "x": t -> value} for other unwired inputs.
        bounds: {name: limit on |value|, or (lo, hi)} on recorded/exchanged variables.
        decimate: keep every n-th communication point in the recording (the last always).
        reuse: run on the persistent instances of `self.session()` (fmi2Reset between runs)
            instead of instantiating and freeing both FMUs.
        """
        return self._run(
            session=self.session() if reuse else None,
            stop_time=stop_time,
            step=step,
            start_time=start_time,
            start_values=start_values,
            record=record,
            disturbance=disturbance,
            disturbance_inputs=disturbance_inputs,
            signals=signals,
            bounds=bounds,
            tolerance=tolerance,
            logging_on=logging_on,
            echo_log=echo_log,
            decimate=decimate,
        )

    def _run(
        self,
        session,
        stop_time=10.0,
        step=1e-3,
        start_time=0.0,
        start_values=None,
        record=(),
        disturbance=None,
        disturbance_inputs=("d0", "d1", "d2"),
        signals=None,
        bounds=None,
        tolerance=None,
        logging_on=False,
        echo_log=False,
        decimate=1,
    ) -> Result:
        wall0 = time.perf_counter()
        start_values = start_values or {}
        unknown = set(start_values) - set(ROLES)
        if unknown:
            raise KeyError(f"start_values keys must be 'plant'/'controller', not {sorted(unknown)}")
        n_steps = int(round((stop_time - start_time) / step))
        if n_steps < 1 or not math.isclose(
            start_time + n_steps * step, stop_time, rel_tol=0, abs_tol=1e-9 * max(1.0, abs(stop_time))
        ):
            raise ValueError(f"(stop_time - start_time) = {stop_time - start_time} is not a multiple of step = {step}")
        feeds = self._feeds(disturbance, disturbance_inputs, signals)
        unwired = self._unwired(feeds)
        run = _Run(self, feeds, record, bounds, n_steps, decimate)
        if session is None:
            logger = _Logger(echo=echo_log)
        else:
            session._begin(echo_log)
            logger = session.logger
        run.logger = logger
        outcome = Outcome()
        try:
            run.instantiate(session, logging_on)
            run.setup(tolerance, start_time, stop_time, start_values)
            run.initialize(start_time)
            run.simulate(start_time, step, n_steps, decimate)
        except _Stop as stop:
            outcome = stop.outcome
        except FMICallException as e:
            outcome = run.failure(e, start_time)
        finally:
            if session is None:
                for i in run.inst.values():
                    i.free(terminate=outcome.status not in ("error", "fatal"))
                logger.close()
            else:
                session._end(outcome, run.phase)
        if outcome.fmu and not outcome.log:
            outcome.log = logger.of(outcome.fmu)
        return Result(
            data=run.recording(),
            outcome=outcome,
            wired=list(self.wired),
            unwired=unwired,
            steps=run.steps if run.phase == "step" else 0,
            step_size=step,
            wall_time=time.perf_counter() - wall0,
            fmu_time={r: i.elapsed for r, i in run.inst.items()},
            log=logger.lines,
        )

    def _feeds(self, disturbance, disturbance_inputs, signals):
        """The external signals into unwired inputs: {role: [(input names, t -> values)]}."""
        feeds = {r: [] for r in ROLES}
        if disturbance is not None:
            missing = [n for n in disturbance_inputs if n not in self.models["plant"].inputs]
            if missing:
                raise KeyError(f"the plant has no inputs {missing} for the disturbance")
            feeds["plant"].append((list(disturbance_inputs), disturbance))
        by_role = {r: [] for r in ROLES}
        for key, f in (signals or {}).items():
            role, name = self.resolve(key)
            if name not in self.models[role].inputs:
                raise KeyError(f"{role}.{name} is not an input")
            by_role[role].append((name, f))
        for role, pairs in by_role.items():
            if pairs:
                fs = [f for _, f in pairs]
                feeds[role].append(([n for n, _ in pairs], lambda t, fs=fs: [f(t) for f in fs]))
        return feeds

    def _unwired(self, feeds):
        """The inputs neither the wiring nor an external signal feeds (warned about)."""
        fed = {(r, n) for r, fs in feeds.items() for names, _ in fs for n in names}
        unwired = {r: [n for n in names if (r, n) not in fed] for r, names in self.unwired_by_wiring.items()}
        for role, names in unwired.items():
            if names:
                self._warn(f"cosim: warning: {role} inputs left unwired (at their start values): {', '.join(names)}")
        return unwired


OTHER = {"plant": "controller", "controller": "plant"}


class _Run:
    """One co-simulation of a Master's pair: the instances, the exchange buffers and the
    recording. `Master._run` calls, in order: instantiate, setup, initialize, simulate."""

    def __init__(self, master: Master, feeds, record, bounds, n_steps, decimate):
        self.master = master
        self.models = master.models
        self.logger: _Logger | None = None  # set by Master._run
        self.feeds = feeds
        self.record_keys = list(dict.fromkeys(record))
        self.recorded = [master.resolve(k) for k in self.record_keys]
        self.bounds = [(master.resolve(k), bound) for k, bound in (bounds or {}).items()]
        n_rec = n_steps // decimate + 1 + (1 if n_steps % decimate else 0)
        self.data = {k: np.full(n_rec, np.nan) for k in ["time", *self.record_keys]}
        self.rows = 0
        self.inst: dict[str, _Instance] = {}
        self.phase = "instantiate"
        self.current = None  # role whose call is in progress, for error attribution
        self.t = 0.0
        self.steps = 0

    def call(self, role, f, *args, **kw):
        self.current = role
        return self.inst[role].call(f, *args, **kw)

    def instantiate(self, session, logging_on):
        for role in ROLES:
            self.current = role
            if session is None:
                self.inst[role] = _Instance(self.models[role], self.logger, logging_on)
            else:
                self.inst[role] = session._acquire(role, logging_on)

    def setup(self, tolerance, start_time, stop_time, start_values):
        """Exchange buffers, then fmi2SetupExperiment and the start values."""
        wired = self.master.wired
        # Per FMU: the Real outputs it feeds (read in one call, with the watched values after them).
        self.sends = {r: [n for s, _, n in wired if s == r and self.models[r].vars[n].type == "Real"] for r in ROLES}
        self.sends_other = {
            r: [n for s, _, n in wired if s == r and self.models[r].vars[n].type != "Real"] for r in ROLES
        }
        watch = {r: [] for r in ROLES}
        for role, var in self.recorded + [rv for rv, _ in self.bounds]:
            v = self.models[role].vars[var]
            # Inputs are read by name after they are set; everything else with the outputs.
            if v.type == "Real" and v.causality != "input" and var not in self.sends[role] + watch[role]:
                watch[role].append(var)
        self.read_names = {r: self.sends[r] + watch[r] for r in ROLES}
        self.read = {r: self.inst[r].real_buffer(self.read_names[r]) for r in ROLES}
        self.index = {r: {n: i for i, n in enumerate(self.read_names[r])} for r in ROLES}
        # The receiver's buffer shares the sender's value array (the first len(sends) values).
        self.write = {}
        for src in ROLES:
            vars_dst = self.models[OTHER[src]].vars
            vrs = (fmi2ValueReference * len(self.sends[src]))(*[vars_dst[n].valueReference for n in self.sends[src]])
            self.write[src] = (vrs, self.read[src][1], None)
        self.feed_buffers = {r: [(self.inst[r].real_buffer(names), f) for names, f in self.feeds[r]] for r in ROLES}
        self.checks = []
        for (role, var), b in self.bounds:
            lo, hi = (-abs(b), abs(b)) if np.isscalar(b) else (float(b[0]), float(b[1]))
            self.checks.append((role, self.index[role].get(var), var, lo, hi))
        self.phase = "setup"
        for role in ROLES:
            self.call(
                role, self.inst[role].fmu.setupExperiment, tolerance=tolerance, startTime=start_time, stopTime=stop_time
            )
            for name, value in (start_values.get(role) or {}).items():
                self.inst[role].set_start(name, value)

    def send(self, src, t, check):
        """`src`'s outputs into the other FMU's inputs of the same names, then that FMU's
        external signals."""
        self.current = src
        values = self.inst[src].get_real(self.read[src])
        if check:
            _check_finite(values, self.read_names[src], src, t)
        dst = OTHER[src]
        self.current = dst
        receiver = self.inst[dst]
        receiver.set_real(self.write[src])
        for n in self.sends_other[src]:
            receiver.set_start(n, self.inst[src].get_value(n))
        for buf, f in self.feed_buffers[dst]:
            buf[2][:] = f(t)
            receiver.set_real(buf)

    def exchange(self, t, check=True):
        """plant -> controller (which may have direct feedthrough), controller -> plant, bounds."""
        self.send("plant", t, check)
        self.send("controller", t, check)
        for role, i, var, lo, hi in self.checks:
            x = self.value(role, i, var)
            if not lo <= x <= hi:
                raise _Stop(Outcome("bound", t, role, None, var, f"{var} = {x:.6g} outside [{lo:g}, {hi:g}]"))

    def value(self, role, index, var):
        return self.read[role][2][index] if index is not None else self.inst[role].get_value(var)

    def store(self, t):
        self.data["time"][self.rows] = t
        for key, (role, var) in zip(self.record_keys, self.recorded):
            self.data[key][self.rows] = self.value(role, self.index[role].get(var), var)
        self.rows += 1

    def initialize(self, start_time):
        """Exchange the start values in Initialization Mode, so that a controller sees the
        plant's initial state before fmi2ExitInitializationMode."""
        self.phase = "initialization"
        self.t = start_time
        for role in ROLES:
            self.call(role, self.inst[role].fmu.enterInitializationMode)
        self.exchange(start_time, check=False)
        for role in ROLES:
            self.call(role, self.inst[role].fmu.exitInitializationMode)

    def simulate(self, start_time, step, n_steps, decimate):
        """At each communication point: exchange, record, then fmi2DoStep both."""
        self.phase = "step"
        for k in range(n_steps + 1):
            self.steps = k
            self.t = start_time + k * step
            self.exchange(self.t)
            if k % decimate == 0 or k == n_steps:
                self.store(self.t)
            if k == n_steps:
                break
            for role in ROLES:
                self.call(role, self.inst[role].fmu.doStep, self.t, step)

    def failure(self, e: FMICallException, start_time) -> Outcome:
        """The outcome of an FMI call that failed, with the failing FMU's last log message."""
        status = STATUS_LABELS[e.status] if 0 <= e.status < len(STATUS_LABELS) else str(e.status)
        role = self.current
        lines = self.logger.of(role) if role else self.logger.lines
        message = next(
            (line.message for line in reversed(lines) if line.status != "ok"), lines[-1].message if lines else ""
        )
        variable = self.models[role].variable_in(message) if role and message else None
        outcome = Outcome(
            status, self.t if self.phase == "step" else start_time, role, e.function, variable, message or str(e), lines
        )
        if self.phase != "step":
            outcome.message = f"during {self.phase}: {outcome.message}"
        return outcome

    def recording(self):
        return {key: v[: self.rows] for key, v in self.data.items()}


def _check_finite(values, names, role, t):
    if not np.all(np.isfinite(values)):
        bad = [n for n, x in zip(names, values) if not math.isfinite(x)]
        raise _Stop(Outcome("nonfinite", t, role, None, bad[0], f"non-finite {', '.join(bad)} from {role}"))


def wiring(plant: str, controller: str) -> list[tuple[str, str, str]]:
    """(from role, to role, name) for every output of one FMU that feeds the input of the
    same name and type of the other: the Master's rule, for other importers' set-ups."""
    with Master(plant, controller, quiet=True) as m:
        return list(m.wired)


def cosimulate(plant: str, controller: str, quiet: bool = False, **kw) -> Result:
    """One run: `Master(plant, controller).run(**kw)`, cleaning up the extracted FMUs."""
    with Master(plant, controller, quiet=quiet) as m:
        return m.run(**kw)


def constant(values):
    """A disturbance t -> values, constant."""
    v = tuple(float(x) for x in values)
    return lambda t: v


def _parse_sets(items):
    out = {"plant": {}, "controller": {}}
    for item in items or []:
        key, _, value = item.partition("=")
        role, _, name = key.partition(".")
        if role not in out or not name or not value:
            raise SystemExit(f"--set {item!r}: expected plant.NAME=VALUE or controller.NAME=VALUE")
        try:
            out[role][name] = int(value) if re.fullmatch(r"[+-]?\d+", value) else float(value)
        except ValueError:
            out[role][name] = value  # an enumeration item name or a string
    return out


def main(argv=None):
    head, _, rest = __doc__.partition("\n\n")
    p = argparse.ArgumentParser(
        description=head + " Wires every output to the input of the same name.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=rest,
    )
    p.add_argument("plant", help="FMU whose outputs are read first (e.g. dist/FlexibleSpaceRobot.fmu)")
    p.add_argument("controller", help="the other FMU (may have direct feedthrough, e.g. dist/IfsmController.fmu)")
    p.add_argument("--stop", type=float, default=10.0, help="stop time [s] (default 10)")
    p.add_argument("--step", type=float, default=1e-3, help="communication step [s] (default 1e-3)")
    p.add_argument("--set", action="append", metavar="ROLE.NAME=VALUE", help="start value / parameter (repeatable)")
    p.add_argument("--disturbance", metavar="D0,D1,D2", help="constant values for the plant inputs d0,d1,d2")
    p.add_argument("--record", default="", help="comma-separated variables to record (default: every wired one)")
    p.add_argument("--csv", help="write the recording to this CSV file")
    p.add_argument("--log", action="store_true", help="debug logging on and echo every log line")
    args = p.parse_args(argv)

    with Master(args.plant, args.controller) as m:
        record = [r for r in args.record.split(",") if r] or [n for _, _, n in m.wired]
        dist = constant([float(x) for x in args.disturbance.split(",")]) if args.disturbance else None
        print("wired: " + ", ".join(f"{s}.{n} -> {d}" for s, d, n in m.wired))
        r = m.run(
            stop_time=args.stop,
            step=args.step,
            start_values=_parse_sets(args.set),
            record=record,
            disturbance=dist,
            logging_on=args.log,
            echo_log=args.log,
        )
    print(r.summary())
    for line in r.outcome.log[-5:]:
        print(f"  {line}")
    if args.csv:
        names = list(r.data)
        np.savetxt(
            args.csv, np.column_stack([r.data[n] for n in names]), delimiter=",", header=",".join(names), comments=""
        )
        print(f"wrote {args.csv}")
    for name in record[:8]:
        if len(r[name]):
            print(f"  {name}: final {r[name][-1]:.6g}, max |.| {np.max(np.abs(r[name])):.6g}")
    return 0 if r.outcome.ok else 1


if __name__ == "__main__":
    sys.exit(main())
