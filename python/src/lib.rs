//! Python bindings of flapopt: the `flapopt._flapopt` extension module,
//! re-exported by the `flapopt` package (see `flapopt/_flapopt.pyi` for the
//! Python-side documentation of every call).
//!
//! Everything slow runs with the interpreter detached (other Python threads
//! keep running); optimizer batches and sweep points run on flapopt's rayon
//! threads. Ctrl-C during an optimisation or sweep is noticed while
//! waiting: no new evaluation starts, the ones in flight finish, then
//! `KeyboardInterrupt` is raised; during one simulation, when it returns.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use flapopt::{
    optimize_until, parse_overrides, DesignVariable, Method, OptResult, ProblemFile, Record,
    RunChoice, Scale, SimError, SimResult, VariableSpec, WingDesign, DEFAULT_ORIGIN,
    HAWKMOTH_BENCHMARK,
};
use numpy::IntoPyArray;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rayon::prelude::*;
use serde_json::Value;

create_exception!(
    flapopt,
    SimulationError,
    PyRuntimeError,
    "A simulation produced no result (it diverged or found no periodic state)."
);

/// Where a problem's text comes from (re-read with the overrides on every
/// change, exactly as the command line loads `FILE --set ...`).
#[derive(Clone, Debug)]
enum Source {
    File(PathBuf),
    Text { text: String, origin: String },
}

/// A problem file with its `--set` overrides, validated.
#[pyclass(module = "flapopt")]
struct Problem {
    source: Source,
    /// The overrides, as `key=value` texts, in order.
    sets: Vec<String>,
    file: ProblemFile,
}

fn value_error(e: impl ToString) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn sim_error(e: SimError) -> PyErr {
    match e {
        SimError::Param(p) => value_error(p),
        e => SimulationError::new_err(e.to_string()),
    }
}

impl Source {
    /// How the problem is named in messages.
    fn origin(&self) -> String {
        match self {
            Source::File(p) => p.display().to_string(),
            Source::Text { origin, .. } => origin.clone(),
        }
    }

    fn load(&self, sets: &[String]) -> PyResult<ProblemFile> {
        let overrides = parse_overrides(sets).map_err(value_error)?;
        match self {
            Source::File(path) => ProblemFile::load(Some(path), &overrides),
            Source::Text { text, origin } => ProblemFile::from_toml(text, origin, &overrides),
        }
        .map_err(value_error)
    }
}

/// `value` as the text after `=` of a `--set` (floats in their shortest
/// exact form).
fn set_text(value: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = value.cast::<pyo3::types::PyBool>() {
        return Ok(b.is_true().to_string());
    }
    if let Ok(i) = value.extract::<i64>() {
        return Ok(i.to_string());
    }
    if let Ok(f) = value.extract::<f64>() {
        return Ok(format!("{f:?}"));
    }
    value.str()?.extract()
}

/// Runs `work` on a scoped thread with the interpreter detached, checking
/// for signals while it runs; on one (Ctrl-C) `stop` is set, `work` is
/// left to finish what is in flight, and the signal's error is returned
/// beside the result.
fn interruptible<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> (T, Option<PyErr>) {
    py.detach(|| {
        std::thread::scope(|s| {
            let (done, finished) = mpsc::channel();
            let worker = s.spawn(move || {
                // The receiver outlives the worker: the send cannot fail.
                let _ = done.send(work());
            });
            let mut signal = None;
            let out = loop {
                match finished.recv_timeout(Duration::from_millis(50)) {
                    Ok(out) => break out,
                    Err(RecvTimeoutError::Timeout) if signal.is_none() => {
                        if let Err(e) = Python::attach(|py| py.check_signals()) {
                            stop.store(true, Ordering::SeqCst);
                            signal = Some(e);
                        }
                    }
                    Err(RecvTimeoutError::Timeout) => {}
                    // The worker panicked: join it to pass its panic on.
                    Err(RecvTimeoutError::Disconnected) => {
                        std::panic::resume_unwind(worker.join().expect_err("it panicked"))
                    }
                }
            };
            (out, signal)
        })
    })
}

/// A serde value as a Python object (through `json.loads`, so every float
/// is the one the command line's JSON holds).
fn to_python<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The design variables of `x` by key, in physical units.
fn variables<'py>(py: Python<'py>, design: &WingDesign, x: &[f64]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for ((v, _), value) in design.variables().iter().zip(design.to_physical(x)) {
        d.set_item(v.key(), value)?;
    }
    Ok(d)
}

#[pymethods]
impl Problem {
    /// Load a problem file (TOML).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Problem> {
        Problem::new(Source::File(path))
    }

    /// A problem from TOML text; `origin` names it in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<string>"))]
    fn from_toml(text: String, origin: &str) -> PyResult<Problem> {
        Problem::new(Source::Text {
            text,
            origin: origin.to_string(),
        })
    }

    /// The built-in hawkmoth benchmark (the command line's default problem).
    #[staticmethod]
    fn benchmark() -> PyResult<Problem> {
        Problem::new(Source::Text {
            text: HAWKMOTH_BENCHMARK.to_string(),
            origin: DEFAULT_ORIGIN.to_string(),
        })
    }

    /// Override one field, as `--set key=value` does; raises ValueError with
    /// the command line's message when the key or value is refused (the
    /// problem is then unchanged).
    fn set(&mut self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut sets = self.sets.clone();
        sets.push(format!("{key}={}", set_text(value)?));
        self.file = self.source.load(&sets)?;
        self.sets = sets;
        Ok(())
    }

    /// The overrides applied so far, as `key=value` texts.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.sets.clone()
    }

    /// The problem as run (file plus overrides), as nested dicts.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.file)
    }

    /// Simulate to the periodic steady state (`flapopt simulate`).
    fn simulate(&self, py: Python<'_>) -> PyResult<PySimResult> {
        let params = self.file.params.clone();
        // One simulation runs on this thread (a hand-off to a watching
        // thread costs a wake-up on a busy machine); a Ctrl-C during it is
        // raised when it returns.
        let out = py.detach(|| {
            let start = Instant::now();
            flapopt::simulate(&params).map(|r| (r, start.elapsed().as_secs_f64()))
        });
        py.check_signals()?;
        let (r, elapsed_s) = out.map_err(sim_error)?;
        Ok(PySimResult { r, elapsed_s })
    }

    /// Optimise the springs (`flapopt optimize`); see the stubs.
    #[pyo3(signature = (method = None, budget = None, seed = None, min_lift = None, callback = None))]
    fn optimize(
        &self,
        py: Python<'_>,
        method: Option<&str>,
        budget: Option<usize>,
        seed: Option<u64>,
        min_lift: Option<f64>,
        callback: Option<Py<PyAny>>,
    ) -> PyResult<PyOptResult> {
        // A design error names the problem, as on the command line.
        let in_problem =
            |e: flapopt::DesignError| value_error(format!("{}: {e}", self.source.origin()));
        let design = self.file.design(min_lift).map_err(in_problem)?;
        let asked = RunChoice {
            method: method
                .map(str::parse::<Method>)
                .transpose()
                .map_err(value_error)?,
            budget,
            seed,
        };
        let settings = RunChoice::resolve(self.file.optimize.as_ref(), &asked)
            .map_err(in_problem)?
            .settings(&design);
        let stop = AtomicBool::new(false);
        let failed: Mutex<Option<PyErr>> = Mutex::new(None);
        let count = AtomicUsize::new(0);
        let observer = |r: &Record| {
            if let Some(cb) = &callback {
                let n = count.fetch_add(1, Ordering::SeqCst);
                let stops = Python::attach(|py| -> PyResult<bool> {
                    let record = record_dict(py, &design, n, r)?;
                    cb.call1(py, (record,))?.bind(py).is_truthy()
                });
                match stops {
                    Ok(true) => stop.store(true, Ordering::SeqCst),
                    Ok(false) => {}
                    Err(e) => {
                        failed
                            .lock()
                            .unwrap_or_else(|p| p.into_inner())
                            .get_or_insert(e);
                        stop.store(true, Ordering::SeqCst);
                    }
                }
            }
            if stop.load(Ordering::SeqCst) {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        let (run, signal) =
            interruptible(py, &stop, || optimize_until(&design, &settings, &observer));
        let run = run.map_err(value_error)?;
        let result = PyOptResult::new(py, &design, &run)?;
        let raised = failed
            .into_inner()
            .unwrap_or_else(|p| p.into_inner())
            .or(signal);
        match raised {
            Some(e) => {
                // The finished evaluations stay reachable from the exception.
                let _ = e.value(py).setattr("result", Py::new(py, result)?);
                Err(e)
            }
            None => Ok(result),
        }
    }

    /// Simulate every point of a 1-D or 2-D grid (`flapopt sweep`); see
    /// the stubs.
    #[pyo3(signature = (x, y = None))]
    fn sweep<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyTuple>,
        y: Option<&Bound<'py, PyTuple>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut axes = vec![Axis::parse("x", x)?];
        if let Some(y) = y {
            axes.push(Axis::parse("y", y)?);
        }
        // Every axis value is checked like `--set` before anything runs.
        for axis in &axes {
            for &v in &axis.values {
                self.at(&[(axis, v)])?;
            }
        }
        let (nx, ny) = (
            axes[0].values.len(),
            axes.get(1).map_or(1, |a| a.values.len()),
        );
        let coordinates = |i: usize| -> Vec<(&Axis, f64)> {
            let mut c = vec![(&axes[0], axes[0].values[i % nx])];
            if let Some(a) = axes.get(1) {
                c.push((a, a.values[i / nx]));
            }
            c
        };
        let stop = AtomicBool::new(false);
        let (points, signal) = interruptible(py, &stop, || {
            (0..nx * ny)
                .into_par_iter()
                .with_max_len(1)
                .map(|i| -> Result<Vec<f64>, String> {
                    if stop.load(Ordering::SeqCst) {
                        return Err("interrupted".into());
                    }
                    let params = self.at(&coordinates(i)).map_err(|e| e.to_string())?;
                    // Only the columns are kept, not the result (its final
                    // cycle and step data are ~0.3 MB a point).
                    let r = flapopt::simulate(&params).map_err(|e| e.to_string())?;
                    Ok(SWEPT.iter().map(|(_, get)| get(&r)).collect())
                })
                .collect::<Vec<_>>()
        });
        if let Some(e) = signal {
            return Err(e);
        }
        let out = PyDict::new(py);
        for (k, axis) in axes.iter().enumerate() {
            let column: Vec<f64> = (0..nx * ny).map(|i| coordinates(i)[k].1).collect();
            out.set_item(&axis.name, column.into_pyarray(py))?;
        }
        for (k, (name, _)) in SWEPT.iter().enumerate() {
            let column: Vec<f64> = points
                .iter()
                .map(|p| p.as_ref().map_or(f64::NAN, |row| row[k]))
                .collect();
            out.set_item(name, column.into_pyarray(py))?;
        }
        let failures: Vec<Option<String>> = points.into_iter().map(Result::err).collect();
        out.set_item("failure", failures)?;
        out.set_item("shape", (ny, nx))?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!(
            "Problem({:?}, overrides={:?})",
            self.source.origin(),
            self.sets
        )
    }
}

impl Problem {
    fn new(source: Source) -> PyResult<Problem> {
        Ok(Problem {
            file: source.load(&[])?,
            source,
            sets: Vec::new(),
        })
    }

    /// The parameters with the axis values set, as `--set` would.
    fn at(&self, values: &[(&Axis, f64)]) -> PyResult<flapopt::Params> {
        let mut sets = self.sets.clone();
        sets.extend(values.iter().map(|(a, v)| format!("{}={v:?}", a.field)));
        Ok(self.source.load(&sets)?.params)
    }
}

/// A sweep column: its name and its value in a result.
type Column = (&'static str, fn(&SimResult) -> f64);

/// The columns of a sweep besides the axes.
const SWEPT: [Column; 11] = [
    ("mean_lift_n", |r| r.mean_lift_n),
    ("mean_power_w", |r| r.mean_power_w),
    ("mean_positive_power_w", |r| r.mean_positive_power_w),
    ("lift_per_power_n_per_w", |r| r.lift_per_power_n_per_w),
    ("phase_lag_deg", |r| r.phase_lag_deg),
    ("amplitude_phi_w_deg", |r| r.amplitude_deg.phi_w),
    ("amplitude_alpha_deg", |r| r.amplitude_deg.alpha),
    ("max_floquet_modulus", |r| r.stability.max_floquet_modulus),
    ("stable", |r| f64::from(u8::from(r.stability.stable))),
    ("max_floquet_modulus_error", |r| {
        r.stability.modulus_error.unwrap_or(f64::NAN)
    }),
    ("verdict_resolved", |r| {
        f64::from(u8::from(r.stability.resolved))
    }),
];

/// One sweep axis: `(name, min, max, n[, "linear" | "log"])`.
struct Axis {
    name: String,
    field: String,
    values: Vec<f64>,
}

impl Axis {
    fn parse(arg: &str, t: &Bound<'_, PyTuple>) -> PyResult<Axis> {
        let form = format!(
            "{arg}: expected (name, min, max, n) or (name, min, max, n, \"log\"), got {}",
            t.repr()?
        );
        if !(4..=5).contains(&t.len()) {
            return Err(value_error(form));
        }
        let name: String = t.get_item(0)?.extract()?;
        let (min, max): (f64, f64) = (t.get_item(1)?.extract()?, t.get_item(2)?.extract()?);
        let n: usize = t.get_item(3)?.extract()?;
        let scale = match t.len() {
            5 => t.get_item(4)?.extract::<String>()?,
            _ => "linear".into(),
        };
        let bad = |why: String| value_error(format!("{arg} {name}: {why}"));
        let scale = match scale.as_str() {
            "linear" => Scale::Linear,
            "log" => Scale::Log,
            s => return Err(bad(format!("scale {s:?} must be \"linear\" or \"log\""))),
        };
        if !(min.is_finite() && max.is_finite() && min < max) {
            return Err(bad(format!(
                "range {min}..{max} must be finite with min < max"
            )));
        }
        if scale == Scale::Log && min <= 0.0 {
            return Err(bad(format!("min {min} must be > 0 on a log scale")));
        }
        if n < 2 {
            return Err(bad(format!("n = {n} must be an integer >= 2")));
        }
        let field = DESIGN_VARIABLES
            .into_iter()
            .find(|v| v.key() == name)
            .map_or_else(|| name.clone(), |v| v.field().to_string());
        let spec = VariableSpec::new(min, max, scale);
        let values = (0..n)
            .map(|i| spec.at_unit(i as f64 / (n - 1) as f64))
            .collect();
        Ok(Axis {
            name,
            field,
            values,
        })
    }
}

const DESIGN_VARIABLES: [DesignVariable; 4] = [
    DesignVariable::KAlpha,
    DesignVariable::KPhi,
    DesignVariable::Amplitude,
    DesignVariable::Frequency,
];

/// One finished evaluation, for the optimisation callback.
fn record_dict<'py>(
    py: Python<'py>,
    design: &WingDesign,
    n: usize,
    r: &Record,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("evaluation", n)?;
    d.set_item("variables", variables(py, design, &r.x)?)?;
    d.set_item("lift_per_power_n_per_w", r.objective())?;
    d.set_item("violation", r.violation())?;
    d.set_item("feasible", r.is_feasible())?;
    d.set_item("failure", r.outcome.as_ref().err().map(ToString::to_string))?;
    Ok(d)
}

/// The result of one simulation.
#[pyclass(name = "SimResult", module = "flapopt", frozen)]
struct PySimResult {
    r: SimResult,
    /// Wall time of the Rust simulation alone (s); NaN when the result
    /// comes from an optimisation's memo.
    elapsed_s: f64,
}

impl From<SimResult> for PySimResult {
    fn from(r: SimResult) -> Self {
        PySimResult {
            r,
            elapsed_s: f64::NAN,
        }
    }
}

#[pymethods]
impl PySimResult {
    /// Mean lift L̄ (N).
    #[getter]
    fn mean_lift_n(&self) -> f64 {
        self.r.mean_lift_n
    }
    /// Net mean driver power P̄ (W).
    #[getter]
    fn mean_power_w(&self) -> f64 {
        self.r.mean_power_w
    }
    /// Mean positive driver power P̄₊ (W).
    #[getter]
    fn mean_positive_power_w(&self) -> f64 {
        self.r.mean_positive_power_w
    }
    /// Mean aerodynamic dissipation (W).
    #[getter]
    fn mean_aero_dissipation_w(&self) -> f64 {
        self.r.mean_aero_dissipation_w
    }
    /// L̄ / P̄ (N/W).
    #[getter]
    fn lift_per_power_n_per_w(&self) -> f64 {
        self.r.lift_per_power_n_per_w
    }
    /// Phase lag of φ_w behind φ (degrees).
    #[getter]
    fn phase_lag_deg(&self) -> f64 {
        self.r.phase_lag_deg
    }
    /// Whether the periodic search converged.
    #[getter]
    fn converged(&self) -> bool {
        self.r.converged
    }
    /// Cycles integrated.
    #[getter]
    fn cycles(&self) -> usize {
        self.r.cycles
    }
    /// Wall time of the Rust simulation alone (s), without the binding's
    /// own work; NaN for the results of an optimisation.
    #[getter]
    fn elapsed_s(&self) -> f64 {
        self.elapsed_s
    }
    /// "stable", "UNSTABLE" or "UNKNOWN".
    #[getter]
    fn verdict(&self) -> String {
        self.r.stability.verdict().to_string()
    }
    /// Half peak-to-peak amplitudes (degrees), by coordinate.
    #[getter]
    fn amplitude_deg<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.r.amplitude_deg)
    }
    /// Floquet multipliers and the verdict's evidence.
    #[getter]
    fn stability<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.r.stability)
    }
    /// Work counters.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.r.stats)
    }
    /// How the periodic state was found.
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.r.status)
    }
    /// The final cycle's time series: name → 1-D float64 array, one entry
    /// per time step (units in the name's suffix; angles in rad).
    #[getter]
    fn timeseries<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let value = serde_json::to_value(&self.r.final_cycle)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let d = PyDict::new(py);
        if let Value::Object(map) = value {
            for (name, column) in map {
                let Value::Array(items) = column else {
                    continue;
                };
                let v: Vec<f64> = items
                    .iter()
                    .map(|x| x.as_f64().unwrap_or(f64::NAN))
                    .collect();
                d.set_item(name, v.into_pyarray(py))?;
            }
        }
        Ok(d)
    }
    /// Everything `flapopt simulate --format json` prints, as dicts.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.r)
    }
    fn __repr__(&self) -> String {
        format!(
            "SimResult(mean_lift_n={:?}, mean_power_w={:?}, lift_per_power_n_per_w={:?}, {})",
            self.r.mean_lift_n,
            self.r.mean_power_w,
            self.r.lift_per_power_n_per_w,
            self.r.stability.verdict()
        )
    }
}

/// The result of one optimisation.
#[pyclass(name = "OptResult", module = "flapopt", frozen)]
struct PyOptResult {
    /// The method that ran.
    #[pyo3(get)]
    method: String,
    /// Simulations made.
    #[pyo3(get)]
    evaluations: usize,
    /// Why the run stopped.
    #[pyo3(get)]
    stop_reason: String,
    /// The best feasible design (dict) or None.
    #[pyo3(get)]
    best: Py<PyAny>,
    /// Column name → array over the evaluations, in order.
    #[pyo3(get)]
    history: Py<PyAny>,
    /// The distinct local optima, best first (dicts).
    #[pyo3(get)]
    alternatives: Py<PyAny>,
}

impl PyOptResult {
    fn new(py: Python<'_>, design: &WingDesign, run: &OptResult) -> PyResult<PyOptResult> {
        let point = |index: usize| -> PyResult<Bound<'_, PyDict>> {
            let r = &run.history[index];
            let d = record_dict(py, design, index, r)?;
            let result = design.result_at(&r.x).map(PySimResult::from);
            d.set_item("result", result.map(|r| Py::new(py, r)).transpose()?)?;
            Ok(d)
        };
        let best = match run.best {
            Some(i) => point(i)?.into_any().unbind(),
            None => py.None(),
        };
        let alternatives = PyList::empty(py);
        for a in &run.alternatives {
            let d = point(a.index)?;
            d.set_item("margin", a.margin)?;
            alternatives.append(d)?;
        }
        let h = PyDict::new(py);
        let physical: Vec<Vec<f64>> = run
            .history
            .iter()
            .map(|r| design.to_physical(&r.x))
            .collect();
        for (k, (v, _)) in design.variables().iter().enumerate() {
            let column: Vec<f64> = physical.iter().map(|x| x[k]).collect();
            h.set_item(v.key(), column.into_pyarray(py))?;
        }
        let objective: Vec<f64> = run
            .history
            .iter()
            .map(|r| r.objective().unwrap_or(f64::NAN))
            .collect();
        h.set_item("lift_per_power_n_per_w", objective.into_pyarray(py))?;
        let violation: Vec<f64> = run.history.iter().map(Record::violation).collect();
        h.set_item("violation", violation.into_pyarray(py))?;
        let feasible: Vec<bool> = run.history.iter().map(Record::is_feasible).collect();
        h.set_item("feasible", feasible.into_pyarray(py))?;
        let best_so_far: Vec<f64> = run
            .best_so_far()
            .into_iter()
            .map(|b| b.unwrap_or(f64::NAN))
            .collect();
        h.set_item("best_so_far", best_so_far.into_pyarray(py))?;
        let failure: Vec<Option<String>> = run
            .history
            .iter()
            .map(|r| r.outcome.as_ref().err().map(ToString::to_string))
            .collect();
        h.set_item("failure", failure)?;
        Ok(PyOptResult {
            method: run.method.to_string(),
            evaluations: run.evaluations,
            stop_reason: run.stop_reason.to_string(),
            best,
            history: h.into_any().unbind(),
            alternatives: alternatives.into_any().unbind(),
        })
    }
}

#[pymethods]
impl PyOptResult {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "OptResult(method={:?}, evaluations={}, stop_reason={:?}, best={})",
            self.method,
            self.evaluations,
            self.stop_reason,
            self.best.bind(py).repr()?
        ))
    }
}

/// The flapopt extension module.
#[pymodule]
fn _flapopt(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Problem>()?;
    m.add_class::<PySimResult>()?;
    m.add_class::<PyOptResult>()?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
