"""The scores of a closed-loop run for reproduce, sweep, tune and the tests.

The tracking level, the windows and the core scores (peak, convergence time, tracking)
are the Rust crate spacerobot-scores (scores/src/lib.rs), through spacerobot._engine, the
very definitions the Rust robustness harness uses; this module adds what only the Python
reports need (the error norm, the oscillation after the transient).

Every function takes the recorded arrays (a `spacerobot.cosim.Result`, or anything with
`.time` and `[name]`), so the same definition scores the paper's scenarios, a sweep's
cases and a tuner's candidates:

- the tracking error e_i = q_i - q_d,i (the controller's outputs e0, e1, e2);
- convergence time of a coordinate: the first time after which |e_i| stays below
  THRESHOLD up to the end of the run (the paper's Sec. 5: "the error is 0.0199 rad at
  ..."), and the system's: the latest coordinate's;
- tracking: every |e_i| below THRESHOLD for t >= LATE (the paper's IFSM system
  convergence time);
- peaks: max |x| over the run, or over t >= STEADY (after the initial transient), of the
  base vibration q_b, the joint deflections sigma_k = q_mk - q_k (Eq. (11)), the link
  modal coordinates delta_kj and the torques tau;
- the outcome class of a study's run (spacerobot-scores' Class, `outcome_class`):
  "tracks" (ran to the stop time and tracks), "off_track" (ran to the stop time, does
  not track), "diverged" (a discard: the plant's domain was left; a non-finite value; a
  bound), "fmu_error" (fmi2Error / fmi2Fatal, or the run could not be made), "timeout"
  (the run's wall-clock limit passed); and a share of runs with its 95 % Wilson interval
  (`Share`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from spacerobot import _engine

#: rad: the paper's tracking level ("the error is 0.0199 rad at ...", Sec. 5).
THRESHOLD = _engine.THRESHOLD
#: s: the paper's IFSM system convergence time; "tracks" means every |e_i| < THRESHOLD after it.
LATE = _engine.LATE
#: s: the paper's ISM system convergence bound ("< 6 s"): ISM tracks after it.
ISM_LATE = _engine.ISM_LATE
#: s: "after the initial transient" (the 0.5 rad initial error is gone, joint errors < 0.02 rad).
STEADY = _engine.STEADY


def _f64(x) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64)


ERRORS = ("e0", "e1", "e2")
JOINT_DEFLECTIONS = ("sigma1", "sigma2")
LINK_MODES = ("delta11", "delta12", "delta21", "delta22")
TORQUES = ("tau0", "tau_m1", "tau_m2")


def peak(t: np.ndarray, x: np.ndarray, after: float | None = None) -> float:
    """max |x| over the run, or over t >= `after`; NaN if there is no such sample (or a NaN one)."""
    return _engine.peak(_f64(t), _f64(x), after)


def peak_of(r, names: Iterable[str], after: float | None = None) -> float:
    """The largest of the peaks of the recorded variables `names` (e.g. every torque)."""
    return max(peak(r.time, r[n], after) for n in names)


def convergence_time(t: np.ndarray, e: np.ndarray, threshold: float = THRESHOLD) -> float | None:
    """First time after which |e| stays below threshold (None if it never settles)."""
    return _engine.convergence_time(_f64(t), _f64(e), threshold)


def convergence_times(r, threshold: float = THRESHOLD) -> list[float | None]:
    """The convergence time of each coordinate's error e0, e1, e2."""
    return [convergence_time(r.time, r[n], threshold) for n in ERRORS]


def system_convergence_time(times: Sequence[float | None]) -> float | None:
    """The system's convergence time: the latest coordinate's (None if one never settles)."""
    return None if any(x is None for x in times) else max(times)


def late_errors(r, after: float = LATE) -> list[float]:
    """max |e_i| for t >= `after`, i = 0, 1, 2."""
    return [peak(r.time, r[n], after) for n in ERRORS]


def tracks(errors: Iterable[float | None], threshold: float = THRESHOLD) -> bool:
    """Every late error is below the tracking level (a missing or NaN one is not)."""
    return _engine.tracks([None if x is None else float(x) for x in errors], threshold)


def final_error(r) -> float:
    """max_i |e_i| at the last recorded point."""
    return float(max(abs(r[n][-1]) for n in ERRORS))


def error_norm(r) -> np.ndarray:
    """||e|| = ||q - q_d|| at every recorded point (the paper's Fig. 13)."""
    return np.linalg.norm(np.vstack([r[n] for n in ERRORS]), axis=0)


def oscillation(t: np.ndarray, x: np.ndarray, t0: float = 5.0, window: float = 0.2) -> list[float]:
    """(amplitude, frequency [Hz]) of what is left of x on [t0, end] after a `window` moving average."""
    k = t >= t0
    y, tt = x[k], t[k]
    n = 2 * int(round(window / (tt[1] - tt[0]) / 2)) + 1  # odd: the average is centred
    mean = np.convolve(y, np.ones(n) / n, mode="valid")
    y = y[n // 2 : n // 2 + len(mean)] - mean
    spectrum = np.abs(np.fft.rfft(y))
    f = np.fft.rfftfreq(len(y), tt[1] - tt[0])
    return [float(np.max(np.abs(y))), float(f[1:][np.argmax(spectrum[1:])])]


def nan_if_none(x: float | None) -> float:
    """A score for a table of floats: NaN where there is none."""
    return float("nan") if x is None else x


def is_missing(x: float | None) -> bool:
    """A score that does not exist: None or NaN."""
    return x is None or math.isnan(x)


#: The outcome classes of a study's runs [(name, label)], in report order (spacerobot-scores' Class).
CLASSES: tuple[tuple[str, str], ...] = tuple(_engine.classes())
#: The label of each class name ("off_track" -> "off track").
LABELS: dict[str, str] = dict(CLASSES)
TRACKS = "tracks"


def outcome_class(status: str, late_errors: Iterable[float | None]) -> str:
    """The class name of a run from its status ("ok", "discard", ..., or "exception") and its
    late errors (max |e_i| for t >= LATE; None or NaN where the run has none)."""
    return _engine.classify(status, [None if is_missing(x) else float(x) for x in late_errors])


def row_class(row) -> str:
    """The class of a study's row (its `outcome` column, else from status and late_e0..2)."""
    if row.get("outcome"):
        return row["outcome"]
    return outcome_class(row["status"], [row.get(f"late_e{i}", float("nan")) for i in range(3)])


@dataclass(frozen=True)
class Share:
    """k of n, with its 95 % Wilson interval [lo, hi] (spacerobot-scores' wilson)."""

    k: int
    n: int

    @property
    def value(self) -> float:
        return self.k / self.n if self.n else float("nan")

    @property
    def interval(self) -> tuple[float, float]:
        ci = _engine.wilson(self.k, self.n)
        return (float("nan"), float("nan")) if ci is None else ci

    def __str__(self):
        if not self.n:
            return "0 of 0"
        lo, hi = self.interval
        return f"{self.k} of {self.n} = {100 * self.value:.1f} % [{100 * lo:.1f} %, {100 * hi:.1f} %]"


def tracking_share(rows) -> Share:
    """The share of `rows` (a study's rows) whose class is "tracks"."""
    return Share(sum(row_class(r) == TRACKS for r in rows), len(rows))
