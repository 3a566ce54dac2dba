"""What goes with failure in a study's rows: a logistic regression of "does not track" on
every drawn quantity at once, and the tracking share per decile of the most influential.

A failure is a run whose class (spacerobot.scoring.row_class) is not "tracks": off track,
diverged, FMU error or timeout alike. The regression takes the drawn quantities that
vary, each standardised to mean 0 and standard deviation 1, so a coefficient is the change
of the log-odds of failure per standard deviation of that quantity, the others held fixed,
and the coefficients of different quantities compare. Ranked by |coefficient|.

The fit: maximum a posteriori with a weakly informative normal(0, PRIOR_SCALE = 2.5) prior
on each standardised coefficient (the default of rstanarm's logistic regression; Gelman et
al., Ann. Appl. Stat. 2, 2008), fitted and its 95 % Wald intervals computed by statsmodels
(GenericLikelihoodModel with the penalised log-likelihood, its exact score and Hessian).
With many failures this is close to the maximum-likelihood fit; with few failures over
many quantities (a sweep of a few dozen runs) the plain maximum likelihood often has no
finite answer (the failures are separable in that many dimensions), and the prior keeps
the coefficients finite and the intervals honest (wide).

Sample size: about 10 failures per quantity fitted (events per variable, Peduzzi et al.,
J. Clin. Epidemiol. 49, 1996) for coefficients that can be read one by one;
`Causes.events_per_variable` says how many the rows give, and the report warns below 10
(then the ranking, not the values, is what to read). If one quantity alone separates the
failures from the rest (every failure on one side of a threshold), the report says so, with
the threshold, and ranks it first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from spacerobot.sampling import D_INPUTS
from spacerobot.scoring import TRACKS, Share, row_class

#: Failures per fitted quantity below which the report warns (Peduzzi et al. 1996).
MIN_EVENTS_PER_VARIABLE = 10
#: The standard deviation of the normal prior of each standardised coefficient (rstanarm's default).
PRIOR_SCALE = 2.5
#: ... and of the intercept's (weak: the share of failures may be anything).
INTERCEPT_PRIOR_SCALE = 10.0


@dataclass(frozen=True)
class Effect:
    """A drawn quantity's standardised coefficient in the regression, with its 95 % interval."""

    name: str
    coefficient: float  # log-odds of failure per standard deviation
    low: float
    high: float
    p_value: float


@dataclass(frozen=True)
class Separation:
    """A quantity that alone separates failures from runs that track: every failure has
    `name` <= threshold (side "low") or >= threshold (side "high")."""

    name: str
    threshold: float
    side: str


@dataclass
class Causes:
    """The regression of failure on the drawn quantities (`effects`, most influential
    first), or why there is none (`note`)."""

    n: int
    failures: int
    effects: list[Effect] = field(default_factory=list)
    separation: Separation | None = None
    note: str = ""

    @property
    def events_per_variable(self) -> float:
        k = len(self.effects)
        return min(self.failures, self.n - self.failures) / k if k else float("nan")

    def ranked(self) -> list[str]:
        """The quantities, most influential first (a separating one before all)."""
        names = [e.name for e in self.effects]
        if self.separation is not None:
            names = [self.separation.name] + [n for n in names if n != self.separation.name]
        return names


def drawn_quantities(rows) -> list[str]:
    """The drawn columns of a study's rows (nominal_* and the disturbance amplitudes)."""
    first = rows[0]
    return [k for k in first if k.startswith("nominal_")] + [f"{n}_amp" for n in D_INPUTS if f"{n}_amp" in first]


def failed(rows) -> np.ndarray:
    """1.0 where a row does not track, else 0.0."""
    return np.array([row_class(r) != TRACKS for r in rows], dtype=float)


def _separating(x: np.ndarray, y: np.ndarray, name: str) -> Separation | None:
    """Whether x alone separates y = 1 from y = 0 (quasi-complete separation included)."""
    bad, good = x[y == 1], x[y == 0]
    if bad.max() <= good.min():
        return Separation(name, float(bad.max()), "low")
    if bad.min() >= good.max():
        return Separation(name, float(bad.min()), "high")
    return None


def causes(rows, names: list[str] | None = None) -> Causes:
    """The logistic regression of failure on `names` (default: every drawn quantity that varies)."""
    y = failed(rows)
    n, k = len(rows), int(y.sum())
    out = Causes(n, k)
    if k == 0 or k == n:
        out.note = "every run tracks: no failure to explain" if k == 0 else "no run tracks: nothing to compare with"
        return out
    names = names or drawn_quantities(rows)
    x = np.array([[float(r[c]) for c in names] for r in rows])
    keep = [j for j in range(len(names)) if np.all(np.isfinite(x[:, j])) and np.std(x[:, j]) > 0]
    names, x = [names[j] for j in keep], x[:, keep]
    if not names:
        out.note = "no drawn quantity varies"
        return out
    for j, name in enumerate(names):
        out.separation = out.separation or _separating(x[:, j], y, name)
    z = (x - x.mean(axis=0)) / x.std(axis=0)
    fit = _fit(y, z)
    if not fit.mle_retvals["converged"]:
        out.note = "the regression did not converge"
        return out
    ci = fit.conf_int(0.05)
    out.effects = sorted(
        (
            Effect(name, float(fit.params[j + 1]), float(ci[j + 1][0]), float(ci[j + 1][1]), float(fit.pvalues[j + 1]))
            for j, name in enumerate(names)
        ),
        key=lambda e: -abs(e.coefficient),
    )
    return out


def _fit(y: np.ndarray, z: np.ndarray):
    """The MAP logistic regression of y on [1, z] (module docstring), as statsmodels results."""
    from statsmodels.base.model import GenericLikelihoodModel  # statsmodels only when a study is reported

    x = np.column_stack([np.ones(len(y)), z])
    scale = np.full(x.shape[1], PRIOR_SCALE)
    scale[0] = INTERCEPT_PRIOR_SCALE
    precision = 1.0 / scale**2

    def loglike(b):
        eta = x @ b
        return float(np.sum(y * eta - np.logaddexp(0.0, eta)) - 0.5 * np.sum(precision * b * b))

    def score(b):
        p = 1.0 / (1.0 + np.exp(-(x @ b)))
        return x.T @ (y - p) - precision * b

    def hessian(b):
        p = 1.0 / (1.0 + np.exp(-(x @ b)))
        return -(x.T * (p * (1.0 - p))) @ x - np.diag(precision)

    model = GenericLikelihoodModel(y, x, loglike=loglike, score=score, hessian=hessian)
    return model.fit(start_params=np.zeros(x.shape[1]), method="newton", maxiter=100, disp=0)


def decile_shares(rows, name: str, bins: int = 10) -> list[tuple[float, float, Share]]:
    """The tracking share in each of `bins` equally filled bins of `name`: [(low, high, Share)]."""
    x = np.array([float(r[name]) for r in rows])
    order = np.argsort(x, kind="stable")
    out = []
    for part in np.array_split(order, bins):
        if len(part):
            tracks = sum(row_class(rows[i]) == TRACKS for i in part)
            out.append((float(x[part].min()), float(x[part].max()), Share(int(tracks), len(part))))
    return out


def markdown(c: Causes, rows, top: int = 3) -> list[str]:
    """The report's section on causes: the regression's table and the decile shares."""
    out = [
        "## What goes with failure (logistic regression on every drawn quantity at once)",
        "",
        f"Failure = any class but tracks: {c.failures} of {c.n} runs.",
    ]
    if c.separation is not None:
        s = c.separation
        sign = "≤" if s.side == "low" else "≥"
        out.append(f"`{s.name}` alone separates them: every failure has {s.name} {sign} {s.threshold:.6g}.")
    if c.note:
        out += ["", c.note + "."]
    if c.effects:
        epv = c.events_per_variable
        caution = f" (below {MIN_EVENTS_PER_VARIABLE}: read the coefficients as a ranking only)"
        out += [
            "Standardised coefficients (log-odds of failure per standard deviation of the quantity, the others "
            f"held fixed; MAP with a normal(0, {PRIOR_SCALE:g}) prior, statsmodels) with 95 % intervals; "
            f"{epv:.1f} events per quantity" + (caution if epv < MIN_EVENTS_PER_VARIABLE else "") + ".",
            "",
            "| quantity | coefficient | 95 % interval | p |",
            "|---|---|---|---|",
        ]
        for e in c.effects:
            out.append(f"| {e.name} | {e.coefficient:+.2f} | [{e.low:+.2f}, {e.high:+.2f}] | {_p(e.p_value)} |")
    for name in c.ranked()[:top]:
        out += ["", f"Tracking share per decile of `{name}`:", "", "| range | tracks |", "|---|---|"]
        out += [f"| {lo:.5g} … {hi:.5g} | {share} |" for lo, hi, share in decile_shares(rows, name)]
    return out


def _p(p: float) -> str:
    return "—" if math.isnan(p) else "< 0.001" if p < 1e-3 else f"{p:.3f}"
