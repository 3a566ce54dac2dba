"""The controller at the host's rate, through FMPy (the FMUs loaded as a user loads them):

- with every parameter at its default, IFSM and ISM track the paper's trajectory at every
  communication step of docs/RESULTS.md's table, 0.5 ms to 10 ms (every |e_i| < 0.0199 rad
  after 5.6 s, 6 s for ISM), with peak torque below 200 N.m and max |q_b| <= 0.015 m;
- `max_step`, the largest step the design holds, is 3 pi / 4 over the nominal model's
  fastest natural frequency (221.39 rad/s, docs/MODEL.md) at the defaults;
- a larger step is refused at the first fmi2DoStep with fmi2Error and a message that names
  the step, max_step and the reason; so is a `sample_time` above max_step, at
  fmi2ExitInitializationMode;
- `sample_time` (the hold the law allows for, by default the host's last step) set to the
  host's step gives the same run as the default, but for the first step's command.
"""

import math

import numpy as np
import pytest
from spacerobot.cosim import Master
from spacerobot.scenarios import COMM_STEPS, STEP
from spacerobot.scoring import ISM_LATE, LATE, TORQUES, late_errors, peak_of, tracks

RECORD = ["e0", "e1", "e2", "q_b", *TORQUES]
FASTEST = 221.39  # rad/s: docs/MODEL.md's table, the plant's (and the default nominal model's) fastest mode


@pytest.fixture(scope="module")
def master(plant_fmu, controller_fmu):
    with Master(plant_fmu, controller_fmu, quiet=True, engine="fmpy") as m:
        yield m


@pytest.mark.parametrize("law,late", [("IFSM", LATE), ("ISM", ISM_LATE)])
@pytest.mark.parametrize("h", sorted((STEP, *COMM_STEPS)), ids=lambda h: f"{h * 1e3:g}ms")
def test_the_defaults_track_at_the_hosts_step(master, law, late, h):
    r = master.run(stop_time=10.0, step=h, start_values={"controller": {"mode": law}}, record=RECORD)
    assert r.outcome.ok, r.outcome
    assert tracks(late_errors(r, late)), late_errors(r, late)
    assert peak_of(r, TORQUES) < 200.0
    assert np.max(np.abs(r["q_b"])) <= 0.015


def test_max_step_is_three_quarters_of_pi_over_the_fastest_mode(master):
    r = master.run(stop_time=0.01, step=0.01, record=["controller.max_step"])
    assert r["controller.max_step"][0] == pytest.approx(0.75 * math.pi / FASTEST, rel=1e-4)


@pytest.mark.parametrize("h", [0.0125, 0.02])
def test_a_step_the_design_cannot_hold_is_refused_at_once(master, h):
    r = master.run(stop_time=10.0, step=h, record=["q0"])
    o = r.outcome
    assert (o.status, o.fmu, o.function, o.time) == ("error", "controller", "fmi2DoStep", 0.0), o
    assert f"the communication step h = {h:g} s is larger than max_step = 0.0106" in o.message
    assert "omega h <= 3 pi / 4" in o.message and "docs/CONTROLLER.md" in o.message
    assert r.steps == 0


def test_a_sample_time_the_design_cannot_hold_is_refused_at_initialisation(master):
    r = master.run(stop_time=1.0, step=1e-3, start_values={"controller": {"sample_time": 0.02}})
    o = r.outcome
    assert (o.status, o.fmu) == ("error", "controller") and "sample_time = 0.02 s is larger than max_step" in o.message
    assert "initialization" in o.message


def test_a_sample_time_of_the_hosts_step_is_the_default_after_the_first_step(master):
    h = 0.005
    runs = [
        master.run(stop_time=10.0, step=h, start_values={"controller": sv}, record=RECORD)
        for sv in ({}, {"sample_time": h})
    ]
    default, fixed = runs
    assert default.outcome.ok and fixed.outcome.ok
    # The first command differs (the default has no step to allow for yet), the rest follows.
    assert default["tau_m1"][0] != fixed["tau_m1"][0]
    assert tracks(late_errors(fixed)) and abs(late_errors(fixed)[0] - late_errors(default)[0]) < 1e-3
