"""`spacerobot-cosim PLANT.fmu CONTROLLER.fmu [--set ROLE.NAME=VALUE ...]`: one
co-simulation of two FMUs wired by name (spacerobot.cosim.Master), its summary and, on
request, its recording as CSV."""

from __future__ import annotations

import argparse
import re
import sys

import numpy as np

from spacerobot import cosim
from spacerobot.signals import constant


def _parse_sets(items):
    out = {"plant": {}, "controller": {}}
    for item in items or []:
        key, _, value = item.partition("=")
        role, _, name = key.partition(".")
        if role not in out or not name or not value:
            raise SystemExit(f"--set {item!r}: expected plant.NAME=VALUE or controller.NAME=VALUE")
        try:
            out[role][name] = int(value) if re.fullmatch(r"[+-]?\d+", value) else float(value)
        except ValueError:
            out[role][name] = value  # an enumeration item name or a string
    return out


def main(argv=None):
    head, _, rest = cosim.__doc__.partition("\n\n")
    p = argparse.ArgumentParser(
        description=head + " Wires every output to the input of the same name.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=rest,
    )
    p.add_argument("plant", help="FMU whose outputs are read first (e.g. dist/FlexibleSpaceRobot.fmu)")
    p.add_argument("controller", help="the other FMU (may have direct feedthrough, e.g. dist/IfsmController.fmu)")
    p.add_argument("--stop", type=float, default=10.0, help="stop time [s] (default 10)")
    p.add_argument("--step", type=float, default=1e-3, help="communication step [s] (default 1e-3)")
    p.add_argument("--set", action="append", metavar="ROLE.NAME=VALUE", help="start value / parameter (repeatable)")
    p.add_argument("--disturbance", metavar="D0,D1,D2", help="constant values for the plant inputs d0,d1,d2")
    p.add_argument("--record", default="", help="comma-separated variables to record (default: every wired one)")
    p.add_argument("--csv", help="write the recording to this CSV file")
    p.add_argument("--log", action="store_true", help="debug logging on and echo every log line")
    p.add_argument(
        "--engine", choices=cosim.ENGINES, default="native", help="the co-simulation engine (default native)"
    )
    args = p.parse_args(argv)

    with cosim.Master(args.plant, args.controller, engine=args.engine) as m:
        record = [r for r in args.record.split(",") if r] or [n for _, _, n in m.wired]
        dist = constant([float(x) for x in args.disturbance.split(",")]) if args.disturbance else None
        print("wired: " + ", ".join(f"{s}.{n} -> {d}" for s, d, n in m.wired))
        r = m.run(
            stop_time=args.stop,
            step=args.step,
            start_values=_parse_sets(args.set),
            record=record,
            disturbance=dist,
            logging_on=args.log,
            echo_log=args.log,
        )
    print(r.summary())
    for line in r.outcome.log[-5:]:
        print(f"  {line}")
    if args.csv:
        names = list(r.data)
        np.savetxt(
            args.csv, np.column_stack([r.data[n] for n in names]), delimiter=",", header=",".join(names), comments=""
        )
        print(f"wrote {args.csv}")
    for name in record[:8]:
        if len(r[name]):
            print(f"  {name}: final {r[name][-1]:.6g}, max |.| {np.max(np.abs(r[name])):.6g}")
    return 0 if r.outcome.ok else 1


if __name__ == "__main__":
    sys.exit(main())
