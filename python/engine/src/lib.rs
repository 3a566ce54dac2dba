//! `spacerobot._engine`: the native co-simulation engine (`cosim`) for Python.
//!
//! One class, `System`: FMUs wired by name, run whole (`run`, which releases the GIL) or
//! step by step (`init`, `step`, `get`, `set`, FMU states). `spacerobot.cosim.Master`
//! is its user; see its docstring for the semantics.
//!
//! Signals come as data, `("constant", values)`, `("sine", amplitude, omega, phase,
//! offset)`, `("table", times, rows, "hold" | "linear")`, or as a Python callable
//! `t -> values` (called with the GIL at every communication point).
//!
//! No `unsafe` here: the FMI calls go through `cosim` and `fmi_import`.
#![forbid(unsafe_code)]

use cosim::{
    Connectors, Coupling, EngineError, Experiment, Fmu, Interpolation, RunSpec, SavedState, Signal,
    System, Value,
};
use numpy::PyArray1;
use pyo3::exceptions::{PyKeyError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString};
use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Duration;

pyo3::create_exception!(
    _engine,
    FmuFailure,
    PyRuntimeError,
    "An FMU call failed in the step-by-step API (its `outcome` attribute says how)."
);

fn to_py(e: EngineError) -> PyErr {
    match e {
        EngineError::Unknown(m) => PyKeyError::new_err(m),
        EngineError::Usage(m) => PyValueError::new_err(m),
        EngineError::Failed(o) => FmuFailure::new_err(o.to_string()),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// A Python value as an engine value (bool before int: a Python bool is an int).
fn value_of(v: &Bound<'_, PyAny>) -> PyResult<Value> {
    if v.is_instance_of::<PyBool>() {
        Ok(Value::Boolean(v.extract()?))
    } else if v.is_instance_of::<PyInt>() {
        Ok(Value::Integer(v.extract()?))
    } else if v.is_instance_of::<PyFloat>() {
        Ok(Value::Real(v.extract()?))
    } else if v.is_instance_of::<PyString>() {
        Ok(Value::String(v.extract()?))
    } else if let Ok(x) = v.extract::<f64>() {
        Ok(Value::Real(x)) // numpy floats
    } else {
        Err(PyValueError::new_err(format!(
            "{} is not a number, a bool or a string",
            v.repr()?
        )))
    }
}

fn py_value(py: Python<'_>, v: Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        Value::Real(x) => x.into_pyobject(py)?.into_any().unbind(),
        Value::Integer(i) => i.into_pyobject(py)?.into_any().unbind(),
        Value::Boolean(b) => PyBool::new(py, b).to_owned().into_any().unbind(),
        Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
    })
}

/// A signal from its Python description.
fn signal_of(spec: &Bound<'_, PyAny>) -> PyResult<Signal> {
    if spec.is_callable() {
        let f: Py<PyAny> = spec.clone().unbind();
        return Ok(Signal::Custom(Box::new(move |t, out: &mut [f64]| {
            Python::attach(|py| {
                let values: Vec<f64> = f
                    .call1(py, (t,))
                    .and_then(|r| r.extract(py))
                    .map_err(|e| e.to_string())?;
                if values.len() != out.len() {
                    return Err(format!(
                        "returned {} values for {} inputs",
                        values.len(),
                        out.len()
                    ));
                }
                out.copy_from_slice(&values);
                Ok(())
            })
        })));
    }
    let kind: String = spec.get_item(0)?.extract()?;
    let item = |i: usize| spec.get_item(i);
    match kind.as_str() {
        "constant" => Ok(Signal::Constant(item(1)?.extract()?)),
        "sine" => Ok(Signal::Sine {
            amplitude: item(1)?.extract()?,
            omega: item(2)?.extract()?,
            phase: item(3)?.extract()?,
            offset: item(4)?.extract()?,
        }),
        "table" => {
            let interpolation = match item(3)?.extract::<String>()?.as_str() {
                "hold" => Interpolation::Hold,
                "linear" => Interpolation::Linear,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "a table's interpolation is \"hold\" or \"linear\", not {other:?}"
                    )));
                }
            };
            Ok(Signal::Table {
                time: item(1)?.extract()?,
                values: item(2)?.extract()?,
                interpolation,
            })
        }
        other => Err(PyValueError::new_err(format!(
            "a signal is a callable or (\"constant\" | \"sine\" | \"table\", ...), not {other:?}"
        ))),
    }
}

/// The native co-simulation system: FMUs wired by name.
#[pyclass(module = "spacerobot._engine", name = "System")]
struct PySystem {
    /// In a Mutex for pyo3's `Sync` bound; `&mut self` methods reach it with `get_mut`.
    system: std::sync::Mutex<System>,
    states: HashMap<u64, SavedState>,
    next_state: u64,
}

impl PySystem {
    fn sys(&mut self) -> &mut System {
        self.system.get_mut().unwrap_or_else(|p| p.into_inner())
    }

    /// The experiment with the start values and signals given from Python; nothing
    /// recorded or bounded, instances kept (`run` and `init` set what they take).
    fn spec(
        &mut self,
        experiment: Experiment,
        start_values: Option<Bound<'_, PyDict>>,
        signals: Option<Bound<'_, PyList>>,
    ) -> PyResult<RunSpec> {
        let (given, mut start_values) = (start_values, Vec::new());
        if let Some(d) = given {
            for (member, values) in d.iter() {
                let m = self
                    .sys()
                    .member(&member.extract::<String>()?)
                    .map_err(to_py)?;
                for (name, value) in values.cast::<PyDict>()?.iter() {
                    start_values.push((m, name.extract()?, value_of(&value)?));
                }
            }
        }
        let (given, mut signals) = (signals, Vec::new());
        if let Some(list) = given {
            for entry in list.iter() {
                let member: String = entry.get_item(0)?.extract()?;
                let m = self.sys().member(&member).map_err(to_py)?;
                signals.push((
                    m,
                    entry.get_item(1)?.extract()?,
                    signal_of(&entry.get_item(2)?)?,
                ));
            }
        }
        Ok(RunSpec {
            experiment,
            step: 1.0,
            start_values,
            signals,
            record: Vec::new(),
            bounds: Vec::new(),
            decimate: 1,
            logging_on: false,
            keep: true,
            timeout: None,
        })
    }

    fn coupling_of(
        &mut self,
        kind: &str,
        first: Option<&str>,
        connectors: &str,
    ) -> PyResult<Coupling> {
        match kind {
            "gauss-seidel" => Ok(Coupling::GaussSeidel {
                first: first
                    .map_or(Ok(0), |f| self.sys().member(f))
                    .map_err(to_py)?,
            }),
            "jacobi" => Ok(Coupling::Jacobi {
                connectors: match connectors {
                    "start" => Connectors::Start,
                    "zero" => Connectors::Zero,
                    "outputs" => Connectors::Outputs,
                    other => {
                        return Err(PyValueError::new_err(format!(
                            "connectors are \"start\", \"zero\" or \"outputs\", not {other:?}"
                        )));
                    }
                },
            }),
            other => Err(PyValueError::new_err(format!(
                "a coupling is \"gauss-seidel\" or \"jacobi\", not {other:?}"
            ))),
        }
    }
}

fn outcome_dict<'py>(py: Python<'py>, o: &cosim::Outcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("status", o.status.name())?;
    d.set_item("time", o.time)?;
    d.set_item("member", o.member.as_deref())?;
    d.set_item("function", o.function)?;
    d.set_item("variable", o.variable.as_deref())?;
    d.set_item("message", &o.message)?;
    d.set_item("log", log_list(&o.log))?;
    Ok(d)
}

fn log_list(log: &[cosim::LogLine]) -> Vec<(String, String, String, String)> {
    log.iter()
        .map(|l| {
            (
                l.instance.clone(),
                l.status_name(),
                l.category.clone(),
                l.message.clone(),
            )
        })
        .collect()
}

#[pymethods]
impl PySystem {
    /// `System([(name, path to .fmu), ...])`: opens the FMUs and wires them by name.
    #[new]
    fn new(py: Python<'_>, members: Vec<(String, PathBuf)>) -> PyResult<Self> {
        let system = py
            .detach(|| {
                let opened = members
                    .into_iter()
                    .map(|(name, path)| Fmu::open(&path).map(|f| (name, f)))
                    .collect::<Result<Vec<_>, _>>()?;
                System::new(opened)
            })
            .map_err(to_py)?;
        let mut system = system;
        system.set_timing(true); // Result.fmu_time
        Ok(Self {
            system: std::sync::Mutex::new(system),
            states: HashMap::new(),
            next_state: 0,
        })
    }

    /// `[(from, to, name)]`: every connection.
    #[getter]
    fn wiring(&mut self) -> Vec<(String, String, String)> {
        let system = self.sys();
        let names = system.member_names();
        system
            .wiring()
            .wires
            .iter()
            .map(|w| {
                (
                    names[w.from].to_owned(),
                    names[w.to].to_owned(),
                    w.name.clone(),
                )
            })
            .collect()
    }

    /// `{member: [inputs nothing feeds]}`.
    #[getter]
    fn unwired(&mut self) -> HashMap<String, Vec<String>> {
        let system = self.sys();
        let names = system.member_names();
        names
            .iter()
            .zip(&system.wiring().unwired)
            .map(|(n, u)| ((*n).to_owned(), u.clone()))
            .collect()
    }

    /// Messages about names that match but do not connect, or connect with other units.
    #[getter]
    fn warnings(&mut self) -> Vec<String> {
        self.sys().wiring().warnings.clone()
    }

    /// Where member `member`'s FMU is unpacked.
    fn folder(&mut self, member: &str) -> PyResult<Option<String>> {
        let m = self.sys().member(member).map_err(to_py)?;
        Ok(self.sys().fmu(m).folder().map(|p| p.display().to_string()))
    }

    /// `(instantiations, resets)` of a member so far.
    fn lifecycle_counts(&mut self, member: &str) -> PyResult<(usize, usize)> {
        let m = self.sys().member(member).map_err(to_py)?;
        Ok(self.sys().lifecycle_counts(m))
    }

    /// `"gauss-seidel"` (from `first`, default the first member) or `"jacobi"` (with
    /// `connectors` `"start"`, `"zero"` or `"outputs"`).
    #[pyo3(signature = (kind, first=None, connectors="start"))]
    fn set_coupling(&mut self, kind: &str, first: Option<&str>, connectors: &str) -> PyResult<()> {
        let c = self.coupling_of(kind, first, connectors)?;
        self.sys().set_coupling(c).map_err(to_py)
    }

    /// `(member, variable)` of a record name.
    fn resolve(&mut self, name: &str) -> PyResult<(String, String)> {
        let system = self.sys();
        let (m, v) = system.resolve(name).map_err(to_py)?;
        let fmu = system.fmu(m);
        Ok((
            system.member_names()[m].to_owned(),
            fmu.description().variables[v].name.clone(),
        ))
    }

    /// One whole run; returns `{"time", "columns", "outcome", "steps", "fmu_time", "log"}`.
    #[pyo3(signature = (stop_time, step, start_time=0.0, tolerance=None, start_values=None,
        signals=None, record=Vec::new(), bounds=Vec::new(), decimate=1, logging_on=false, keep=false,
        timeout=None))]
    #[allow(clippy::too_many_arguments)]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        stop_time: f64,
        step: f64,
        start_time: f64,
        tolerance: Option<f64>,
        start_values: Option<Bound<'py, PyDict>>,
        signals: Option<Bound<'py, PyList>>,
        record: Vec<String>,
        bounds: Vec<(String, f64, f64)>,
        decimate: usize,
        logging_on: bool,
        keep: bool,
        timeout: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let timeout = timeout
            .map(|s| {
                Duration::try_from_secs_f64(s)
                    .ok()
                    .filter(|d| !d.is_zero())
                    .ok_or_else(|| {
                        PyValueError::new_err(format!(
                            "timeout = {s}: it must be a finite number of seconds > 0"
                        ))
                    })
            })
            .transpose()?;
        let experiment = Experiment {
            start_time,
            stop_time: Some(stop_time),
            tolerance,
        };
        let spec = RunSpec {
            step,
            record,
            bounds,
            decimate,
            logging_on,
            keep,
            timeout,
            ..self.spec(experiment, start_values, signals)?
        };
        let system = self.sys();
        let r = py.detach(|| system.run(spec)).map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("time", PyArray1::from_vec(py, r.time))?;
        let columns: Vec<_> = r
            .columns
            .into_iter()
            .map(|c| PyArray1::from_vec(py, c))
            .collect();
        d.set_item("columns", columns)?;
        d.set_item("outcome", outcome_dict(py, &r.outcome)?)?;
        d.set_item("steps", r.steps)?;
        let fmu_time: Vec<f64> = r.fmu_time.iter().map(|t| t.as_secs_f64()).collect();
        d.set_item("fmu_time", fmu_time)?;
        d.set_item("log", log_list(&r.log))?;
        Ok(d)
    }

    /// Instantiates (or resets), sets up, sets the start values and initialises.
    #[pyo3(signature = (start_time=0.0, stop_time=None, tolerance=None, start_values=None,
        signals=None, logging_on=false))]
    fn init<'py>(
        &mut self,
        start_time: f64,
        stop_time: Option<f64>,
        tolerance: Option<f64>,
        start_values: Option<Bound<'py, PyDict>>,
        signals: Option<Bound<'py, PyList>>,
        logging_on: bool,
    ) -> PyResult<()> {
        let experiment = Experiment {
            start_time,
            stop_time,
            tolerance,
        };
        let spec = RunSpec {
            logging_on,
            ..self.spec(experiment, start_values, signals)?
        };
        self.sys().init(spec).map_err(to_py)
    }

    /// One communication step of size `h`: exchange, then every member steps.
    fn step(&mut self, py: Python<'_>, h: f64) -> PyResult<()> {
        let system = self.sys();
        py.detach(|| system.step(h)).map_err(to_py)
    }

    /// `n` communication steps of size `h`.
    fn steps(&mut self, py: Python<'_>, n: usize, h: f64) -> PyResult<()> {
        let system = self.sys();
        py.detach(|| (0..n).try_for_each(|_| system.step(h)))
            .map_err(to_py)
    }

    /// The exchange at the current point only.
    fn exchange(&mut self) -> PyResult<()> {
        self.sys().exchange().map_err(to_py)
    }

    /// Every member's `fmi2DoStep` from the current time, without an exchange.
    fn do_steps(&mut self, h: f64) -> PyResult<()> {
        self.sys().do_steps(h).map_err(to_py)
    }

    /// The current communication point (None before `init`).
    #[getter]
    fn time(&mut self) -> Option<f64> {
        self.sys().time()
    }

    /// The value of a variable (`member.name` or a name one member outputs).
    fn get(&mut self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        py_value(py, self.sys().get(name).map_err(to_py)?)
    }

    /// The values of several Real variables, as floats.
    fn get_reals(&mut self, names: Vec<String>) -> PyResult<Vec<f64>> {
        names
            .iter()
            .map(|n| {
                let v = self.sys().get(n).map_err(to_py)?;
                v.as_f64()
                    .ok_or_else(|| PyValueError::new_err(format!("{n} is a String")))
            })
            .collect()
    }

    /// Sets a variable, typed from its declaration (an Enumeration also by item name).
    fn set(&mut self, name: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        self.sys().set(name, &value_of(value)?).map_err(to_py)
    }

    /// Saves every member's FMU state; returns a handle.
    fn save_state(&mut self) -> PyResult<u64> {
        let s = self.sys().save_state().map_err(to_py)?;
        self.next_state += 1;
        self.states.insert(self.next_state, s);
        Ok(self.next_state)
    }

    /// Restores a saved state (the system's time too).
    fn restore_state(&mut self, handle: u64) -> PyResult<()> {
        let s = self
            .states
            .get(&handle)
            .ok_or_else(|| PyKeyError::new_err(format!("no saved state {handle}")))?;
        let system = self.system.get_mut().unwrap_or_else(|p| p.into_inner());
        system.restore_state(s).map_err(to_py)
    }

    /// Frees a saved state.
    fn free_state(&mut self, handle: u64) -> PyResult<()> {
        let s = self
            .states
            .remove(&handle)
            .ok_or_else(|| PyKeyError::new_err(format!("no saved state {handle}")))?;
        self.sys().free_state(s).map_err(to_py)
    }

    /// The log lines since the last call: `[(instance, status, category, message)]`.
    fn take_log(&mut self) -> Vec<(String, String, String, String)> {
        log_list(&self.sys().take_run_log())
    }

    /// Terminates and frees every instance (the FMUs stay open).
    fn terminate(&mut self) {
        self.states.clear();
        self.sys().terminate();
    }
}

/// The name among `names` that `text` names first as a whole word (the variable an FMU's
/// log message is about), or None.
#[pyfunction]
fn named_in(text: &str, names: Vec<String>) -> Option<String> {
    cosim::outcome::named_in(text, names.iter().map(String::as_str))
}

/// Seeded draws of an FMU's parameters (`cosim::sampling`): one seed, the same draws in
/// Rust and in Python.
#[pyclass(module = "spacerobot._engine", name = "Sampler", frozen)]
struct PySampler {
    sampler: cosim::sampling::Sampler,
}

#[pymethods]
impl PySampler {
    /// `Sampler(fmu, prefix, spread, unit_spreads={unit: spread})`: the Real parameters of
    /// the FMU named `prefix*`, each drawn within ±spread (±the spread of its unit).
    #[new]
    #[pyo3(signature = (fmu, prefix, spread, unit_spreads=HashMap::new()))]
    fn new(
        fmu: PathBuf,
        prefix: &str,
        spread: f64,
        unit_spreads: HashMap<String, f64>,
    ) -> PyResult<Self> {
        let d = cosim::archive::read_description(&fmu).map_err(to_py)?;
        let mut units: Vec<(String, f64)> = unit_spreads.into_iter().collect();
        units.sort_by(|a, b| a.0.cmp(&b.0));
        let sampler = cosim::sampling::Sampler::new(&d, prefix, spread, &units).map_err(to_py)?;
        Ok(Self { sampler })
    }

    /// `[(name, start, spread)]` in the order they are drawn.
    #[getter]
    fn parameters(&self) -> Vec<(String, f64, f64)> {
        self.sampler
            .parameters()
            .iter()
            .map(|p| (p.name.clone(), p.start, p.spread))
            .collect()
    }

    /// Draw `index` of `seed`: `({name: value}, [extra uniforms in [0, 1)])`.
    #[pyo3(signature = (seed, index, extra=0))]
    fn draw(&self, seed: u64, index: u64, extra: usize) -> (Vec<(String, f64)>, Vec<f64>) {
        let d = self.sampler.draw(seed, index, extra);
        (d.values, d.extra)
    }
}

/// The scores of `spacerobot-scores` (see `spacerobot.scoring`).
mod scores {
    use numpy::PyReadonlyArray1;
    use pyo3::prelude::*;

    fn slice<'a>(a: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
        a.as_slice()
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
    }

    /// max |x| over t >= after (all with None); NaN if there is no sample or one is NaN.
    #[pyfunction]
    #[pyo3(signature = (t, x, after=None))]
    pub fn peak(
        t: PyReadonlyArray1<'_, f64>,
        x: PyReadonlyArray1<'_, f64>,
        after: Option<f64>,
    ) -> PyResult<f64> {
        Ok(spacerobot_scores::peak(slice(&t)?, slice(&x)?, after))
    }

    /// The first time after which |e| stays below threshold (None if it never settles).
    #[pyfunction]
    pub fn convergence_time(
        t: PyReadonlyArray1<'_, f64>,
        e: PyReadonlyArray1<'_, f64>,
        threshold: f64,
    ) -> PyResult<Option<f64>> {
        Ok(spacerobot_scores::convergence_time(
            slice(&t)?,
            slice(&e)?,
            threshold,
        ))
    }

    /// Every late error below threshold (a missing or NaN one is not).
    #[pyfunction]
    pub fn tracks(late_errors: Vec<Option<f64>>, threshold: f64) -> bool {
        spacerobot_scores::tracks(&late_errors, threshold)
    }

    /// The outcome class of a run (its name: tracks, off_track, diverged, fmu_error,
    /// timeout) from its status and late errors.
    #[pyfunction]
    pub fn classify(status: &str, late_errors: Vec<Option<f64>>) -> &'static str {
        spacerobot_scores::classify(status, &late_errors).name()
    }

    /// [(name, label)] of every outcome class, in report order.
    #[pyfunction]
    pub fn classes() -> Vec<(&'static str, &'static str)> {
        spacerobot_scores::Class::ALL
            .iter()
            .map(|c| (c.name(), c.label()))
            .collect()
    }

    /// The 95 % Wilson interval (lo, hi) of a share of k in n (None for n = 0 or k > n).
    #[pyfunction]
    pub fn wilson(k: u64, n: u64) -> Option<(f64, f64)> {
        spacerobot_scores::wilson(k, n, spacerobot_scores::Z95)
    }
}

#[pymodule]
fn _engine(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(scores::peak, m)?)?;
    m.add_function(wrap_pyfunction!(scores::convergence_time, m)?)?;
    m.add_function(wrap_pyfunction!(scores::tracks, m)?)?;
    m.add_function(wrap_pyfunction!(scores::classify, m)?)?;
    m.add_function(wrap_pyfunction!(scores::classes, m)?)?;
    m.add_function(wrap_pyfunction!(scores::wilson, m)?)?;
    m.add("THRESHOLD", spacerobot_scores::THRESHOLD)?;
    m.add("LATE", spacerobot_scores::LATE)?;
    m.add("ISM_LATE", spacerobot_scores::ISM_LATE)?;
    m.add("STEADY", spacerobot_scores::STEADY)?;
    m.add_class::<PySystem>()?;
    m.add_class::<PySampler>()?;
    m.add_function(wrap_pyfunction!(named_in, m)?)?;
    m.add("FmuFailure", m.py().get_type::<FmuFailure>())?;
    m.add("PLATFORM", cosim::archive::PLATFORM)?;
    m.add("TIMEOUT_CHECK", cosim::TIMEOUT_CHECK)?;
    Ok(())
}
