"""Small helpers around the FlexibleSpaceRobot FMU for tests and scripts."""

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

COORDINATES = ["q_b", "q0", "q1", "q2", "delta11", "delta12", "delta21", "delta22", "qm1", "qm2"]
STATES = COORDINATES + [c + "_dot" for c in COORDINATES]
INPUTS = ["tau0", "tau_m1", "tau_m2", "d0", "d1", "d2"]

# The paper's configuration with the base spring, both links and joint 1 deflected.
DEFLECTED = {"q_b": 0.005, "delta11": 0.01, "delta12": -0.002, "delta21": 0.008, "qm1": 0.35, "q0_dot": 0.2}


def simulate(
    fmu,
    stop_time=10.0,
    step=1e-3,
    tolerance=None,
    start_values=None,
    inputs=None,
    fmi_type="CoSimulation",
    output=None,
    **kw,
):
    """simulate_fmu with all states recorded; `inputs` is a dict of constant inputs or an
    FMPy input signal (a structured array with a "time" column)."""
    signals = inputs if isinstance(inputs, np.ndarray) else None
    if isinstance(inputs, dict) and inputs:
        names = list(inputs)
        dtype = [("time", np.float64)] + [(n, np.float64) for n in names]
        signals = np.array([(0.0, *inputs.values()), (stop_time, *inputs.values())], dtype=dtype)
    return simulate_fmu(
        fmu,
        stop_time=stop_time,
        output_interval=step,
        step_size=step if fmi_type == "ModelExchange" else None,
        relative_tolerance=tolerance,
        start_values=start_values or {},
        input=signals,
        fmi_type=fmi_type,
        output=output or STATES + ["energy"],
        **kw,
    )


class Slave:
    """An FMU2Slave with value references looked up by name (for call-level tests)."""

    def __init__(self, fmu, instance_name="plant", unzipdir=None):
        self.md = read_model_description(fmu)
        self.unzipdir = unzipdir or extract(fmu)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.fmu.instantiate()

    def init(self, start_values=None, tolerance=None):
        self.fmu.setupExperiment(tolerance=tolerance, startTime=0.0)
        self.set(start_values or {})
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        return self

    def set(self, values):
        for name, value in values.items():
            self.fmu.setReal([self.vr[name]], [value])

    def get(self, names):
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def run(self, t0, t1, h):
        """Steps from t0 to t1 with step h; returns the states at t1."""
        n = round((t1 - t0) / h)
        for i in range(n):
            self.fmu.doStep(currentCommunicationPoint=t0 + i * h, communicationStepSize=h)
        return self.get(STATES)

    def free(self):
        """Terminates (where the state allows it: not after an fmi2Error) and frees."""
        from fmpy.fmi1 import FMICallException

        try:
            self.fmu.terminate()
        except FMICallException:
            pass  # fmi2Terminate is not allowed in the Error state; freeing is
        self.fmu.freeInstance()
