"""Animate a recorded closed-loop run of the flexible space robot (GIF, or MP4 with ffmpeg).

    spacerobot-animate --out out/ifsm.gif                       # runs the paper's IFSM scenario
    spacerobot-animate --csv run.csv --out out/run.gif --magnify 20
    spacerobot-cosim PLANT CONTROLLER --csv run.csv --record q_b,q0,q1,q2,delta11,delta12,delta21,delta22,qd0,qd1,qd2

Each frame draws, in the inertial plane, the robot as docs/MODEL.md places it (Eq. (1),
(3), (4)): the base centre r0 from the fixed system centre of mass, r0 = -U/m; the base axis
e0 from r0 to joint O1 = r0 + (l0 + q_b) e0; link B_k along its axis e_k, bent by its
transverse deflection v_k(s) = delta_k1 sin(pi s/l_k) + delta_k2 sin(2 pi s/l_k) (the
assumed modes phi_kj(s) = sin(j pi s/l_k)); the joints O1, O2. The elastic deformations
(q_b and every delta_kj) are multiplied by the factor `--magnify` (stated in the title)
before the pose is computed, so the centre of mass stays at the origin in the picture too.
Dashed: the desired pose, the rigid robot at the controller's q_d = (qd0, qd1, qd2). The
base is drawn as a square of side 0.6 l0 around r0 (its size is no model parameter).
The lengths and masses (l0, l1, l2, m0, rho1, rho2) are the plant FMU's parameters.

Input: a CSV written by `spacerobot-cosim --csv` with the columns time, q_b, q0, q1, q2,
delta11 .. delta22 (plant outputs) and qd0, qd1, qd2 (controller outputs); without --csv,
the paper's IFSM scenario (10 s at 1 ms, spacerobot.scenarios) through the Master.
Writer: matplotlib's PillowWriter for .gif, FFMpegWriter for .mp4 (if ffmpeg is on PATH).
"""

from __future__ import annotations

import argparse
import math
import shutil
import time
from pathlib import Path

import numpy as np

from spacerobot import FMU_HELP, controller_fmu, fmu_argument, plant_fmu

#: The recorded variables a frame needs: the plant's coordinates and the desired angles.
ROBOT = ("q_b", "q0", "q1", "q2", "delta11", "delta12", "delta21", "delta22")
DESIRED = ("qd0", "qd1", "qd2")
NEEDED = ("time", *ROBOT, *DESIRED)
#: The plant parameters the kinematics use (docs/MODEL.md, Eq. (1)-(4)).
PARAMETERS = ("l0", "l1", "l2", "m0", "rho1", "rho2")
#: The default magnification of the elastic deformations q_b and delta_kj.
MAGNIFY = 50.0
FPS = 20
WIDTH_PX = 480
DPI = 100
#: Points along each link (the sine modes are smooth: a polyline of this many is enough).
SAMPLES = 41


def missing_columns(names) -> list[str]:
    """The variables of NEEDED that `names` lacks, in NEEDED's order."""
    have = set(names)
    return [n for n in NEEDED if n not in have]


def read_csv(path) -> dict[str, np.ndarray]:
    """A `spacerobot-cosim --csv` file (a header of names, then one row per point) as
    {name: column}; a ValueError naming the missing columns if it lacks some of NEEDED."""
    path = Path(path)
    with open(path, encoding="utf-8") as f:
        header = [h.strip() for h in f.readline().split(",")]
    missing = missing_columns(header)
    if missing:
        raise ValueError(
            f"{path} lacks the column(s) {', '.join(missing)} that the animation needs; record them, e.g. "
            f"spacerobot-cosim PLANT CONTROLLER --csv {path.name} --record {','.join(n for n in NEEDED[1:])}"
        )
    values = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if len(values) < 1:
        raise ValueError(f"{path} has no data rows")
    return {name: values[:, i] for i, name in enumerate(header)}


def plant_parameters(plant: str) -> dict[str, float]:
    """The plant FMU's start values of PARAMETERS (a ValueError naming those it lacks)."""
    from fmpy import read_model_description

    start = {v.name: v.start for v in read_model_description(plant).modelVariables}
    missing = [n for n in PARAMETERS if n not in start]
    if missing:
        raise ValueError(f"{plant} has no parameter(s) {', '.join(missing)}: not the FlexibleSpaceRobot plant?")
    return {n: float(start[n]) for n in PARAMETERS}


def _axis(theta: float) -> tuple[np.ndarray, np.ndarray]:
    """e = (cos theta, sin theta) and n = e turned by +90 degrees."""
    e = np.array([math.cos(theta), math.sin(theta)])
    return e, np.array([-e[1], e[0]])


def pose(p: dict[str, float], x: dict[str, float]) -> dict[str, np.ndarray]:
    """The points of one configuration x (q_b, q0, q1, q2, delta11 .. delta22) in the plane
    of docs/MODEL.md: the base centre r0, the joints O1, O2 and the two links' centre lines
    (SAMPLES points each), with r0 = -U/m from the fixed centre of mass (Eq. (3))."""
    (e0, _), (e1, n1), (e2, n2) = (_axis(x["q0"] + sum(x[f"q{k}"] for k in range(1, j + 1))) for j in range(3))
    base = p["l0"] + x["q_b"]
    s1, s2 = np.linspace(0.0, p["l1"], SAMPLES), np.linspace(0.0, p["l2"], SAMPLES)
    v1 = x["delta11"] * np.sin(np.pi * s1 / p["l1"]) + x["delta12"] * np.sin(2 * np.pi * s1 / p["l1"])
    v2 = x["delta21"] * np.sin(np.pi * s2 / p["l2"]) + x["delta22"] * np.sin(2 * np.pi * s2 / p["l2"])
    # U = sum_k rho_k int u_k ds, u_k = r_k - r0 (docs/MODEL.md); int sin(j pi s/l) ds = 2l/pi (j = 1), 0 (j = 2).
    u1 = p["l1"] * base * e0 + p["l1"] ** 2 / 2 * e1 + 2 * p["l1"] / np.pi * x["delta11"] * n1
    u2 = p["l2"] * (base * e0 + p["l1"] * e1) + p["l2"] ** 2 / 2 * e2 + 2 * p["l2"] / np.pi * x["delta21"] * n2
    m = p["m0"] + p["rho1"] * p["l1"] + p["rho2"] * p["l2"]
    r0 = -(p["rho1"] * u1 + p["rho2"] * u2) / m
    o1 = r0 + base * e0
    o2 = o1 + p["l1"] * e1
    return {
        "r0": r0,
        "e0": e0,
        "o1": o1,
        "o2": o2,
        "link1": o1 + np.outer(s1, e1) + np.outer(v1, n1),
        "link2": o2 + np.outer(s2, e2) + np.outer(v2, n2),
    }


def configuration(data, k: int, magnify: float) -> dict[str, float]:
    """Point k's configuration, its elastic deformations (q_b, delta_kj) times `magnify`."""
    x = {n: float(data[n][k]) for n in ROBOT}
    for n in ("q_b", "delta11", "delta12", "delta21", "delta22"):
        x[n] *= magnify
    return x


def desired(data, k: int) -> dict[str, float]:
    """Point k's desired pose: the rigid robot (no deformation) at q_d."""
    return {"q_b": 0.0, **{f"q{i}": float(data[f"qd{i}"][k]) for i in range(3)}, **dict.fromkeys(ROBOT[4:], 0.0)}


def base_square(p: dict[str, float], q: dict[str, np.ndarray]) -> np.ndarray:
    """The base's outline: a square of side 0.6 l0 around r0, turned with the base axis e0."""
    h = 0.3 * p["l0"]
    e0 = q["e0"]
    n0 = np.array([-e0[1], e0[0]])
    corners = [(1, 1), (-1, 1), (-1, -1), (1, -1), (1, 1)]
    return np.array([q["r0"] + h * (a * e0 + b * n0) for a, b in corners])


def _chain(q) -> np.ndarray:
    """The polyline base centre -> O1 -> link 1 -> O2 -> link 2 (for the desired pose)."""
    return np.vstack([q["r0"], q["link1"], q["link2"]])


def _limits(p, poses) -> tuple[tuple[float, float], tuple[float, float]]:
    """Square axis limits around every drawn point of every frame, with a margin."""
    pts = np.vstack([np.vstack([base_square(p, q), _chain(q)]) for q in poses])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre, half = (lo + hi) / 2, 0.55 * float(np.max(hi - lo))
    return (centre[0] - half, centre[0] + half), (centre[1] - half, centre[1] + half)


def frame_indices(t: np.ndarray, fps: int, every: int | None) -> np.ndarray:
    """The recorded points drawn: every `every`-th (default: as many as play the run in real
    time at `fps`), and the last; t: the recorded times."""
    if every is None:
        step = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
        every = max(1, round(1.0 / (fps * step)))
    if every < 1:
        raise ValueError(f"every must be >= 1, not {every}")
    k = np.arange(0, len(t), every)
    return k if k[-1] == len(t) - 1 else np.append(k, len(t) - 1)


def writer_for(path: Path, fps: int):
    """PillowWriter for .gif; FFMpegWriter for .mp4 if ffmpeg is on PATH; a ValueError otherwise."""
    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if shutil.which("ffmpeg") is None:
            raise ValueError(f"{path}: an .mp4 needs ffmpeg on PATH (not found); write a .gif instead")
        return animation.FFMpegWriter(fps=fps)
    raise ValueError(f"{path}: the animation is written as .gif or .mp4, not {suffix or 'no suffix'!r}")


def _figure(p, poses, title: str, magnify: float):
    """The figure, square and WIDTH_PX wide, with axes that hold every pose, and the lines and
    texts a frame updates: desired pose, base, spring, links, joints, time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    size = WIDTH_PX / DPI
    fig, ax = plt.subplots(figsize=(size, size), dpi=DPI)
    xlim, ylim = _limits(p, poses)
    ax.set(xlim=xlim, ylim=ylim, aspect="equal", xlabel="x [m]", ylabel="y [m]")
    ax.set_title(f"{title}: deformations (q_b, δ) magnified ×{magnify:g}", fontsize=10)
    ax.grid(True, alpha=0.3)
    art = {
        "desired": ax.plot([], [], "--", color="0.45", lw=1.2, label="desired pose q_d (rigid)")[0],
        "base": ax.plot([], [], "-", color="C0", lw=2.0, label="base")[0],
        "spring": ax.plot([], [], ":", color="C0", lw=1.5)[0],
        "link1": ax.plot([], [], "-", color="C3", lw=2.5, label="links B1, B2")[0],
        "link2": ax.plot([], [], "-", color="C3", lw=2.5)[0],
        "joints": ax.plot([], [], "o", color="k", ms=5, label="joints O1, O2")[0],
        "time": ax.text(0.03, 0.96, "", transform=ax.transAxes, va="top", fontsize=9),
    }
    ax.legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    return fig, art


def _draw(art, p, q, qd, t):
    """Set one frame's artists to the pose q, the desired pose qd and the time t."""
    art["desired"].set_data(*_chain(qd).T)
    art["base"].set_data(*base_square(p, q).T)
    art["spring"].set_data(*np.vstack([q["r0"], q["o1"]]).T)
    art["link1"].set_data(*q["link1"].T)
    art["link2"].set_data(*q["link2"].T)
    art["joints"].set_data(*np.vstack([q["o1"], q["o2"]]).T)
    art["time"].set_text(f"t = {t:.2f} s")


def animate_run(
    data,
    out,
    plant: str | None = None,
    magnify: float = MAGNIFY,
    fps: int = FPS,
    every: int | None = None,
    title: str = "IFSM",
) -> Path:
    """Write the animation of the recording `data` ({name: array} with NEEDED: a
    cosim.Result's `.data`, or `read_csv`'s) to `out` (.gif or .mp4); the plant's parameters
    from the FMU `plant` (default: spacerobot.plant_fmu()). Returns the path."""
    import matplotlib.pyplot as plt

    missing = missing_columns(data)
    if missing:
        raise ValueError(f"the recording lacks {', '.join(missing)}, which the animation needs")
    if not (magnify > 0 and math.isfinite(magnify)) or fps < 1:
        raise ValueError(f"magnify must be a positive number and fps >= 1 (got {magnify}, {fps})")
    out = Path(out)
    writer = writer_for(out, fps)
    p = plant_parameters(plant or plant_fmu())
    ks = frame_indices(data["time"], fps, every)
    poses = [pose(p, configuration(data, k, magnify)) for k in ks]
    wanted = [pose(p, desired(data, k)) for k in ks]
    fig, art = _figure(p, poses + wanted, title, magnify)
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        with writer.saving(fig, str(out), DPI):  # the MovieWriter protocol: one grab_frame per frame
            for j, k in enumerate(ks):
                _draw(art, p, poses[j], wanted[j], float(data["time"][k]))
                writer.grab_frame()
    finally:
        plt.close(fig)
    return out


def run_ifsm(plant: str, controller: str, stop_time: float):
    """The paper's IFSM scenario (the controller's defaults, spacerobot.scenarios) through the Master."""
    from spacerobot.cosim import Master
    from spacerobot.scenarios import STEP

    with Master(plant, controller, quiet=True) as m:
        r = m.run(stop_time=stop_time, step=STEP, start_values={"controller": {"mode": "IFSM"}}, record=NEEDED[1:])
    if not r.outcome.ok:
        print(f"the run ended early: {r.outcome}")
    return r


def main(argv=None):
    head, _, rest = __doc__.partition("\n\n")
    p = argparse.ArgumentParser(description=head, epilog=rest, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--csv", help="a recording written by spacerobot-cosim --csv (default: run the IFSM scenario)")
    p.add_argument("--out", default="out/ifsm.gif", help="the animation, .gif or .mp4 (default out/ifsm.gif)")
    p.add_argument("--fps", type=int, default=FPS, help=f"frames per second (default {FPS})")
    p.add_argument("--every", type=int, help="draw every n-th recorded point (default: real time at --fps)")
    p.add_argument("--magnify", type=float, default=MAGNIFY, help=f"factor on q_b and delta (default {MAGNIFY:g})")
    p.add_argument("--stop", type=float, default=10.0, help="stop time of the IFSM run without --csv [s] (default 10)")
    p.add_argument("--plant", help=f"the plant FMU, also for the lengths and masses ({FMU_HELP})")
    p.add_argument("--controller", help=f"the controller FMU, without --csv ({FMU_HELP})")
    args = p.parse_args(argv)
    plant = fmu_argument(p, args.plant, plant_fmu)
    start = time.perf_counter()
    try:
        if args.csv:
            data, title = read_csv(args.csv), Path(args.csv).name
        else:
            data, title = run_ifsm(plant, fmu_argument(p, args.controller, controller_fmu), args.stop).data, "IFSM"
        out = animate_run(data, args.out, plant, args.magnify, args.fps, args.every, title)
    except (OSError, ValueError) as e:
        p.error(str(e))
    print(f"wrote {out} ({out.stat().st_size / 1e6:.2f} MB) in {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
