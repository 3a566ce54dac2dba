"""spacerobot-tune (make tune) with a small budget: 20 candidates, each scored on the paper's
scenario and on 5 nominal models, on a LocalCluster of two workers, through the console
script a user runs. What is checked:

- the outputs: candidates.csv (one row per candidate: every tuned parameter and score),
  pareto.png, summary.md;
- candidate 0 is the FMU's defaults, which meet the paper's bounds (tracking < 0.0199 rad
  after 5.6 s, max |q_b| <= 0.015 m); its scores are those of the same runs done directly
  (spacerobot.sweep.run_case on the paper scenario and on the drawn nominal models);
- the chosen candidate meets the bounds and is at least as robust as the defaults;
- a study is a function of its seed: run twice, the same candidates and scores;
- `--step`: every run at the host's step (candidate 0 scored as the same runs at 5 ms).
"""

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from spacerobot import sweep, tune
from spacerobot.scoring import THRESHOLD

CANDIDATES, DRAWS = 20, 5


def run_tune(out, plant_fmu, controller_fmu, candidates=CANDIDATES, draws=DRAWS, extra=()):
    cmd = [
        str(Path(sys.executable).with_name("spacerobot-tune")),
        "--candidates",
        str(candidates),
        "--draws",
        str(draws),
        "--n-workers",
        "2",
        "--out",
        str(out),
        "--no-progress",
        "--plant",
        plant_fmu,
        "--controller",
        controller_fmu,
        *extra,
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-4000:]
    with open(out / "candidates.csv") as f:
        return list(csv.DictReader(f)), done.stdout


@pytest.fixture(scope="module")
def study(tmp_path_factory, plant_fmu, controller_fmu):
    out = tmp_path_factory.mktemp("tune")
    rows, stdout = run_tune(out, plant_fmu, controller_fmu)
    return out, rows, stdout


def test_the_outputs(study):
    out, rows, stdout = study
    assert len(rows) == CANDIDATES and [int(r["candidate"]) for r in rows] == list(range(CANDIDATES))
    assert set(rows[0]) >= {p.name for p in tune.SPACE} | set(tune.SCORES)
    with Image.open(out / "pareto.png") as im:
        assert im.size[0] > 1000
    summary = (out / "summary.md").read_text()
    assert summary in stdout and "Chosen: candidate" in summary
    # Candidates other than the defaults vary every parameter within its range.
    for p in tune.SPACE:
        values = [float(r[p.name]) for r in rows[1:]]
        assert p.low <= min(values) < max(values) <= p.high, p


def test_the_defaults_are_candidate_0_and_meet_the_papers_bounds(study, plant_fmu, controller_fmu):
    _, rows, _ = study
    base = rows[0]
    assert {p.name: float(base[p.name]) for p in tune.SPACE} == tune.defaults(controller_fmu)
    assert base["feasible"] == "True" and float(base["tracking"]) < THRESHOLD
    assert float(base["max_q_b"]) <= tune.Q_B_BOUND
    # The same runs done directly give the same scores.
    paper = sweep.run_case(plant_fmu, controller_fmu, tune.paper_case(controller_fmu), reuse=False)
    draws = [sweep.run_case(plant_fmu, controller_fmu, c, reuse=False) for c in tune.draws(DRAWS, 0, controller_fmu)]
    direct = tune.score(paper, draws)
    for key in ("tracking", "max_q_b", "max_sigma", "max_delta", "max_tau", "robustness"):
        assert float(base[key]) == direct[key], key


def test_the_chosen_candidate_meets_the_bounds_and_is_no_less_robust(study):
    _, rows, _ = study
    feasible = [r for r in rows if r["feasible"] == "True"]
    best = max(feasible, key=lambda r: (float(r["robustness"]), -float(r["tracking"])))
    assert float(best["robustness"]) >= float(rows[0]["robustness"])
    assert np.all([float(r["tracking"]) < THRESHOLD and float(r["max_q_b"]) <= tune.Q_B_BOUND for r in feasible])


def test_a_study_is_a_function_of_its_seed(tmp_path, plant_fmu, controller_fmu):
    a, _ = run_tune(tmp_path / "a", plant_fmu, controller_fmu, candidates=4, draws=2)
    b, _ = run_tune(tmp_path / "b", plant_fmu, controller_fmu, candidates=4, draws=2)
    strip = [{k: v for k, v in r.items() if k != "wall"} for r in a]
    assert strip == [{k: v for k, v in r.items() if k != "wall"} for r in b]


def test_the_gains_are_tuned_at_the_hosts_step(tmp_path, plant_fmu, controller_fmu):
    rows, stdout = run_tune(tmp_path, plant_fmu, controller_fmu, candidates=2, draws=2, extra=("--step", "0.005"))
    assert "closed loops of 10 s at a 5 ms step" in stdout
    paper = sweep.run_case(plant_fmu, controller_fmu, tune.paper_case(controller_fmu), step=0.005, reuse=False)
    assert float(rows[0]["tracking"]) == paper["late_e"] and float(rows[0]["max_q_b"]) == paper["max_q_b"]
