//! `quadload._native`: the Python package's binding to the Rust library (the same code as
//! the `quadload` command). Thin on purpose: every function here turns Python arguments into
//! the library's own options, releases the GIL while the work runs (so dask's worker threads
//! and the caller's threads fly at the same time), and turns results into plain Python values
//! and bytes; `quadload/__init__.py` makes numpy arrays of them.
//!
//! What must hold (python/tests): every error of the library reaches Python as
//! `quadload.QuadloadError` with the library's message (which names the file, the field and
//! what was expected); no panic crosses into Python (PyO3 turns one into `PanicException`).

use std::path::{Path, PathBuf};

use pyo3::create_exception;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use quadload_experiment::package::library_search_dirs;
use quadload_experiment::planning::ScenarioFile;
use quadload_experiment::references::write_fmus;
use quadload_experiment::sweep::bundle::{self, Crew as CrewCore};
use quadload_experiment::sweep::Campaign as CampaignCore;
use quadload_master::variable::VarType;
use quadload_master::{
    simulate as simulate_fmu, InputTable, Interface, SimulateOptions, SimulationResult, Stepping,
    System, SystemOptions,
};
use quadload_planner::plan::PlanOptions;

create_exception!(
    quadload,
    QuadloadError,
    PyRuntimeError,
    "A quadload error: a bad file, option or value, or an FMU or solver that failed (the message says which)."
);

fn error(e: impl std::fmt::Display) -> PyErr {
    QuadloadError::new_err(e.to_string())
}

/// Plans `scenario` (a TOML file) and writes `reference.csv`, `corridor.csv`, `plan.json`
/// into `out`; returns the path of `reference.csv`. Starts are solved one after the other
/// in this process.
#[pyfunction]
#[pyo3(signature = (scenario, out, *, quiet = true, starts = None))]
fn plan(
    py: Python<'_>,
    scenario: PathBuf,
    out: PathBuf,
    quiet: bool,
    starts: Option<usize>,
) -> PyResult<PathBuf> {
    // As `quadload plan --workers 1` (every start in this process, one after another).
    let options = PlanOptions {
        progress_every: if quiet { 0 } else { 10 },
        report_starts: !quiet,
        starts: starts.unwrap_or(quadload_planner::plan::DEFAULT_STARTS),
        workers: 1,
        ..PlanOptions::default()
    };
    let progress = |line: &str| {
        if !quiet {
            eprintln!("plan {line}");
        }
    };
    py.detach(|| {
        let file = ScenarioFile::read(&scenario)?;
        file.plan_and_write(&out, &options, false, &progress)?
            .accepted(&scenario, false)
    })
    .map_err(error)?;
    Ok(out.join("reference.csv"))
}

/// Writes every FMU of the project into `out` (controllers embedding `references`, one
/// table per vehicle); returns their paths.
#[pyfunction]
#[pyo3(signature = (out, *, lib_dir = None, references = Vec::new()))]
fn build_fmus(
    py: Python<'_>,
    out: PathBuf,
    lib_dir: Option<PathBuf>,
    references: Vec<PathBuf>,
) -> PyResult<Vec<PathBuf>> {
    py.detach(|| write_fmus(&library_search_dirs(lib_dir.as_deref()), &out, &references))
        .map_err(error)
}

fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Integer | VarType::Enumeration => "Integer",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

/// A result as (column names after time, their types, the rows as little-endian f64 bytes,
/// the warnings, the time the FMU discarded at or None).
type Columns = (
    Vec<String>,
    Vec<String>,
    Py<PyBytes>,
    Vec<String>,
    Option<f64>,
);

fn columns(py: Python<'_>, r: SimulationResult) -> Columns {
    let bytes: Vec<u8> = r.data.iter().flat_map(|v| v.to_le_bytes()).collect();
    let discarded = match r.stop_reason {
        quadload_master::StopReason::Discarded {
            last_successful_time,
        } => Some(last_successful_time),
        _ => None,
    };
    (
        r.names,
        r.types.iter().map(|t| type_name(*t).to_string()).collect(),
        PyBytes::new(py, &bytes).unbind(),
        r.warnings,
        discarded,
    )
}

/// An input table as fmpy's structured array gives it: the input names, the times, one
/// column of values per input.
type InputColumns = (Vec<String>, Vec<f64>, Vec<Vec<f64>>);

fn is_system(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp") || e.eq_ignore_ascii_case("ssd"))
}

/// Simulates an FMU as fmpy's `simulate_fmu` does, or an SSP system (`.ssp`, `.ssd`).
#[pyfunction]
#[pyo3(signature = (
    path, *, start_time = None, stop_time = None, step = None, relative_tolerance = None,
    start_values = Vec::new(), input = None, output = None, interface = None,
    gauss_seidel = false,
))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    path: PathBuf,
    start_time: Option<f64>,
    stop_time: Option<f64>,
    step: Option<f64>,
    relative_tolerance: Option<f64>,
    start_values: Vec<(String, String)>,
    input: Option<InputColumns>,
    output: Option<Vec<String>>,
    interface: Option<String>,
    gauss_seidel: bool,
) -> PyResult<Columns> {
    if is_system(&path) {
        let given = [
            (!start_values.is_empty(), "start_values"),
            (input.is_some(), "input"),
            (output.is_some(), "output"),
            (relative_tolerance.is_some(), "relative_tolerance"),
            (interface.is_some(), "interface"),
        ];
        if let Some((_, name)) = given.iter().find(|(g, _)| *g) {
            return Err(error(format!(
                "{}: `{name}` applies to single FMUs, not to systems",
                path.display()
            )));
        }
        let options = SystemOptions {
            start_time,
            stop_time,
            step,
            stepping: if gauss_seidel {
                Stepping::GaussSeidel
            } else {
                Stepping::Jacobi
            },
            debug_logging: false,
            stream_to: None,
        };
        let result = py
            .detach(|| System::open(&path)?.simulate(&options, &mut |_, _| {}))
            .map_err(error)?;
        return Ok(columns(py, result));
    }
    if gauss_seidel {
        return Err(error("`gauss_seidel` applies to systems (.ssp, .ssd) only"));
    }
    let interface = match interface.as_deref() {
        None => None,
        Some("CoSimulation") | Some("cs") => Some(Interface::CoSimulation),
        Some("ModelExchange") | Some("me") => Some(Interface::ModelExchange),
        Some(other) => {
            return Err(error(format!(
                "interface: \"CoSimulation\" or \"ModelExchange\", not \"{other}\""
            )))
        }
    };
    let input = match input {
        None => None,
        Some((names, time, cols)) => {
            Some(InputTable::new("input", names, time, cols).map_err(error)?)
        }
    };
    let options = SimulateOptions {
        start_time,
        stop_time,
        output_interval: step,
        relative_tolerance,
        start_values,
        input,
        output_variables: output,
        debug_logging: false,
        instance_name: None,
        stream_to: None,
        interface,
    };
    let result = py.detach(|| simulate_fmu(&path, &options)).map_err(error)?;
    Ok(columns(py, result))
}

/// A sweep ready to fly (`quadload.sweep` drives it): the file read, the scenario planned
/// (or its reference read), the closed loops packaged into `out`.
#[pyclass(module = "quadload._native", frozen)]
struct Campaign {
    core: CampaignCore,
}

#[pymethods]
impl Campaign {
    #[new]
    #[pyo3(signature = (sweep, out, *, lib_dir = None, quiet = false))]
    fn new(
        py: Python<'_>,
        sweep: PathBuf,
        out: PathBuf,
        lib_dir: Option<PathBuf>,
        quiet: bool,
    ) -> PyResult<Campaign> {
        let core = py
            .detach(|| {
                let progress = |line: &str| {
                    if !quiet {
                        eprintln!("sweep: {line}");
                    }
                };
                CampaignCore::prepare(&sweep, &out, lib_dir.as_deref(), &progress)
            })
            .map_err(error)?;
        Ok(Campaign { core })
    }

    /// How many runs the sweep has.
    #[getter]
    fn runs(&self) -> usize {
        self.core.runs.len()
    }

    /// Flies every run here on `threads` threads; the encoded outcomes.
    #[pyo3(signature = (threads, *, progress = true))]
    fn fly_here(&self, py: Python<'_>, threads: usize, progress: bool) -> PyResult<Py<PyBytes>> {
        if threads == 0 {
            return Err(error("threads: at least 1"));
        }
        let bytes = py
            .detach(|| {
                let report = |line: &str| {
                    if progress {
                        eprintln!("sweep: {line}");
                    }
                };
                let rows = self.core.fly_here(threads, &report)?;
                bundle::encode(&rows)
            })
            .map_err(error)?;
        Ok(PyBytes::new(py, &bytes).unbind())
    }

    /// Everything a worker needs to fly the runs (a zip archive).
    fn bundle(&self, py: Python<'_>) -> PyResult<Py<PyBytes>> {
        let bytes = py.detach(|| self.core.bundle()).map_err(error)?;
        Ok(PyBytes::new(py, &bytes).unbind())
    }

    /// Checks that `records` (encoded outcomes, from `fly_here` or workers' `Crew.fly`)
    /// hold every run once, writes the sweep's outputs, and returns the path of
    /// `results.csv`.
    fn finish(
        &self,
        py: Python<'_>,
        records: Vec<Vec<u8>>,
        flying_seconds: f64,
    ) -> PyResult<PathBuf> {
        let out = py
            .detach(|| {
                let slices: Vec<&[u8]> = records.iter().map(Vec::as_slice).collect();
                let rows = bundle::collect(&self.core.runs, &slices)?;
                self.core.finish(rows, flying_seconds)
            })
            .map_err(error)?;
        Ok(out.results_csv)
    }
}

/// A worker's side of a sweep: a bundle unpacked once, flying runs by index.
#[pyclass(module = "quadload._native", frozen)]
struct Crew {
    core: CrewCore,
}

#[pymethods]
impl Crew {
    #[new]
    fn new(py: Python<'_>, bundle: Vec<u8>) -> PyResult<Crew> {
        let core = py.detach(|| CrewCore::open(&bundle)).map_err(error)?;
        Ok(Crew { core })
    }

    #[getter]
    fn runs(&self) -> usize {
        self.core.runs()
    }

    /// Flies the runs `indices`; their encoded outcomes (a run whose FMU fails is an
    /// outcome with its message).
    fn fly(&self, py: Python<'_>, indices: Vec<usize>) -> PyResult<Py<PyBytes>> {
        let bytes = py
            .detach(|| {
                self.core
                    .fly(&indices)
                    .and_then(|rows| bundle::encode(&rows))
            })
            .map_err(error)?;
        Ok(PyBytes::new(py, &bytes).unbind())
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("QuadloadError", m.py().get_type::<QuadloadError>())?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(build_fmus, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_class::<Campaign>()?;
    m.add_class::<Crew>()?;
    Ok(())
}
