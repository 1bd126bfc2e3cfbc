//! Errors of the master: each names the file, variable, call or time concerned.
//!
//! Depends only on [`crate::result`] (an FMU call that fails mid-run carries the rows
//! recorded so far); every other module may return a [`MasterError`].

use std::path::PathBuf;

use crate::result::SimulationResult;

/// Everything that can go wrong when preparing or running a simulation.
#[derive(Debug, thiserror::Error)]
pub enum MasterError {
    #[error("FMU {0} does not exist")]
    FmuNotFound(PathBuf),

    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    #[error("{path} is not a valid FMU: it is not a readable zip archive ({message})")]
    CorruptArchive { path: PathBuf, message: String },

    #[error("{path} is not a valid FMU: {message}")]
    BadModelDescription { path: PathBuf, message: String },

    #[error("{path} is an FMI {version} FMU; only FMI 2.0 and FMI 3.0 are supported")]
    NotFmi2 { path: PathBuf, version: String },

    #[error(
        "{path} does not support Co-Simulation (no <CoSimulation> element in modelDescription.xml)"
    )]
    NoCoSimulation { path: PathBuf },

    #[error(
        "{path} does not support Model Exchange (no <ModelExchange> element in modelDescription.xml)"
    )]
    NoModelExchange { path: PathBuf },

    #[error("{path}: the binary {library} cannot be used: {message}")]
    Binary {
        path: PathBuf,
        library: PathBuf,
        message: String,
    },

    #[error("{model}: unknown {role} variable \"{name}\"")]
    UnknownVariable {
        model: String,
        role: &'static str,
        name: String,
    },

    #[error("{model}: a start value cannot be set for \"{name}\" ({reason})")]
    NotSettable {
        model: String,
        name: String,
        reason: String,
    },

    #[error("bad value \"{value}\" for {type_name} variable \"{name}\"{detail}")]
    BadValue {
        name: String,
        value: String,
        type_name: &'static str,
        detail: String,
    },

    #[error("bad start value \"{0}\": expected NAME=VALUE")]
    BadStartSyntax(String),

    #[error("input table {path}: {message}")]
    Input { path: String, message: String },

    #[error("bad experiment: {0}")]
    Experiment(String),

    #[error("{component}: {call} failed to instantiate the FMU")]
    Instantiate {
        component: String,
        call: &'static str,
    },

    #[error("{component}: {call} returned {status} at t = {time}{}", logged.as_ref().map(|m| format!(" ({m})")).unwrap_or_default())]
    Fmi {
        component: String,
        call: &'static str,
        status: String,
        time: f64,
        /// The last error or warning the instance logged before the call returned, if any.
        logged: Option<Box<str>>,
        /// The results recorded before the failing call (write them to disk).
        partial: Option<Box<SimulationResult>>,
    },

    #[error("{component}: the master's integrator stopped at t = {time}: {message}")]
    Integrator {
        component: String,
        time: f64,
        message: String,
        /// The results recorded before it stopped.
        partial: Option<Box<SimulationResult>>,
    },

    #[error("{path}: {message}")]
    Ssd { path: PathBuf, message: String },

    #[error("{path}: connection {connection}: {message}")]
    BadConnection {
        path: PathBuf,
        connection: String,
        message: String,
    },

    /// An SSD or SSV document that is not well-formed or does not have the expected shape;
    /// the system names the file around it.
    #[error("{0}")]
    Xml(serde_xml_rs::Error),

    /// An SSV parameter without a Real/Integer/Boolean/String/Enumeration element; the system
    /// names the binding around it.
    #[error("parameter \"{name}\" has no Real/Integer/Boolean/String value")]
    ParameterWithoutValue { name: String },

    /// An SSD connector declared with a type the master cannot exchange (ssc:Binary); the
    /// system names the component and connector around it.
    #[error("connector type {type_name} is not supported")]
    UnsupportedConnectorType { type_name: &'static str },

    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl From<crate::result::StreamError> for MasterError {
    fn from(e: crate::result::StreamError) -> Self {
        MasterError::Write {
            path: e.path,
            source: e.source,
        }
    }
}

impl MasterError {
    /// The results recorded before an FMU call failed, if any.
    pub fn partial_result(&self) -> Option<&SimulationResult> {
        match self {
            MasterError::Fmi { partial, .. } | MasterError::Integrator { partial, .. } => {
                partial.as_deref()
            }
            _ => None,
        }
    }
}
