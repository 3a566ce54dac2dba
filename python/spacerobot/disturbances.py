"""The disturbance torques d0, d1, d2 fed to the plant, one function per shape.

Each returns a data signal (spacerobot.signals) that `spacerobot.cosim.Master.run(disturbance=...)`
takes: the values of the plant inputs d0, d1, d2, held over a communication step, which
the native engine evaluates itself. The paper's disturbance d = diag(5, 5, 5) (Sec. 5) is
read as a constant 5 N.m on each input, and 5 sin(t) N.m is the check of that reading.
"""

from __future__ import annotations

from collections.abc import Sequence

from spacerobot.signals import Constant, Sine, constant, sine

#: The shapes `disturbance` knows.
SHAPES = ("constant", "sine")


def sine_disturbance(amplitudes: Sequence[float]) -> Sine:
    """(a0 sin t, a1 sin t, ...)."""
    return sine(amplitudes)


def disturbance(shape: str, amplitudes: Sequence[float]) -> Constant | Sine:
    """The disturbance of `shape` ("constant" or "sine")."""
    if shape == "constant":
        return constant(amplitudes)
    if shape == "sine":
        return sine_disturbance(amplitudes)
    raise ValueError(f"unknown disturbance shape {shape!r}: expected one of {SHAPES}")
