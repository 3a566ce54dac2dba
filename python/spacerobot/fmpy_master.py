"""The FMPy master: the same fixed-step loop as the native engine (spacerobot._engine),
through FMPy's ctypes bindings, kept as the independent cross-check (`Master(...,
engine="fmpy")`; tests/test_engine.py asserts that both give the same numbers bit for bit).

Each communication point t_k = t0 + k*h, Gauss-Seidel from the plant:

    plant's signals -> read plant outputs -> set controller inputs -> controller's signals
    -> read controller outputs -> set plant inputs -> record -> doStep both

An FMU error (FMICallException), a non-finite value or a user bound ends the run early and
becomes an `Outcome`. The log is captured through FMPy's logger proxy.
"""

from __future__ import annotations

import ctypes
import itertools
import math
import shutil
import time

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

from spacerobot import _engine
from spacerobot.results import ROLES, STATUS_LABELS, LogLine, Outcome, Result, bounds_of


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


class Model:
    """A model description (FMPy's) with name lookups, and the FMU extracted (no instance)."""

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
        self._names = list(self.vars)

    def variable_in(self, text):
        """The model variable named earliest in `text` (whole-word match), if any: the
        engine's rule (cosim::outcome::named_in)."""
        return _engine.named_in(text, self._names)

    def unit(self, name):
        v = self.vars[name]
        return v.unit or (v.declaredType.unit if v.declaredType is not None else None)

    def cleanup(self):
        shutil.rmtree(self.unzipdir, ignore_errors=True)


class _Instance:
    """An FMU2Slave with preallocated ctypes buffers and timed calls."""

    def __init__(self, model: Model, logger: _Logger, logging_on: bool):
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

    def __init__(self, master):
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


def run(
    master,
    session,
    *,
    stop_time,
    step,
    start_time,
    start_values,
    record,
    disturbance,
    disturbance_inputs,
    signals,
    bounds,
    tolerance,
    logging_on,
    echo_log,
    decimate,
    timeout,
) -> Result:
    """One run of `master`'s pair through FMPy (`session`: reused instances, or None); the
    arguments of `Master.run` (where their defaults are), all given."""
    wall0 = time.perf_counter()
    start_values = start_values or {}
    if timeout is not None and not (math.isfinite(timeout) and timeout > 0):
        raise ValueError(f"timeout = {timeout}: it must be a finite number of seconds > 0")
    n_steps = int(round((stop_time - start_time) / step))
    if n_steps < 1 or not math.isclose(
        start_time + n_steps * step, stop_time, rel_tol=0, abs_tol=1e-9 * max(1.0, abs(stop_time))
    ):
        raise ValueError(f"(stop_time - start_time) = {stop_time - start_time} is not a multiple of step = {step}")
    feeds = master._feeds(disturbance, disturbance_inputs, signals)
    unwired = master._unwired(feeds)
    run = _Run(master, feeds, record, bounds, n_steps, decimate)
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
        run.simulate(start_time, step, n_steps, decimate, None if timeout is None else (wall0 + timeout, timeout))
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
        wired=list(master.wired),
        unwired=unwired,
        steps=run.steps if run.phase == "step" else 0,
        step_size=step,
        wall_time=time.perf_counter() - wall0,
        fmu_time={r: i.elapsed for r, i in run.inst.items()},
        log=logger.lines,
        engine="fmpy",
    )


OTHER = {"plant": "controller", "controller": "plant"}


class _Run:
    """One co-simulation of a Master's pair: the instances, the exchange buffers and the
    recording. `Master._run` calls, in order: instantiate, setup, initialize, simulate."""

    def __init__(self, master, feeds, record, bounds, n_steps, decimate):
        self.master = master
        self.models = master.models
        self.logger: _Logger | None = None  # set by Master._run
        self.feeds = feeds
        self.record_keys = list(dict.fromkeys(record))
        self.recorded = [master.resolve(k) for k in self.record_keys]
        self.bounds = [(master.resolve(k), lo, hi) for k, lo, hi in bounds_of(bounds)]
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
        for role, var in self.recorded + [rv for rv, _, _ in self.bounds]:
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
        for (role, var), lo, hi in self.bounds:
            self.checks.append((role, self.index[role].get(var), var, lo, hi))
        self.phase = "setup"
        for role in ROLES:
            self.call(
                role, self.inst[role].fmu.setupExperiment, tolerance=tolerance, startTime=start_time, stopTime=stop_time
            )
            for name, value in (start_values.get(role) or {}).items():
                self.inst[role].set_start(name, value)

    def feed(self, role, t):
        """The external signals into `role`'s inputs at t."""
        self.current = role
        for buf, f in self.feed_buffers[role]:
            buf[2][:] = f(t)
            self.inst[role].set_real(buf)

    def send(self, src, t, check):
        """`src`'s outputs into the other FMU's inputs of the same names."""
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

    def exchange(self, t, check=True):
        """Gauss-Seidel from the plant: each FMU's signals, then its outputs into the other
        (the controller may have direct feedthrough), then the bounds."""
        for role in ROLES:
            self.feed(role, t)
            self.send(role, t, check)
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

    def simulate(self, start_time, step, n_steps, decimate, deadline=None):
        """At each communication point: exchange, record, then fmi2DoStep both; `deadline`:
        (perf_counter time, limit [s]), read every _engine.TIMEOUT_CHECK points as the native engine does."""
        self.phase = "step"
        for k in range(n_steps + 1):
            self.steps = k
            self.t = start_time + k * step
            if deadline is not None and k % _engine.TIMEOUT_CHECK == 0 and time.perf_counter() > deadline[0]:
                message = f"the run took longer than its limit of {deadline[1]:.3f} s (wall clock)"
                raise _Stop(Outcome("timeout", self.t, None, None, None, message))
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
