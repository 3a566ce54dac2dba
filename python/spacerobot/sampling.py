"""The draws of a sweep: case i of a seed, a function of (seed, i) only.

The boundary a sampler written elsewhere (e.g. in Rust, shared with the robustness
harness) replaces: `nominal_parameters` and `lengths` read what is drawn from the
controller FMU's model description, `draw_case` / `draw_cases` give the cases as dicts
(index, seed, every nominal_* parameter, d_shape, d0_amp .. d2_amp).
"""

from __future__ import annotations

import numpy as np

from spacerobot import controller_fmu

SPREAD = 0.2  # +-20 % of each nominal parameter's default (masses, inertias, stiffnesses: estimated)
LENGTH_SPREAD = 0.02  # +-2 % of the nominal lengths (l0, l1, l2: measured on a real robot)
D_MAX = 5.0  # N.m: the paper's disturbance amplitude
DISTURBANCES = ("constant", "sine", "mixed")
D_INPUTS = ("d0", "d1", "d2")


def nominal_parameters(controller: str | None = None) -> dict[str, float]:
    """The controller's `nominal_*` Real parameters and their defaults, in model-description
    order (controller: the FMU's path, default `spacerobot.controller_fmu()`)."""
    from fmpy import read_model_description

    controller = controller or controller_fmu()
    md = read_model_description(controller)
    out = {
        v.name: float(v.start)
        for v in md.modelVariables
        if v.name.startswith("nominal_") and v.type == "Real" and v.causality == "parameter"
    }
    if not out:
        raise ValueError(f"{controller} has no nominal_* Real parameters")
    return out


def lengths(controller: str | None = None) -> set[str]:
    """The `nominal_*` parameters that are lengths (unit m): l0, l1, l2."""
    from fmpy import read_model_description

    return {
        v.name
        for v in read_model_description(controller or controller_fmu()).modelVariables
        if v.name.startswith("nominal_") and v.unit == "m"
    }


def draw_case(
    seed: int,
    index: int,
    nominal: dict[str, float],
    spread: float = SPREAD,
    d_max: float = D_MAX,
    disturbance: str = "constant",
    length_spread: float = LENGTH_SPREAD,
    length_names: frozenset[str] = frozenset({"nominal_l0", "nominal_l1", "nominal_l2"}),
) -> dict:
    """Case `index`: a function of (seed, index) (and of the fixed settings) only. Each
    nominal parameter is its default times 1 + s u with u uniform in [-1, 1] and s =
    `length_spread` for the lengths, `spread` for the others."""
    if disturbance not in DISTURBANCES:
        raise ValueError(f"disturbance must be one of {DISTURBANCES}, not {disturbance!r}")
    rng = np.random.default_rng(np.random.SeedSequence([seed, index]))
    u = rng.uniform(-1.0, 1.0, len(nominal))
    factors = [1.0 + (length_spread if name in length_names else spread) * x for name, x in zip(nominal, u)]
    amplitudes = rng.uniform(0.0, d_max, len(D_INPUTS))
    sine = bool(rng.integers(2))  # drawn always, so that the other draws do not depend on the mode
    shape = disturbance if disturbance != "mixed" else ("sine" if sine else "constant")
    case = {"index": int(index), "seed": int(seed)}
    case.update({name: float(x * f) for (name, x), f in zip(nominal.items(), factors)})
    case["d_shape"] = shape
    case.update({f"{n}_amp": float(a) for n, a in zip(D_INPUTS, amplitudes)})
    return case


def draw_cases(n: int, seed: int = 0, first: int = 0, controller: str | None = None, **kw) -> list[dict]:
    """Cases first .. first+n-1 of `seed` (draw_case) for the controller FMU's nominal_* parameters."""
    controller = controller or controller_fmu()
    nominal = nominal_parameters(controller)
    kw.setdefault("length_names", frozenset(lengths(controller)))
    return [draw_case(seed, i, nominal, **kw) for i in range(first, first + n)]
