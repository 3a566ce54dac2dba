"""The study reports on constructed rows (no FMU): the outcome classes, the share and its
interval, the regression of failure on the draws, the summary and the sensitivity scores.

- Every status has its class (spacerobot-scores' classify), and a row's class comes from
  its `outcome` column or, without one, from its status and late errors.
- The Wilson interval of spacerobot-scores is scipy's (binomtest, method "wilson"); a study
  with no failure reports 100 % with an interval, not NaN.
- The regression: a quantity that alone decides failure comes out on top (and is reported
  as separating); with failure a noisy function of two quantities, those two rank first
  with the right signs; with no failure there is nothing to fit and the report says so.
- The summary's first line is the tracking share with its interval; the table lists
  every class, with its peaks.
- The sensitivity scores: a run without a late error gets the largest one (censored and
  counted); the design sizes follow N (D + 2) and r (D + 1).
"""

import numpy as np
import pytest
from scipy.stats import binomtest
from spacerobot import causes, scoring, sensitivity
from spacerobot.runner import METRIC_COLUMNS, SweepResult
from spacerobot.sweep_report import summary_markdown

NAMES = [f"nominal_p{j}" for j in range(6)]


def row(status="ok", late=0.01, **drawn):
    """A study's row: status, late errors, peaks and the drawn quantities."""
    r = {"index": 0, "seed": 0, **drawn, "d_shape": "constant", "d0_amp": 0.0, "d1_amp": 0.0, "d2_amp": 0.0}
    r.update({c: 0.001 for c in METRIC_COLUMNS})
    r.update(status=status, variable="", t_end=10.0, fmu="", message="", tconv=3.0)
    for i in range(3):
        r[f"late_e{i}"] = late if status == "ok" else float("nan")
    r["late_e"] = r["late_e0"]
    r.update(max_q_b=0.015, max_tau=90.0, max_delta=0.002, final_e=late)
    return r


def draws(n, seed=1):
    rng = np.random.default_rng(seed)
    return [dict(zip(NAMES, rng.uniform(0.8, 1.2, len(NAMES)))) for _ in range(n)]


def test_every_status_has_its_class():
    good, bad = [0.01, 0.0, 0.015], [0.01, 0.3, 0.0]
    assert scoring.outcome_class("ok", good) == "tracks"
    assert scoring.outcome_class("ok", bad) == "off_track"
    assert scoring.outcome_class("ok", [float("nan")] * 3) == "off_track"
    for status in ("discard", "nonfinite", "bound"):
        assert scoring.outcome_class(status, good) == "diverged"
    for status in ("error", "fatal", "exception"):
        assert scoring.outcome_class(status, good) == "fmu_error"
    assert scoring.outcome_class("timeout", good) == "timeout"
    assert [name for name, _ in scoring.CLASSES] == ["tracks", "off_track", "diverged", "fmu_error", "timeout"]
    # A row's class: its outcome column, else its status and late errors.
    assert scoring.row_class(row(late=0.5)) == "off_track"
    assert scoring.row_class({**row(late=0.5), "outcome": "tracks"}) == "tracks"
    assert scoring.row_class(row("discard")) == "diverged"


@pytest.mark.parametrize("k,n", [(75, 80), (0, 80), (80, 80), (1, 3), (961, 1000), (500, 1000)])
def test_the_interval_is_wilsons(k, n):
    lo, hi = scoring.Share(k, n).interval
    ci = binomtest(k, n).proportion_ci(method="wilson")
    assert lo == pytest.approx(ci.low, abs=1e-12) and hi == pytest.approx(ci.high, abs=1e-12)
    assert 0.0 <= lo <= k / n <= hi <= 1.0


def test_a_study_without_failure_reports_all_with_an_interval():
    rows = [row(**d) for d in draws(40)]
    share = scoring.tracking_share(rows)
    assert str(share) == "40 of 40 = 100.0 % [91.2 %, 100.0 %]"
    c = causes.causes(rows)
    assert not c.effects and "no failure" in c.note
    assert "no failure to explain" in "\n".join(causes.markdown(c, rows))
    assert str(scoring.Share(75, 80)) == "75 of 80 = 93.8 % [86.2 %, 97.3 %]"  # issue 20's example


def test_a_quantity_that_alone_decides_failure_comes_out_on_top():
    rows = [row("ok" if d["nominal_p3"] < 1.1 else "discard", **d) for d in draws(300)]
    c = causes.causes(rows)
    assert c.ranked()[0] == "nominal_p3"
    assert c.separation is not None and c.separation.name == "nominal_p3" and c.separation.side == "high"
    assert c.effects[0].name == "nominal_p3" and c.effects[0].coefficient > 0
    # The tracking share per decile: all in the low deciles, none in the top ones.
    shares = causes.decile_shares(rows, "nominal_p3")
    assert shares[0][2].value == 1.0 and shares[-1][2].value == 0.0
    assert "`nominal_p3` alone separates them" in "\n".join(causes.markdown(c, rows))


def test_the_regression_ranks_the_causes_of_a_noisy_failure():
    rng = np.random.default_rng(5)
    rows = []
    for d in draws(2000, seed=2):
        z1, z4 = (d["nominal_p1"] - 1) / 0.115, (d["nominal_p4"] - 1) / 0.115  # standardised (uniform 0.8..1.2)
        p = 1 / (1 + np.exp(-(-2.0 + 1.5 * z1 - 1.0 * z4)))
        rows.append(row("ok", 0.5 if rng.random() < p else 0.01, **d))
    c = causes.causes(rows)
    assert c.separation is None and c.events_per_variable > causes.MIN_EVENTS_PER_VARIABLE
    top = {e.name: e for e in c.effects[:2]}
    assert set(top) == {"nominal_p1", "nominal_p4"}
    assert top["nominal_p1"].low < 1.5 < top["nominal_p1"].high and top["nominal_p1"].low > 0.8
    assert top["nominal_p4"].low < -1.0 < top["nominal_p4"].high and top["nominal_p4"].high < -0.4
    for e in c.effects[2:]:
        assert e.low < 0 < e.high or abs(e.coefficient) < 0.25, e  # the others: no effect


def test_the_summary_leads_with_the_tracking_share_and_lists_every_class():
    rows = [row(**d) for d in draws(70)] + [row(late=0.8, **d) for d in draws(6, 3)]
    rows += [row("discard", **d) for d in draws(3, 4)] + [row("error", **draws(1, 5)[0])]
    rows[-1]["max_tau"] = 3.9e4
    info = dict(
        first=0,
        seed=3,
        stop_time=10.0,
        step=1e-3,
        length_spread=0.02,
        spread=0.2,
        disturbance="constant",
        d_max=5.0,
        case_timeout=60.0,
        scheduler="LocalCluster(2 workers)",
        workers=2,
        wall=1.0,
        runs_per_s=80.0,
        simulated=760.0,
        total_wall=2.0,
    )
    text = summary_markdown(SweepResult(rows, info), "spacerobot-sweep --runs 80 --seed 3")
    lines = text.splitlines()
    assert lines[2].startswith("**Tracks: 70 of 80 = 87.5 % [78.5 %, 93.1 %]**"), lines[2]
    for label, k in (("tracks", 70), ("off track", 6), ("diverged", 3), ("FMU error", 1), ("timeout", 0)):
        assert f"| {label} | {k} | " in text, label
    assert "| FMU error | 1 | 1.2 % [0.2, 6.7] | 0.015 | 3.9e+04 | 0.002 |" in text
    assert "How they ended: diverged: discard 3; FMU error: error 1." in text
    assert "## What goes with failure" in text and "nan" not in text.lower().replace("nanosecond", "")


def test_the_sensitivity_scores_censor_the_runs_without_a_late_error():
    rows = [row(late=x) for x in (0.01, 0.1, 0.02)] + [row("discard")]
    values, censored = sensitivity.scores(rows)
    assert censored == {"late_e": 1, "max_q_b": 0, "max_tau": 0}
    assert values["late_e"] == pytest.approx(np.log10([0.01, 0.1, 0.02, 0.1]))
    assert values["max_tau"] == pytest.approx(np.log10([90.0] * 4))
    assert sensitivity.design_size("sobol", 16384, 14) == 1024  # N (D + 2) = 16384
    assert sensitivity.design_size("sobol", 16383, 14) == 512
    assert sensitivity.design_size("morris", 200, 17) == 11
    with pytest.raises(ValueError, match="morris needs"):
        sensitivity.design_size("morris", 30, 17)
    with pytest.raises(ValueError, match="sobol needs"):
        sensitivity.design_size("sobol", 100, 14)
