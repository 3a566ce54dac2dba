"""The paper's 10 s IFSM run through the two .fmu files, inside Python, on each engine.

    .venv/bin/python tools/bench_cosim.py [--repeat 20] [--plant P] [--controller C]

Times `Master.run(stop_time=10, step=1e-3, record=...)` (the demo's recording: q, e, tau,
q_b) on fresh instances (instantiate, initialise, 10,000 steps, free) and on reused ones
(`reuse=True`, fmi2Reset between runs), for engine="native" and engine="fmpy"; prints the
median and the minimum of `--repeat` runs after one warm-up run (docs/PERFORMANCE.md).
"""

from __future__ import annotations

import argparse
import statistics
import time

from spacerobot import controller_fmu, plant_fmu
from spacerobot.cosim import ENGINES, Master

RECORD = ["q0", "q1", "q2", "e0", "e1", "e2", "tau0", "tau_m1", "tau_m2", "q_b"]


def timings(master: Master, repeat: int, reuse: bool) -> list[float]:
    """Wall times of `repeat` paper runs [s] after a warm-up run."""
    out = []
    for _ in range(repeat + 1):
        t0 = time.perf_counter()
        r = master.run(stop_time=10.0, step=1e-3, record=RECORD, reuse=reuse)
        out.append(time.perf_counter() - t0)
        if not r.outcome.ok:
            raise SystemExit(f"the paper's run failed: {r.outcome}")
    return out[1:]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.partition("\n\n")[0])
    p.add_argument("--repeat", type=int, default=20, help="timed runs per case (default 20)")
    p.add_argument("--plant", help="the plant FMU (default: spacerobot.plant_fmu())")
    p.add_argument("--controller", help="the controller FMU (default: spacerobot.controller_fmu())")
    args = p.parse_args(argv)
    plant, controller = args.plant or plant_fmu(), args.controller or controller_fmu()
    print("| engine | instances | median [ms] | min [ms] |\n|---|---|---|---|")
    for engine in ENGINES:
        with Master(plant, controller, quiet=True, engine=engine) as m:
            for reuse in (False, True):
                t = timings(m, args.repeat, reuse)
                kind = "reused (fmi2Reset)" if reuse else "fresh"
                print(f"| {engine} | {kind} | {1e3 * statistics.median(t):.1f} | {1e3 * min(t):.1f} |")


if __name__ == "__main__":
    main()
