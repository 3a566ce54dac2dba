"""The draws of a sweep: case i of a seed, a function of (seed, i) only.

The draws are the engine's (cosim::sampling, through spacerobot._engine.Sampler): the
controller FMU's `nominal_*` Real parameters, chosen by its model description, each its
default times 1 + s (2u - 1) with u from SplitMix64 seeded by (seed, i); s is
`length_spread` for the parameters whose unit is m (l0, l1, l2), `spread` for the others.
The Rust robustness harness (flexrobot-robustness) draws the same numbers for the same
seed, so a sweep and a harness study on one seed are paired. The disturbance amplitudes
and, for "mixed", the shape take the next uniforms of the same stream.
"""

from __future__ import annotations

from functools import lru_cache

from spacerobot import _engine, controller_fmu

SPREAD = 0.2  # +-20 % of each nominal parameter's default (masses, inertias, stiffnesses: estimated)
LENGTH_SPREAD = 0.02  # +-2 % of the nominal lengths (l0, l1, l2: measured on a real robot)
D_MAX = 5.0  # N.m: the paper's disturbance amplitude
DISTURBANCES = ("constant", "sine", "mixed")
D_INPUTS = ("d0", "d1", "d2")
PREFIX = "nominal_"
LENGTH_UNIT = "m"


@lru_cache(maxsize=16)
def sampler(controller: str, spread: float = SPREAD, length_spread: float = LENGTH_SPREAD) -> _engine.Sampler:
    """The engine's sampler of the controller's nominal_* parameters."""
    return _engine.Sampler(controller, PREFIX, spread, {LENGTH_UNIT: length_spread})


def nominal_parameters(controller: str | None = None) -> dict[str, float]:
    """The controller's `nominal_*` Real parameters and their defaults, in model-description
    order (controller: the FMU's path, default `spacerobot.controller_fmu()`)."""
    return {name: start for name, start, _ in sampler(str(controller or controller_fmu())).parameters}


def lengths(controller: str | None = None) -> set[str]:
    """The `nominal_*` parameters that are lengths (unit m): l0, l1, l2."""
    s = sampler(str(controller or controller_fmu()), SPREAD, 0.0)
    return {name for name, _, spread in s.parameters if spread == 0.0}


def draw_case(
    seed: int,
    index: int,
    controller: str | None = None,
    spread: float = SPREAD,
    d_max: float = D_MAX,
    disturbance: str = "constant",
    length_spread: float = LENGTH_SPREAD,
) -> dict:
    """Case `index` of `seed`: the nominal parameters (module docstring), then the amplitudes
    of d0, d1, d2 uniform in [0, d_max] and, for "mixed", the shape (sine if u < 1/2)."""
    if disturbance not in DISTURBANCES:
        raise ValueError(f"disturbance must be one of {DISTURBANCES}, not {disturbance!r}")
    values, extra = sampler(str(controller or controller_fmu()), spread, length_spread).draw(
        int(seed), int(index), len(D_INPUTS) + 1
    )
    *u_amp, u_shape = extra
    shape = disturbance if disturbance != "mixed" else ("sine" if u_shape < 0.5 else "constant")
    case = {"index": int(index), "seed": int(seed), **dict(values), "d_shape": shape}
    case.update({f"{n}_amp": d_max * u for n, u in zip(D_INPUTS, u_amp)})
    return case


def draw_cases(n: int, seed: int = 0, first: int = 0, controller: str | None = None, **kw) -> list[dict]:
    """Cases first .. first+n-1 of `seed` (draw_case) for the controller FMU's nominal_* parameters."""
    return [draw_case(seed, i, controller, **kw) for i in range(first, first + n)]
