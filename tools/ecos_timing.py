"""Wall time of the 10 s closed loop (IFSM, 1 ms) in ecospy and in spacerobot.cosim's master,
for the engine decision in docs/PERFORMANCE.md. Usage, after `make fmus`:

    .venv/bin/python tools/ecos_timing.py [--repeats 5]

Prints, per engine, the fastest and slowest of the repeats: ecos from the .ssp without
recording, ecos recording the 13 signals the sweep scores (read by a listener after each
step), and our master recording the same 13.
"""

import argparse
import time

from ecospy import EcosLib, EcosSimulation, SimulationListener
from spacerobot.cosim import Master

SSP = "dist/FlexibleSpaceRobot_IFSM.ssp"
PLANT, CONTROLLER = "dist/FlexibleSpaceRobot.fmu", "dist/IfsmController.fmu"
SIGNALS = ["q0", "q1", "q2", "q_b", "sigma1", "sigma2", "delta11", "delta12", "delta21", "delta22"]
SIGNALS += ["tau0", "tau_m1", "tau_m2"]
STEPS, STEP = 10_000, 1e-3


def ecos(record):
    """(set-up and initialisation, the 10,000 steps) in seconds."""
    start = time.perf_counter()
    sim = EcosSimulation(ssp_path=SSP, step_size=STEP)
    ids = [f"{'controller' if n.startswith('tau') else 'plant'}::{n}" for n in SIGNALS]
    rows = []

    class Recorder(SimulationListener):
        def post(self, info):
            rows.append([sim.get_real(i) for i in ids])

    if record:
        sim.add_listener("recorder", Recorder())
    assert sim.init(parameter_set="paper")
    ready = time.perf_counter()
    sim.step(STEPS)
    done = time.perf_counter()
    sim.terminate()
    sim.free()
    assert not record or len(rows) == STEPS
    return ready - start, done - ready


def ours():
    """(whole run, time inside the FMU calls) in seconds."""
    with Master(PLANT, CONTROLLER, quiet=True) as m:
        r = m.run(stop_time=STEPS * STEP, step=STEP, record=SIGNALS)
    assert r.outcome.ok, r.outcome
    return r.wall_time, sum(r.fmu_time.values())


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeats", type=int, default=5)
    a = p.parse_args()
    EcosLib.set_log_level("err")
    for label, f in [("ecos, unrecorded", lambda: ecos(False)), ("ecos, 13 recorded", lambda: ecos(True))]:
        setup, steps = zip(*(f() for _ in range(a.repeats)))
        print(f"{label}: steps {min(steps):.3f}-{max(steps):.3f} s, set-up {min(setup):.3f}-{max(setup):.3f} s")
    wall, inside = zip(*(ours() for _ in range(a.repeats)))
    inside = f"{min(inside):.3f}-{max(inside):.3f} s"
    print(f"spacerobot.cosim, 13 recorded: {min(wall):.3f}-{max(wall):.3f} s, in the FMUs {inside}")


if __name__ == "__main__":
    main()
