//! Options of a solve: IPOPT option values and the wrapper's own settings (log, progress).

use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;

use crate::problem::BOUND_INFINITY;
use crate::solution::IterationInfo;

/// The value of an IPOPT option.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum OptionValue {
    /// A string option (`cnlp_add_str_option`).
    Str(String),
    /// An integer option (`cnlp_add_int_option`); must fit IPOPT's 32-bit `Index`.
    Int(i64),
    /// A numeric option (`cnlp_add_num_option`).
    Num(f64),
}

impl fmt::Display for OptionValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OptionValue::Str(s) => write!(f, "{s:?}"),
            OptionValue::Int(i) => write!(f, "{i}"),
            OptionValue::Num(x) => write!(f, "{x:e}"),
        }
    }
}

impl From<&str> for OptionValue {
    fn from(s: &str) -> Self {
        OptionValue::Str(s.to_owned())
    }
}
impl From<String> for OptionValue {
    fn from(s: String) -> Self {
        OptionValue::Str(s)
    }
}
impl From<i32> for OptionValue {
    fn from(i: i32) -> Self {
        OptionValue::Int(i.into())
    }
}
impl From<i64> for OptionValue {
    fn from(i: i64) -> Self {
        OptionValue::Int(i)
    }
}
impl From<usize> for OptionValue {
    fn from(i: usize) -> Self {
        OptionValue::Int(i64::try_from(i).unwrap_or(i64::MAX))
    }
}
impl From<f64> for OptionValue {
    fn from(x: f64) -> Self {
        OptionValue::Num(x)
    }
}

/// An observer called once per IPOPT iteration (see [`Options::progress`]).
pub type ProgressCallback = Arc<dyn Fn(&IterationInfo) + Send + Sync>;

/// Solver options. Fields map to the IPOPT options of the same name; anything else goes in
/// [`Options::extra`], which is applied last (so it can override everything, including the
/// wrapper's own settings: `sb`, `option_file_name`, `nlp_*_bound_inf`,
/// `warm_start_init_point`).
///
/// Serializable (the planner hands options to worker processes); the `progress` callback is
/// not carried and comes back as `None`.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Options {
    /// `tol`: desired relative convergence tolerance (default 1e-8).
    pub tol: f64,
    /// `max_iter` (default 3000).
    pub max_iter: usize,
    /// `print_level` of the console (stdout) log, 0..=12 (default 0: quiet; 5 is IPOPT's usual
    /// iteration table).
    pub print_level: i32,
    /// `linear_solver` (default `mumps`, the only one in Debian's IPOPT).
    pub linear_solver: String,
    /// `mu_strategy` (default `adaptive`).
    pub mu_strategy: String,
    /// Write IPOPT's log to this file (opened, truncated, before the solve), with
    /// [`Options::file_print_level`]; independent of the console's `print_level`.
    pub output_file: Option<PathBuf>,
    /// Print level of [`Options::output_file`] (default 5).
    pub file_print_level: i32,
    /// Any other IPOPT options, applied in order after the fields above.
    pub extra: Vec<(String, OptionValue)>,
    /// Called once per iteration (after the `on_iteration` argument of [`solve`](crate::solve), only
    /// observes). Panics in it are caught like in any other callback.
    #[serde(skip)]
    pub progress: Option<ProgressCallback>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            tol: 1e-8,
            max_iter: 3000,
            print_level: 0,
            linear_solver: "mumps".to_owned(),
            mu_strategy: "adaptive".to_owned(),
            output_file: None,
            file_print_level: 5,
            extra: Vec::new(),
            progress: None,
        }
    }
}

impl fmt::Debug for Options {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Options")
            .field("tol", &self.tol)
            .field("max_iter", &self.max_iter)
            .field("print_level", &self.print_level)
            .field("linear_solver", &self.linear_solver)
            .field("mu_strategy", &self.mu_strategy)
            .field("output_file", &self.output_file)
            .field("file_print_level", &self.file_print_level)
            .field("extra", &self.extra)
            .field(
                "progress",
                &self.progress.as_ref().map(|_| "Fn(&IterationInfo)"),
            )
            .finish()
    }
}

impl Options {
    /// Adds an extra IPOPT option (builder style).
    pub fn with(mut self, name: impl Into<String>, value: impl Into<OptionValue>) -> Self {
        self.extra.push((name.into(), value.into()));
        self
    }

    /// Sets the log file (builder style).
    pub fn with_output_file(mut self, path: impl Into<PathBuf>, file_print_level: i32) -> Self {
        self.output_file = Some(path.into());
        self.file_print_level = file_print_level;
        self
    }

    /// Sets the per-iteration observer (builder style).
    pub fn with_progress(mut self, f: impl Fn(&IterationInfo) + Send + Sync + 'static) -> Self {
        self.progress = Some(Arc::new(f));
        self
    }

    /// The last numeric value given to `name` in [`Options::extra`], if any.
    pub(crate) fn extra_num(&self, name: &str) -> Option<f64> {
        self.extra.iter().rev().find_map(|(n, v)| match v {
            OptionValue::Num(x) if n == name => Some(*x),
            OptionValue::Int(i) if n == name => Some(*i as f64),
            _ => None,
        })
    }

    /// The full, ordered option list given to IPOPT.
    pub(crate) fn ipopt_options(&self, warm_start: bool) -> Vec<(String, OptionValue)> {
        let mut list: Vec<(String, OptionValue)> = vec![
            ("nlp_lower_bound_inf".into(), (-BOUND_INFINITY).into()),
            ("nlp_upper_bound_inf".into(), BOUND_INFINITY.into()),
            ("option_file_name".into(), "".into()),
        ];
        if self.print_level <= 0 {
            // Suppresses IPOPT's banner, which is printed even at print_level 0.
            list.push(("sb".into(), "yes".into()));
        }
        if warm_start {
            list.push(("warm_start_init_point".into(), "yes".into()));
        }
        list.extend([
            ("tol".into(), self.tol.into()),
            ("max_iter".into(), self.max_iter.into()),
            ("print_level".into(), self.print_level.into()),
            ("linear_solver".into(), self.linear_solver.as_str().into()),
            ("mu_strategy".into(), self.mu_strategy.as_str().into()),
        ]);
        list.extend(self.extra.iter().cloned());
        list
    }
}
