"""A fixed-step FMI 2.0 Co-Simulation master for two FMUs wired by name.

    spacerobot-cosim dist/FlexibleSpaceRobot.fmu dist/IfsmController.fmu \\
        --set controller.mode=3 --stop 10 --step 1e-3 --record q0,e0,tau0 --csv run.csv

Any two FMI 2.0 CS FMUs work: every output of one FMU is connected to the input of the
other FMU that has the same name (and type); nothing is assumed about the models beyond
their model descriptions. One FMU is the "plant" (outputs read first), the other the
"controller" (may have direct feedthrough). Each communication point t_k = t0 + k*h,
Gauss-Seidel from the plant:

    plant's signals -> read plant outputs -> set controller inputs -> controller's signals
    -> read controller outputs -> set plant inputs -> record -> doStep both

Two engines run this loop: "native" (the default: the Rust engine spacerobot._engine,
the whole run in one call) and "fmpy" (FMPy's ctypes bindings, the independent
cross-check, spacerobot.fmpy_master). They give the same numbers bit for bit
(tests/test_engine.py). Signals (disturbances, references) are data, `constant`, `sine`
and `table` of spacerobot.signals, or any callable `t -> values`.

An FMU error, a non-finite value or a user bound ends the run early and becomes an
`Outcome` (status, time, FMU, variable, message, captured log lines) instead of a
traceback.

By default every `Master.run()` instantiates both FMUs and frees them at the end. For
many runs of the same pair (parameter studies, spacerobot.sweep) `Master.run(..., reuse=True)`
or a `Master.session()` keeps ONE instance of each FMU and calls fmi2Reset between runs
(FMPy's parameter-variation pattern); the results are the same as with fresh instances
(tests/test_sweep.py checks bit-identity).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping, Sequence

from spacerobot import engine as native
from spacerobot import fmpy_master
from spacerobot.results import ROLES, STATUS_LABELS, LogLine, Outcome, Result  # noqa: F401 (the API)
from spacerobot.signals import constant, isdata, sine, table  # noqa: F401 (the API)

ENGINES = ("native", "fmpy")


class Master:
    """Two CS FMUs, the wiring between them, and `run()` for repeated co-simulations.

    `record` names are resolved to the FMU that outputs them (else the one that has the
    variable); "plant.x" / "controller.x" pick one explicitly. `engine`: "native" (default)
    or "fmpy". The wiring is the engine's rule (by equal names and type) for both.
    """

    def __init__(self, plant: str, controller: str, quiet: bool = False, engine: str = "native"):
        if engine not in ENGINES:
            raise ValueError(f"engine must be one of {ENGINES}, not {engine!r}")
        self.engine = engine
        self.models = {
            "plant": fmpy_master.Model(plant, "plant"),
            "controller": fmpy_master.Model(controller, "controller"),
        }
        self.quiet = quiet
        self._session = None
        self._system = native.open_system(self)
        self.wired: list[tuple[str, str, str]] = list(self._system.wiring)
        self.unit_mismatch: list[str] = list(self._system.warnings)
        self.unwired_by_wiring = {r: self._system.unwired[r] for r in ROLES}
        for msg in self.unit_mismatch:
            self._warn(f"cosim: warning: {msg}")

    def _warn(self, msg):
        if not self.quiet:
            print(msg)

    def session(self):
        """The Master's persistent Session (created on first use): what `run(reuse=True)` uses."""
        if self._session is None or self._session.closed:
            self._session = native.Session(self) if self.engine == "native" else fmpy_master.Session(self)
        return self._session

    def close(self):
        if self._session is not None:
            self._session.close()
        self._system.terminate()
        for m in self.models.values():
            m.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def resolve(self, name):
        """(role, variable) for a record name (the engine's rule)."""
        return tuple(self._system.resolve(name))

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
        timeout: float | None = None,
    ) -> Result:
        """Co-simulate from start_time to stop_time with communication step `step`.

        start_values: {"plant": {...}, "controller": {...}} set before initialisation.
        disturbance: a signal (spacerobot.signals, or t -> values) for the plant inputs
            `disturbance_inputs` (held over a step).
        signals: {"plant.x" or "controller.x" or "x": signal (one value) or t -> value}
            for other unwired inputs.
        bounds: {name: limit on |value|, or (lo, hi)} on recorded/exchanged variables.
        decimate: keep every n-th communication point in the recording (the last always).
        reuse: run on the persistent instances of `self.session()` (fmi2Reset between runs)
            instead of instantiating and freeing both FMUs.
        timeout: a wall-clock limit [s]: past it the run stops with status "timeout"
            (checked every 64 communication points).
        """
        kw = dict(locals())
        del kw["self"], kw["reuse"]
        return self._run(self.session() if reuse else None, **kw)

    def _run(self, session, *args, **kw) -> Result:
        """A run with the arguments of `run()` (but `reuse`), on `session` or fresh instances."""
        bound = inspect.signature(Master.run).bind(self, *args, **kw)
        bound.apply_defaults()
        kw = {k: v for k, v in bound.arguments.items() if k not in ("self", "reuse")}
        unknown = set(kw["start_values"] or {}) - set(ROLES)
        if unknown:
            raise KeyError(f"start_values keys must be 'plant'/'controller', not {sorted(unknown)}")
        if self.engine == "fmpy":
            return fmpy_master.run(self, session, **kw)
        feeds = self._feeds(kw["disturbance"], kw["disturbance_inputs"], kw["signals"])
        unwired = self._unwired(feeds)
        system = self._system if session is None else session.system
        return native.run(self, system, session is not None, feeds, unwired, **kw)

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
            # A data signal is a feed of its own (the native engine evaluates it); the
            # callables of a role are called together.
            feeds[role] += [([n], f) for n, f in pairs if isdata(f)]
            calls = [(n, f) for n, f in pairs if not isdata(f)]
            if calls:
                fs = [f for _, f in calls]
                feeds[role].append(([n for n, _ in calls], lambda t, fs=fs: [f(t) for f in fs]))
        return feeds

    def _unwired(self, feeds):
        """The inputs neither the wiring nor an external signal feeds (warned about)."""
        fed = {(r, n) for r, fs in feeds.items() for names, _ in fs for n in names}
        unwired = {r: [n for n in names if (r, n) not in fed] for r, names in self.unwired_by_wiring.items()}
        for role, names in unwired.items():
            if names:
                self._warn(f"cosim: warning: {role} inputs left unwired (at their start values): {', '.join(names)}")
        return unwired


def wiring(plant: str, controller: str) -> list[tuple[str, str, str]]:
    """(from role, to role, name) for every output of one FMU that feeds the input of the
    same name and type of the other: the Master's rule, for other importers' set-ups."""
    with Master(plant, controller, quiet=True) as m:
        return list(m.wired)


def cosimulate(plant: str, controller: str, quiet: bool = False, engine: str = "native", **kw) -> Result:
    """One run: `Master(plant, controller).run(**kw)`, cleaning up the extracted FMUs."""
    with Master(plant, controller, quiet=quiet, engine=engine) as m:
        return m.run(**kw)
