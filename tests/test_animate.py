"""spacerobot.animate (spacerobot-animate): the robot drawn as docs/MODEL.md places it, a
recorded run written as a GIF.

- the pose keeps the system's centre of mass at the origin (Eq. (3)), deflected links
  included, and ends link 2 where the rigid chain says when nothing is deflected;
- a short IFSM run through the real FMUs becomes a valid GIF with one frame per drawn point;
- a CSV from `spacerobot-cosim --csv` is animated, and one that lacks columns is a usage
  error that names them.
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from spacerobot import animate

BIN = Path(sys.executable).parent
RECORD = ",".join(animate.NEEDED[1:])


@pytest.fixture(scope="module")
def params(plant_fmu):
    return animate.plant_parameters(plant_fmu)


def test_the_centre_of_mass_stays_at_the_origin(params):
    x = {"q_b": 0.2, "q0": 0.5, "q1": 0.3, "q2": 0.9, "delta11": 0.3, "delta12": -0.1, "delta21": 0.2, "delta22": 0.05}
    q = animate.pose(params, x)
    s1 = np.linspace(0, params["l1"], animate.SAMPLES)
    s2 = np.linspace(0, params["l2"], animate.SAMPLES)
    moment = params["m0"] * q["r0"]
    for link, s, rho in ((q["link1"], s1, params["rho1"]), (q["link2"], s2, params["rho2"])):
        moment = moment + rho * np.trapezoid(link, s, axis=0)
    mass = params["m0"] + params["rho1"] * params["l1"] + params["rho2"] * params["l2"]
    # The trapezoid rule's error on the sine modes, not the pose's: well under a millimetre.
    assert np.all(np.abs(moment / mass) < 1e-3), moment / mass
    assert np.allclose(q["link1"][-1], q["o2"]) and np.allclose(q["link1"][0], q["o1"])


def test_a_rigid_pose_is_the_chain_of_the_lengths(params):
    x = dict.fromkeys(animate.ROBOT, 0.0) | {"q0": 0.5, "q1": 0.3, "q2": 0.9}
    q = animate.pose(params, x)
    angles = np.cumsum([0.5, 0.3, 0.9])
    tip = q["r0"] + sum(
        length * np.array([math.cos(a), math.sin(a)])
        for length, a in zip((params["l0"], params["l1"], params["l2"]), angles)
    )
    assert np.allclose(q["link2"][-1], tip, atol=1e-12)


def test_a_short_run_through_the_fmus_is_a_gif_with_a_frame_per_drawn_point(tmp_path, plant_fmu, controller_fmu):
    r = animate.run_ifsm(plant_fmu, controller_fmu, stop_time=0.5)
    assert r.outcome.ok, r.outcome
    out = animate.animate_run(r.data, tmp_path / "short.gif", plant_fmu, fps=10, every=100)
    with Image.open(out) as im:
        assert im.format == "GIF" and im.size == (animate.WIDTH_PX, animate.WIDTH_PX)
        assert im.n_frames == 6  # t = 0, 0.1, ..., 0.5 s (501 points, every 100th)


def test_a_cosim_csv_is_animated_and_one_without_the_columns_is_refused(tmp_path, plant_fmu, controller_fmu):
    def cosim(csv, record):
        args = [BIN / "spacerobot-cosim", plant_fmu, controller_fmu, "--stop", "0.2", "--csv", csv, "--record", record]
        subprocess.run(args, check=True, capture_output=True)

    full, partial = tmp_path / "full.csv", tmp_path / "partial.csv"
    cosim(full, RECORD)
    cosim(partial, "q_b,q0,q1,q2,delta11,delta12")
    gif = tmp_path / "full.gif"
    ok = subprocess.run(
        [BIN / "spacerobot-animate", "--csv", full, "--out", gif, "--every", "50", "--plant", plant_fmu],
        capture_output=True,
        text=True,
    )
    assert ok.returncode == 0, ok.stderr
    with Image.open(gif) as im:
        assert im.n_frames == 5  # 201 points: 0, 50, ..., 200
    bad = subprocess.run(
        [BIN / "spacerobot-animate", "--csv", partial, "--out", tmp_path / "p.gif", "--plant", plant_fmu],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2
    assert "lacks the column(s) delta21, delta22, qd0, qd1, qd2" in bad.stderr, bad.stderr
    assert not (tmp_path / "p.gif").exists()


@pytest.mark.parametrize("name,message", [("x.png", "as .gif or .mp4"), ("x.gif", "magnify must be")])
def test_bad_options_are_refused_before_drawing(tmp_path, plant_fmu, name, message):
    data = {n: np.zeros(3) for n in animate.NEEDED} | {"time": np.array([0.0, 0.1, 0.2])}
    with pytest.raises(ValueError, match=message):
        animate.animate_run(data, tmp_path / name, plant_fmu, magnify=-1.0 if name == "x.gif" else 1.0)
