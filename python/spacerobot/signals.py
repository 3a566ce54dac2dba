"""External inputs as data: a constant, a sine, a time table.

The native engine evaluates them itself at every communication point (no Python call per
step); each is also a function of time, `signal(t) -> values`, which the FMPy master calls,
with the same arithmetic, so both engines feed the FMUs the same numbers bit for bit.
A plain Python callable `t -> values` is accepted by both engines too (the native engine
then calls back into Python at every point).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass


def _floats(values, name):
    out = tuple(float(x) for x in values)
    if not all(math.isfinite(x) for x in out):
        raise ValueError(f"{name} must be finite, got {out}")
    return out


@dataclass(frozen=True)
class Constant:
    """The same values at every point."""

    values: tuple[float, ...]

    def __call__(self, t):
        return self.values

    def spec(self):
        return ("constant", list(self.values))


@dataclass(frozen=True)
class Sine:
    """`offset + amplitude * sin(omega * t + phase)`, per input."""

    amplitude: tuple[float, ...]
    omega: tuple[float, ...]
    phase: tuple[float, ...]
    offset: tuple[float, ...]

    def __call__(self, t):
        return tuple(
            o + a * math.sin(w * t + p) for a, w, p, o in zip(self.amplitude, self.omega, self.phase, self.offset)
        )

    def spec(self):
        return ("sine", list(self.amplitude), list(self.omega), list(self.phase), list(self.offset))


@dataclass(frozen=True)
class Table:
    """Rows of values at increasing times; held ("hold") or interpolated ("linear")
    between them, the first row before the first time and the last after the last."""

    time: tuple[float, ...]
    rows: tuple[tuple[float, ...], ...]
    interpolation: str = "hold"

    def __call__(self, t):
        k = max(bisect.bisect_right(self.time, t) - 1, 0)
        if self.interpolation == "hold" or k + 1 >= len(self.time) or t <= self.time[0]:
            return self.rows[k]
        w = (t - self.time[k]) / (self.time[k + 1] - self.time[k])
        return tuple(a + w * (b - a) for a, b in zip(self.rows[k], self.rows[k + 1]))

    def spec(self):
        return ("table", list(self.time), [list(r) for r in self.rows], self.interpolation)


def constant(values) -> Constant:
    """Constant values, e.g. a disturbance `constant([5, 5, 5])` on d0, d1, d2."""
    return Constant(_floats(values, "a constant"))


def sine(amplitude, omega=1.0, phase=0.0, offset=0.0) -> Sine:
    """A sine per input; `omega`, `phase` and `offset` are one number for all or one per input."""
    a = _floats(amplitude, "the amplitude")

    def each(x, name):
        return _floats([x] * len(a) if isinstance(x, (int, float)) else x, name)

    s = Sine(a, each(omega, "omega"), each(phase, "the phase"), each(offset, "the offset"))
    if not len(s.omega) == len(s.phase) == len(s.offset) == len(a):
        raise ValueError("a sine needs one omega, phase and offset per amplitude")
    return s


def table(time, rows, interpolation="hold") -> Table:
    """A time table: `time` increasing, one row of values per time."""
    if interpolation not in ("hold", "linear"):
        raise ValueError(f'interpolation is "hold" or "linear", not {interpolation!r}')
    t = _floats(time, "the times")
    r = tuple(_floats(row, "the values") for row in rows)
    if not t or len(t) != len(r) or any(b <= a for a, b in zip(t, t[1:])):
        raise ValueError("a table needs increasing times and one row per time")
    if len({len(row) for row in r}) != 1:
        raise ValueError("every row of a table has the same number of values")
    return Table(t, r, interpolation)


def isdata(signal) -> bool:
    """Whether the signal is data (Constant, Sine, Table) rather than a Python callable."""
    return isinstance(signal, (Constant, Sine, Table))


def native(signal):
    """What the native engine takes: the data of a Constant/Sine/Table, else the callable."""
    return signal.spec() if isdata(signal) else signal
