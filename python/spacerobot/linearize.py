"""`spacerobot-linearize`: the linear model of an FMU about an operating point, from the
FMU's own directional derivatives.

Any FMI 2.0 or 3.0 Model Exchange FMU that provides directional derivatives
(`providesDirectionalDerivative` / `providesDirectionalDerivatives` in its model
description) works. The FMU is instantiated for Model Exchange, the `--at NAME=VALUE`
start values (parameters, initial states, inputs) are set, it is initialised and put in
continuous-time mode, and then, one column per known with a unit seed,

    A = d der(x)/dx,  B = d der(x)/du,  C = dy/dx,  D = dy/du

with x the states of ModelStructure's <Derivatives>, u the inputs and y the outputs (the
Real / Float64 variables of causality input and output). Writes A.csv ... D.csv (with
the names), modes.csv and modes.md (natural frequency, damping and the states that move
most, per mode; the null space of A gives the rigid modes), and bode.png (tau_m1 -> q1,
tau_m2 -> q2, tau0 -> q_b when the FMU has those names, else `--bode IN:OUT` or the first
input to the first output), and prints the table of modes.
"""

from __future__ import annotations

import argparse
import csv
import difflib
import sys
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from spacerobot import FMU_HELP, fmu_argument, plant_fmu

#: The Bode plots drawn by default, (input, output), those of them the FMU has.
DEFAULT_BODE = [("tau_m1", "q1"), ("tau_m2", "q2"), ("tau0", "q_b")]
REAL_TYPES = ("Real", "Float64")
#: An eigenvalue of A smaller than this times the largest one is a zero (a rigid mode's):
#: the zero eigenvalues of a rigid mode form a 2x2 Jordan block, which rounding splits by
#: about sqrt(machine epsilon) times the largest eigenvalue.
RIGID_TOL = 1e-6


class LinearizeError(Exception):
    """The FMU cannot be linearised as asked (no Model Exchange, no directional
    derivatives, an unknown or unsettable --at name...): a message for the user."""


@dataclass
class Mode:
    """One mode of A: a rigid mode (a direction of A's null space, omega = 0), an
    oscillatory one (a complex pair), or a real eigenvalue."""

    kind: str  # "rigid", "oscillatory" or "real"
    omega: float  # natural frequency [rad/s]: |lambda|
    zeta: float  # damping ratio: -Re(lambda) / |lambda| (nan for a rigid mode)
    label: str  # the states that move most in this mode

    def row(self) -> list[str]:
        zeta = "-" if np.isnan(self.zeta) else f"{round(self.zeta, 4) + 0.0:.4f}"  # no "-0.0000"
        return [self.kind, f"{self.omega:.3f}", f"{self.omega / (2 * np.pi):.3f}", zeta, self.label]


@dataclass
class Linearization:
    """The linear model der(x) = A x + B u, y = C x + D u about the operating point."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: list[str]
    derivatives: list[str]
    inputs: list[str]
    outputs: list[str]
    fmi_version: str
    at: dict = field(default_factory=dict)

    @property
    def ss(self):
        """The model as a python-control StateSpace, with the FMU's names."""
        import control

        return control.ss(self.A, self.B, self.C, self.D, states=self.states, inputs=self.inputs, outputs=self.outputs)

    def siso(self, input: str, output: str):
        """The StateSpace from one input to one output, by name."""
        for name, names in ((input, self.inputs), (output, self.outputs)):
            if name not in names:
                raise LinearizeError(
                    f"{name!r} is not one of the FMU's {'inputs' if names is self.inputs else 'outputs'}"
                )
        return self.ss[self.outputs.index(output), self.inputs.index(input)]

    def eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)

    def modes(self, rigid_tol: float = RIGID_TOL) -> list[Mode]:
        """The rigid modes (one per dimension of A's null space), then the other modes by
        frequency: a complex pair is one oscillatory mode, a real eigenvalue one mode."""
        lam, vectors = np.linalg.eig(self.A)
        scale = max(np.abs(lam).max(initial=0.0), 1e-300)
        positions = self._positions()
        modes = [Mode("rigid", 0.0, float("nan"), label) for label in self._rigid_labels(rigid_tol)]
        for k in np.argsort(np.abs(lam)):
            z = lam[k]
            if abs(z) < rigid_tol * scale or z.imag < 0:
                continue
            kind = "oscillatory" if z.imag > 0 else "real"
            modes.append(Mode(kind, float(abs(z)), float(-z.real / abs(z)), self._label(vectors[:, k], positions)))
        return modes

    def _positions(self) -> list[str] | None:
        """The states whose derivative is another state (A's row is a unit vector: a
        coordinate and its rate), or None if there are none; the labels name those only."""
        names = []
        for i, row in enumerate(self.A):
            nonzero = np.flatnonzero(row)
            if len(nonzero) == 1 and nonzero[0] != i and row[nonzero[0]] == 1.0:
                names.append(self.states[i])
        return names or None

    def _rigid_labels(self, rigid_tol: float) -> list[str]:
        """A label per direction of A's null space: a basis with one pivot state each
        (pivoted QR), reduced so that each vector moves its pivot and not the others'."""
        import scipy.linalg

        _, s, vt = np.linalg.svd(self.A)
        # In a second-order model A's singular values go as the squares of its frequencies:
        # a mode slower than rigid_tol times the fastest is below rigid_tol**2 here.
        null = vt[s <= rigid_tol**2 * max(s.max(initial=0.0), 1e-300)].T
        if null.shape[1] == 0:
            return []
        _, _, pivots = scipy.linalg.qr(null.T, pivoting=True)
        pivots = pivots[: null.shape[1]]
        reduced = null @ np.linalg.inv(null[pivots, :])
        positions = self._positions()
        return [self._label(reduced[:, j], positions) for j in range(null.shape[1])]

    def _label(self, vector: np.ndarray, among: list[str] | None, share: float = 0.3) -> str:
        """The states (of `among`, if given) whose |component| in `vector` is at least
        `share` of the largest, largest first, at most three."""
        keep = [i for i, n in enumerate(self.states) if among is None or n in among]
        mag = np.abs(vector[keep])
        order = [keep[i] for i in np.argsort(-mag) if mag[i] >= share * mag.max()]
        return ", ".join(self.states[i] for i in order[:3])

    def write(self, out: Path) -> list[Path]:
        """A.csv, B.csv, C.csv, D.csv, modes.csv and modes.md in `out`; returns the paths."""
        out.mkdir(parents=True, exist_ok=True)
        paths = []
        for name, m, rows, cols in (
            ("A", self.A, self.derivatives, self.states),
            ("B", self.B, self.derivatives, self.inputs),
            ("C", self.C, self.outputs, self.states),
            ("D", self.D, self.outputs, self.inputs),
        ):
            lines = [",".join(["", *cols])]
            lines += [",".join([r, *(f"{v:.17g}" for v in row)]) for r, row in zip(rows, m)]
            paths.append(out / f"{name}.csv")
            paths[-1].write_text("\n".join(lines) + "\n")
        rows = [m.row() for m in self.modes()]
        header = ["kind", "omega_n [rad/s]", "f [Hz]", "zeta", "states that move most"]
        with open(out / "modes.csv", "w", newline="") as f:
            csv.writer(f, lineterminator="\n").writerows([header, *rows])  # the labels hold commas
        (out / "modes.md").write_text(self.table() + "\n")
        return [*paths, out / "modes.csv", out / "modes.md"]

    def table(self) -> str:
        """The modes as a Markdown table, with the operating point above it."""
        at = ", ".join(f"{k} = {v}" for k, v in self.at.items()) or "the FMU's start values"
        lines = [
            f"Modes of the linearisation (FMI {self.fmi_version}, {len(self.states)} states) at {at}:",
            "",
            "| mode | kind | omega_n [rad/s] | f [Hz] | zeta | states that move most |",
            "|---|---|---|---|---|---|",
        ]
        lines += [f"| {i} | " + " | ".join(m.row()) + " |" for i, m in enumerate(self.modes(), 1)]
        return "\n".join(lines)


def provides_directional_derivatives(md, fmu_path) -> bool:
    """The Model Exchange interface's flag. FMPy 0.3.32 reads FMI 2.0's
    `providesDirectionalDerivative` but not FMI 3.0's `providesDirectionalDerivatives`
    (its attribute list is FMI 2.0's), so for FMI 3.0 the XML is read here."""
    me = md.modelExchange
    if md.fmiVersion == "2.0":
        return bool(me.providesDirectionalDerivative)
    flag = getattr(me, "providesDirectionalDerivatives", None)  # a later FMPy may read it
    if flag is not None:
        return bool(flag)
    return _xml_attribute(fmu_path, "ModelExchange", "providesDirectionalDerivatives") in ("true", "1")


def _xml_attribute(fmu_path, element: str, attribute: str) -> str | None:
    path = Path(fmu_path)
    if path.is_dir():
        xml = (path / "modelDescription.xml").read_bytes()
    else:
        with zipfile.ZipFile(path) as z:
            xml = z.read("modelDescription.xml")
    node = ElementTree.fromstring(xml).find(element)
    return None if node is None else node.get(attribute)


class ModelExchange:
    """An FMU instantiated for Model Exchange, initialised with the start values `at` and
    in continuous-time mode: the operating point. `states`, `derivatives`, `inputs` and
    `outputs` are its ModelVariables; `jacobian` takes the FMU's directional derivatives."""

    def __init__(self, fmu_path, at: dict | None = None):
        from fmpy import extract, read_model_description

        self.path = str(fmu_path)
        self.md = md = read_model_description(fmu_path)
        if md.fmiVersion not in ("2.0", "3.0"):
            raise LinearizeError(f"{fmu_path}: FMI {md.fmiVersion}; only FMI 2.0 and 3.0 FMUs are supported")
        if md.modelExchange is None:
            raise LinearizeError(
                f"{fmu_path}: the FMU has no Model Exchange interface (FMI {md.fmiVersion}"
                f"{', Co-Simulation only' if md.coSimulation else ''}); "
                "linearising needs its derivatives, which only Model Exchange gives"
            )
        if not provides_directional_derivatives(md, fmu_path):
            raise LinearizeError(
                f"{fmu_path}: the FMU's Model Exchange interface does not provide directional derivatives "
                f"(providesDirectionalDerivative{'s' if md.fmiVersion == '3.0' else ''} is not true)"
            )
        self.fmi3 = md.fmiVersion == "3.0"
        self.variables = {v.name: v for v in md.modelVariables}
        self.derivatives = [d.variable for d in md.derivatives]
        self.states = [d.variable.derivative for d in md.derivatives]
        self.inputs = [v for v in md.modelVariables if v.causality == "input" and v.type in REAL_TYPES]
        self.outputs = [v for v in md.modelVariables if v.causality == "output" and v.type in REAL_TYPES]
        for v in self.states + self.inputs + self.outputs:
            if getattr(v, "dimensions", None):
                raise LinearizeError(f"{fmu_path}: {v.name} is an array variable; only scalar variables are supported")
        self.at = self._checked(at or {})
        self.messages: list[str] = []
        self._unzipdir = extract(fmu_path)
        self.fmu = None
        try:
            self._instantiate()
            self._initialise()
        except Exception:
            self.close()
            raise

    def _checked(self, at: dict) -> dict:
        """`at` with every name checked against the model description: it must exist, and
        not be a constant, the independent variable or a calculated parameter."""
        for name in at:
            v = self.variables.get(name)
            if v is None:
                close = difflib.get_close_matches(name, list(self.variables), n=3)
                hint = f" (did you mean {', '.join(close)}?)" if close else ""
                raise LinearizeError(f"--at {name}: the FMU has no variable {name!r}{hint}")
            if v.variability == "constant" or v.causality in ("independent", "calculatedParameter"):
                raise LinearizeError(f"--at {name}: a {v.causality} {v.variability} variable cannot be set")
        return {name: _typed(self.variables[name], value) for name, value in at.items()}

    def _log(self, *args):
        """The FMU's log callback (FMI 2.0 and 3.0 both end in status, category, message;
        FMI 2.0's message is the FMU's format string, see `_instantiate`)."""
        status, message = args[-3], args[-1]
        text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
        if not self.fmi3:
            text = text.replace("%%", "%")
        self.messages.append(f"[{['OK', 'WARNING', 'DISCARD', 'ERROR', 'FATAL', 'PENDING'][min(status, 5)]}] {text}")

    def _instantiate(self):
        """The Model Exchange instance, logging into `messages`. In FMI 2.0 not through
        `fmpy.instantiate_fmu(logger=...)`: that routes the logger through FMPy's native
        proxy, which keeps the last logger it was given in a process-wide variable; freed
        with this instance, it would then be called by the next FMU in the process that logs
        through FMPy's default callbacks (a crash). Our own callbacks, kept with the
        instance, without the proxy: the message arrives unformatted (as the FMU's format
        string)."""
        from fmpy import calloc, free, instantiate_fmu
        from fmpy.fmi2 import (
            FMU2Model,
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )

        try:
            if self.fmi3:
                self.fmu = instantiate_fmu(self._unzipdir, self.md, fmi_type="ModelExchange", logger=self._log)
                return
            self._callbacks = callbacks = fmi2CallbackFunctions()
            callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
            callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            identifier = self.md.modelExchange.modelIdentifier
            fmu = FMU2Model(guid=self.md.guid, unzipDirectory=self._unzipdir, modelIdentifier=identifier)
            fmu.instantiate(callbacks=callbacks)
            self.fmu = fmu
        except Exception as e:  # FMPy's own: no binary for this platform, a missing symbol, ...
            said = f" The FMU said: {self.messages[-1]}" if self.messages else ""
            raise LinearizeError(f"{self.path}: cannot instantiate it for Model Exchange: {e}.{said}") from None

    def _initialise(self):
        from fmpy.simulation import apply_start_values

        md, fmu = self.md, self.fmu
        start = (
            float(md.defaultExperiment.startTime) if md.defaultExperiment and md.defaultExperiment.startTime else 0.0
        )
        if not self.fmi3:
            fmu.setupExperiment(startTime=start)
        for name, value in self.at.items():  # one at a time: a refusal names the variable
            self.call(f"--at {name}={value}", apply_start_values, fmu, md, {name: value})
        if self.fmi3:
            fmu.enterInitializationMode(startTime=start)
        else:
            fmu.enterInitializationMode()
        self.call("initialisation", fmu.exitInitializationMode)
        update = fmu.updateDiscreteStates if self.fmi3 else fmu.newDiscreteStates
        for _ in range(1000):
            needed, terminate, *_ = self.call("the initial event iteration", update)
            if terminate:
                raise LinearizeError(f"{self.path}: the FMU asked to terminate at its initial event")
            if not needed:
                break
        else:
            raise LinearizeError(f"{self.path}: the initial event iteration did not converge in 1000 iterations")
        fmu.enterContinuousTimeMode()

    def call(self, what: str, function, *args):
        """function(*args); an FMI error becomes a LinearizeError naming `what` and the
        FMU's last log message."""
        from fmpy.fmi1 import FMICallException

        before = len(self.messages)
        try:
            return function(*args)
        except FMICallException as e:
            said = self.messages[before:] or self.messages[-1:]
            raise LinearizeError(f"{what}: {e}" + (f" The FMU said: {said[-1]}" if said else "")) from None

    def jacobian(self, unknowns: list, knowns: list) -> np.ndarray:
        """d unknowns / d knowns (ModelVariables) at the current point: one
        getDirectionalDerivative call per known, with a unit seed, for all the unknowns."""
        u = [v.valueReference for v in unknowns]
        columns = [
            self.call(
                f"getDirectionalDerivative by {k.name}", self.fmu.getDirectionalDerivative, u, [k.valueReference], [1.0]
            )
            for k in knowns
        ]
        return np.array(columns, dtype=float).reshape(len(knowns), len(u)).T

    def close(self):
        import shutil

        if self.fmu is not None:
            try:
                self.fmu.terminate()
            except Exception:  # an FMU in its error state may refuse; it is freed anyway
                pass
            self.fmu.freeInstance()
            self.fmu = None
        shutil.rmtree(self._unzipdir, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _typed(variable, value):
    """A --at value (a string from the command line, or a number) as the variable's type
    wants it."""
    try:
        if variable.type == "Boolean":
            if isinstance(value, bool):
                return value
            if str(value).lower() not in ("0", "1", "true", "false"):
                raise ValueError(value)
            return str(value).lower() in ("1", "true")
        if variable.type in ("Integer", "Enumeration") or variable.type.startswith(("Int", "UInt")):
            return int(value)
        if variable.type == "String":
            return str(value)
        return float(value)
    except ValueError:
        raise LinearizeError(f"--at {variable.name}={value}: not a {variable.type} value") from None


def linearize(fmu_path, at: dict | None = None) -> Linearization:
    """The linearisation of the FMU (a Model Exchange FMU that provides directional
    derivatives, FMI 2.0 or 3.0) at the start values `at` (name -> value; the FMU's own
    start values for the rest): A, B, C, D from one directional derivative per state and
    per input."""
    with ModelExchange(fmu_path, at) as m:
        x, u = m.states, m.inputs
        unknowns = m.derivatives + m.outputs
        n = len(m.derivatives)
        by_state, by_input = m.jacobian(unknowns, x), m.jacobian(unknowns, u)
        return Linearization(
            A=by_state[:n],
            B=by_input[:n],
            C=by_state[n:],
            D=by_input[n:],
            states=[v.name for v in x],
            derivatives=[v.name for v in m.derivatives],
            inputs=[v.name for v in u],
            outputs=[v.name for v in m.outputs],
            fmi_version=m.md.fmiVersion,
            at=m.at,
        )


def bode_pairs(lin: Linearization, requested: list[tuple[str, str]] | None = None) -> list[tuple[str, str]]:
    """The (input, output) pairs to draw: `requested` (checked), else those of
    DEFAULT_BODE the FMU has, else its first input to its first output."""
    if requested:
        for i, o in requested:
            lin.siso(i, o)  # names checked
        return list(requested)
    pairs = [(i, o) for i, o in DEFAULT_BODE if i in lin.inputs and o in lin.outputs]
    if not pairs and lin.inputs and lin.outputs:
        pairs = [(lin.inputs[0], lin.outputs[0])]
    return pairs


def frequency_grid(lin: Linearization, points: int = 2000) -> np.ndarray:
    """0.1 to 1000 rad/s (wider if a mode is outside, by a decade), log-spaced, and dense
    on both sides of every natural frequency (the plant is undamped: its resonances are
    poles on the imaginary axis, which the grid comes close to but never hits)."""
    wn = np.array([m.omega for m in lin.modes() if m.kind != "rigid" and m.omega > 0])
    lo = min(0.1, wn.min() / 10) if wn.size else 0.1
    hi = max(1000.0, wn.max() * 10) if wn.size else 1000.0
    near = np.concatenate([w * (1 + s * np.logspace(-5, -1, 40)) for w in wn for s in (-1, 1)]) if wn.size else []
    grid = np.union1d(np.logspace(np.log10(lo), np.log10(hi), points), near)
    return grid[(grid > 0) & ~np.isin(grid, wn)]


def frequency_response(lin: Linearization, input: str, output: str, omega: np.ndarray):
    """(magnitude, phase [rad]) of input -> output at omega, by python-control; entries
    that are not finite (a grid point on a pole) are nan."""
    import control

    r = control.frequency_response(lin.siso(input, output), omega)
    mag, phase = np.squeeze(r.magnitude).astype(float), np.squeeze(r.phase).astype(float)
    bad = ~np.isfinite(mag) | ~np.isfinite(phase)
    mag[bad], phase[bad] = np.nan, np.nan
    return mag, phase


def plot_bode(lin: Linearization, pairs: list[tuple[str, str]], path: Path) -> list[str]:
    """Magnitude and phase of every pair, one column each, the natural frequencies
    marked; writes `path`. A pair without a response (all zero at this operating point)
    gets a note instead of a curve. Returns a line per pair for the summary."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    omega = frequency_grid(lin)
    wn = [m.omega for m in lin.modes() if m.kind != "rigid"]
    fig, ax = plt.subplots(2, max(len(pairs), 1), figsize=(5 * max(len(pairs), 1), 6.5), sharex=True, squeeze=False)
    notes = []
    for k, (i, o) in enumerate(pairs):
        mag, phase = frequency_response(lin, i, o, omega)
        top, bottom = ax[0, k], ax[1, k]
        top.set_title(f"{i} -> {o}")
        for w in wn:
            for a in (top, bottom):
                a.axvline(w, color="0.85", lw=0.6, zorder=0)
        if not np.nanmax(mag, initial=0.0) > 0:
            top.text(0.5, 0.5, "no response at this operating point", ha="center", transform=top.transAxes)
            notes.append(f"{i} -> {o}: no response at this operating point")
            continue
        with np.errstate(divide="ignore"):
            top.semilogx(omega, 20 * np.log10(mag), lw=0.9)
        bottom.semilogx(omega, np.degrees(np.unwrap(np.nan_to_num(phase))), lw=0.9)
        notes.append(
            f"{i} -> {o}: |G| from {np.nanmin(mag):.3g} to {np.nanmax(mag):.3g} on {omega[0]:g}-{omega[-1]:g} rad/s"
        )
    for a in ax[0]:
        a.set_ylabel("magnitude [dB]")
    for a in ax[1]:
        a.set_ylabel("phase [deg]")
        a.set_xlabel("omega [rad/s]")
    for a in ax.flat:
        a.grid(True, which="both", alpha=0.3)
    fig.suptitle(f"Bode plots of the linearisation (FMI {lin.fmi_version}); grey: natural frequencies")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return notes


def run(fmu_path, out: Path, at: dict | None = None, bode: list[tuple[str, str]] | None = None) -> Linearization:
    """Linearise, write the matrices, the modes and bode.png into `out`, print the table."""
    lin = linearize(fmu_path, at)
    paths = lin.write(out)
    notes = plot_bode(lin, bode_pairs(lin, bode), out / "bode.png")
    print(lin.table())
    print("\n".join(notes))
    print(f"wrote {', '.join(p.name for p in paths)} and bode.png in {out}")
    return lin


def _pairs(parser, items: list[str], what: str, sep: str) -> list[tuple[str, str]]:
    out = []
    for item in items:
        a, s, b = item.partition(sep)
        if not (a and s and b):
            parser.error(f"{what} {item!r}: expected {'NAME=VALUE' if sep == '=' else 'IN:OUT'}")
        out.append((a.strip(), b.strip()))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="spacerobot-linearize",
        description="The linear model (A, B, C, D, modes, Bode plots) of a Model Exchange FMU that provides "
        "directional derivatives, about the operating point its start values and --at give.",
    )
    parser.add_argument("fmu", nargs="?", help=f"the FMU (FMI 2.0 or 3.0, Model Exchange; {FMU_HELP})")
    parser.add_argument("--at", action="append", default=[], metavar="NAME=VALUE", help="a start value (repeatable)")
    parser.add_argument("--out", default="out/linearize", help="the folder to write into (default: %(default)s)")
    parser.add_argument(
        "--bode",
        action="append",
        default=[],
        metavar="IN:OUT",
        help="a Bode plot of input IN to output OUT (repeatable; default: tau_m1:q1, tau_m2:q2, tau0:q_b "
        "where the FMU has them, else its first input to its first output)",
    )
    args = parser.parse_args(argv)
    fmu = fmu_argument(parser, args.fmu, plant_fmu)
    at = dict(_pairs(parser, args.at, "--at", "="))
    bode = _pairs(parser, args.bode, "--bode", ":")
    try:
        run(fmu, Path(args.out), at, bode or None)
    except LinearizeError as e:
        print(f"spacerobot-linearize: error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
