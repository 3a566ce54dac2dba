"""What a co-simulation run gives back, whichever engine ran it: the recorded signals, how
the run ended (an `Outcome`, never a traceback) and the FMUs' log lines."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

ROLES = ("plant", "controller")
STATUS_LABELS = ["ok", "warning", "discard", "error", "fatal", "pending"]


def bounds_of(bounds) -> list[tuple[str, float, float]]:
    """`Master.run`'s bounds {name: limit on |value|, or (lo, hi)} as (name, lo, hi)."""
    out = []
    for name, b in (bounds or {}).items():
        lo, hi = (-abs(b), abs(b)) if np.isscalar(b) else (b[0], b[1])
        out.append((name, float(lo), float(hi)))
    return out


@dataclass
class LogLine:
    """One message an FMU sent to the logger callback."""

    instance: str
    status: str
    category: str
    message: str

    def __str__(self):
        return f"[{self.instance}] {self.status.upper()} {self.category}: {self.message}"


@dataclass
class Outcome:
    """How a run ended.

    status: "ok" (reached the stop time), "warning" never (warnings are only logged),
    "discard" / "error" / "fatal" (an FMI call returned that status), "nonfinite" (an
    exchanged or recorded value was NaN/inf), "bound" (a user bound was violated).
    """

    status: str = "ok"
    time: float | None = None  # communication point at which it happened
    fmu: str | None = None  # role: "plant" or "controller"
    function: str | None = None  # the FMI function that failed, if any
    variable: str | None = None  # the variable named by the FMU's log or by the check
    message: str = ""
    log: list[LogLine] = field(default_factory=list)  # the log lines of the failing FMU

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def diverged(self) -> bool:
        return not self.ok

    def __str__(self):
        if self.ok:
            return "ok"
        where = f" in {self.fmu}" if self.fmu else ""
        what = f" ({self.variable})" if self.variable else ""
        when = f" at t = {self.time:.4f} s" if self.time is not None else ""
        return f"{self.status}{where}{when}{what}: {self.message}"


@dataclass
class Result:
    """Recorded signals (`result["q0"]`, `result.time`), the outcome and timings."""

    data: dict[str, np.ndarray]
    outcome: Outcome
    wired: list[tuple[str, str, str]]  # (from role, to role, name)
    unwired: dict[str, list[str]]  # role -> inputs that nothing feeds
    steps: int  # doStep pairs completed
    step_size: float
    wall_time: float  # whole run incl. instantiation and initialisation [s]
    fmu_time: dict[str, float]  # role -> time spent inside that FMU's calls [s]
    log: list[LogLine]
    engine: str = "native"  # which engine ran it: "native" or "fmpy"

    @property
    def time(self) -> np.ndarray:
        return self.data["time"]

    def __getitem__(self, name):
        return self.data[name]

    def __contains__(self, name):
        return name in self.data

    def summary(self) -> str:
        fmu = ", ".join(f"{r} {t:.2f} s" for r, t in self.fmu_time.items())
        return (
            f"{self.outcome}; {self.steps} steps of {self.step_size:g} s; wall {self.wall_time:.2f} s "
            f"(inside FMU calls: {fmu}; engine {self.engine})"
        )
