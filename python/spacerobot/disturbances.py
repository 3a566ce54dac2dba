"""The disturbance torques d0, d1, d2 fed to the plant, one function per shape.

Each returns what `spacerobot.cosim.Master.run(disturbance=...)` takes: t -> the values of
the plant inputs d0, d1, d2, held over a communication step. The paper's disturbance
d = diag(5, 5, 5) (Sec. 5) is read as a constant 5 N.m on each input, and 5 sin(t) N.m is
the check of that reading.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from spacerobot.cosim import constant

#: The shapes `disturbance` knows.
SHAPES = ("constant", "sine")


def sine_disturbance(amplitudes: Sequence[float]) -> Callable[[float], tuple[float, ...]]:
    """t -> (a0 sin t, a1 sin t, ...), with math.sin (the results in docs/ were computed with it)."""
    amps = tuple(float(a) for a in amplitudes)
    return lambda t: tuple(a * math.sin(t) for a in amps)


def disturbance(shape: str, amplitudes: Sequence[float]) -> Callable[[float], tuple[float, ...]]:
    """The disturbance of `shape` ("constant": cosim.constant, "sine": sine_disturbance)."""
    if shape == "constant":
        return constant(amplitudes)
    if shape == "sine":
        return sine_disturbance(amplitudes)
    raise ValueError(f"unknown disturbance shape {shape!r}: expected one of {SHAPES}")
