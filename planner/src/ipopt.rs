//! A small safe wrapper over [`ipopt_sys`] (the `cnlp` C shim of `ipopt-sys` 0.6), linked to the
//! system IPOPT (Debian 12: 3.11.9 with MUMPS).
//!
//! Implement [`Problem`] for a nonlinear program
//!
//! ```text
//! minimize f(x)  subject to  x_L <= x <= x_U,  g_L <= g(x) <= g_U
//! ```
//!
//! and call [`solve`]. Everything is `f64`, sizes are `usize`, sparse matrices are given as
//! fixed `(row, col)` patterns (0-based) plus value arrays in the same order.
//!
//! # Safety and failure model
//!
//! - Every C callback runs the user code inside [`std::panic::catch_unwind`]: a panic never
//!   crosses the C/C++ frames. After the first panic the wrapper stops IPOPT as soon as it can
//!   (every later callback returns `false` without calling user code, the intermediate callback
//!   requests a stop) and [`solve`] returns [`IpoptError::CallbackPanicked`].
//! - Dimensions, sparsity patterns (indices in range, Hessian in the lower triangle), bounds
//!   (no NaN, `lower <= upper`) and the starting point (finite) are checked on the Rust side
//!   before IPOPT is called. Value arrays handed to the callbacks have exactly the length of the
//!   corresponding structure, so a callback can't write past them (an out-of-range index panics
//!   and is reported as above).
//! - Options are passed one by one; the first option IPOPT refuses (unknown name, value of the
//!   wrong type or out of range, string not in the list of valid values) gives
//!   [`IpoptError::InvalidOption`] naming it. IPOPT itself also prints a message and the
//!   option's documentation on stdout (its console journal is only silenced by `print_level`
//!   when the solve starts, after the options are set).
//! - Options IPOPT only refuses when the solve starts (status `Invalid_Option`, e.g.
//!   `linear_solver` = `ma27` without the HSL library) give [`IpoptError::OptionsRefused`].
//! - Every other IPOPT outcome, including failures such as an infeasible problem or the
//!   iteration limit, is `Ok(Solution)` with its [`SolveStatus`]; `Err` is reserved for problems
//!   on the wrapper's side (invalid problem, refused option, panic, output file, re-entrant
//!   call).
//!
//! # Threads
//!
//! IPOPT with MUMPS is not guaranteed to be thread-safe (sequential MUMPS and parts of IPOPT
//! 3.11 keep global state). All calls to [`solve`] in the process are therefore serialized by a
//! global lock: calling it from several threads is safe, the solves simply run one after the
//! other. Calling [`solve`] from inside one of its own callbacks (a nested solve) would deadlock
//! on that lock and is refused with [`IpoptError::Reentrant`]. The lock only covers this module:
//! other code of the process that calls IPOPT or MUMPS directly is not serialized with it.
//!
//! # Log
//!
//! Quiet by default (`print_level` 0, IPOPT's banner suppressed). Raise
//! [`Options::print_level`] for the log on stdout, or set [`Options::output_file`] (with
//! [`Options::file_print_level`], 5 by default) to get the whole log in a file while the console
//! stays quiet. The file is complete when [`solve`] returns. `ipopt.opt` in the current
//! directory is ignored (option `option_file_name` is set to `""`), so results don't depend on
//! the working directory; set `option_file_name` in [`Options::extra`] to read an options file.
//!
//! # Iteration count
//!
//! The C shim does not return IPOPT's statistics; the count in [`Solution::iterations`] is the
//! iteration number of the last call of IPOPT's intermediate callback, which is called once for
//! the starting point (iteration 0), then once per accepted iterate, restoration iterations
//! included (the iterate where the restoration phase hands back to the regular algorithm is
//! reported twice, once in each mode). It equals the "Number of Iterations" of IPOPT's log,
//! except when IPOPT stops *inside* the restoration phase (typically
//! `Infeasible_Problem_Detected`): IPOPT 3.11 then leaves its own counter one behind (it sets it
//! to the restoration count minus one, expecting to increment it on return), while the
//! callback has already reported the final restoration iterate, so `iterations` is the log's
//! count plus one, and `last_iteration.restoration` is `true`.
//!
//! # IPOPT 3.11 pitfalls
//!
//! - Options of newer IPOPT versions don't exist (e.g. `max_wall_time`, 3.14): use
//!   `max_cpu_time`. Only `linear_solver` = `mumps` is available in Debian's build (the HSL
//!   solvers are accepted as values but fail at solve time).
//! - Infinite bounds: the wrapper sets `nlp_lower_bound_inf` = -1e19 and `nlp_upper_bound_inf` =
//!   1e19 and passes `±f64::INFINITY` as those values (if you override them in
//!   [`Options::extra`] the overriding values are used). Finite bounds beyond ±1e19 are also
//!   treated as absent by IPOPT.

use std::cell::Cell;
use std::ffi::{c_void, CString};
use std::fmt;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use ipopt_sys as sys;

/// The value the wrapper gives IPOPT for an infinite bound (`nlp_upper_bound_inf`; its negative
/// is `nlp_lower_bound_inf`), unless overridden in [`Options::extra`].
pub const BOUND_INFINITY: f64 = 1e19;

/// A nonlinear program for [`solve`].
///
/// All methods take `&self`; use interior mutability for caches. `new_x` hints of IPOPT are not
/// forwarded: the same `x` may be passed to several methods in a row.
pub trait Problem {
    /// Number of variables `n` (at least 1).
    fn num_variables(&self) -> usize;
    /// Number of constraints `m` (may be 0).
    fn num_constraints(&self) -> usize;
    /// Fills the bounds. The slices are prefilled with `-inf` (lower) and `+inf` (upper), i.e.
    /// no bound; `±f64::INFINITY` means no bound. Equal lower and upper bounds make a fixed
    /// variable or an equality constraint.
    fn bounds(
        &self,
        x_lower: &mut [f64],
        x_upper: &mut [f64],
        g_lower: &mut [f64],
        g_upper: &mut [f64],
    );
    /// Fills the starting point (prefilled with zeros).
    fn initial_point(&self, x: &mut [f64]);
    /// Optional warm start of the duals: fill the bound multipliers and the constraint
    /// multipliers (prefilled with zeros) and return `true`. When it returns `true`, the option
    /// `warm_start_init_point` is set to `yes` (it can still be overridden in
    /// [`Options::extra`]); consider lowering `warm_start_bound_push` and friends too. If
    /// `warm_start_init_point` = `yes` is set in [`Options::extra`] while this returns `false`,
    /// IPOPT gets zeros (pushed away from 0 by `warm_start_mult_bound_push`).
    fn initial_multipliers(
        &self,
        _z_lower: &mut [f64],
        _z_upper: &mut [f64],
        _lambda: &mut [f64],
    ) -> bool {
        false
    }
    /// Objective `f(x)`.
    fn objective(&self, x: &[f64]) -> f64;
    /// Gradient of `f` (dense, length `n`).
    fn gradient(&self, x: &[f64], grad: &mut [f64]);
    /// Constraint values `g(x)` (length `m`).
    fn constraints(&self, x: &[f64], g: &mut [f64]);
    /// Sparsity pattern of the constraint Jacobian, `(row, col)` with `row < m`, `col < n`.
    /// Called once per solve; duplicate entries are summed by IPOPT.
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;
    /// Jacobian values, in the order of [`Problem::jacobian_structure`].
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]);
    /// Sparsity pattern of the Hessian of the Lagrangian, lower triangle only (`row >= col`).
    /// Called once per solve; duplicate entries are summed by IPOPT.
    fn hessian_structure(&self) -> Vec<(usize, usize)>;
    /// Values of `obj_factor * ∇²f(x) + Σ_i lambda_i ∇²g_i(x)`, in the order of
    /// [`Problem::hessian_structure`]. Not called with `hessian_approximation` =
    /// `limited-memory`.
    fn hessian_values(&self, x: &[f64], obj_factor: f64, lambda: &[f64], values: &mut [f64]);
}

/// The value of an IPOPT option.
#[derive(Clone, Debug, PartialEq)]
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
#[derive(Clone)]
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
    /// Called once per iteration (after the `on_iteration` argument of [`solve`], only
    /// observes). Panics in it are caught like in any other callback.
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
    fn extra_num(&self, name: &str) -> Option<f64> {
        self.extra.iter().rev().find_map(|(n, v)| match v {
            OptionValue::Num(x) if n == name => Some(*x),
            OptionValue::Int(i) if n == name => Some(*i as f64),
            _ => None,
        })
    }

    /// The full, ordered option list given to IPOPT.
    fn ipopt_options(&self, warm_start: bool) -> Vec<(String, OptionValue)> {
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

/// What IPOPT reports once per iteration (intermediate callback).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationInfo {
    /// Iteration number, 0 for the starting point.
    pub iteration: usize,
    /// Whether IPOPT is in its feasibility restoration phase.
    pub restoration: bool,
    /// Objective value (of the original problem, unscaled).
    pub objective: f64,
    /// Primal infeasibility (max constraint violation, scaled problem).
    pub inf_pr: f64,
    /// Dual infeasibility.
    pub inf_du: f64,
    /// Barrier parameter.
    pub mu: f64,
    /// Infinity norm of the primal step.
    pub d_norm: f64,
    /// Hessian regularization (`lg(rg)` column of the log is its log10).
    pub regularization_size: f64,
    /// Dual step size.
    pub alpha_du: f64,
    /// Primal step size.
    pub alpha_pr: f64,
    /// Number of backtracking line search trials.
    pub ls_trials: usize,
}

/// IPOPT's `ApplicationReturnStatus`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SolveStatus {
    SolveSucceeded,
    SolvedToAcceptableLevel,
    InfeasibleProblemDetected,
    SearchDirectionBecomesTooSmall,
    DivergingIterates,
    UserRequestedStop,
    FeasiblePointFound,
    MaximumIterationsExceeded,
    RestorationFailed,
    ErrorInStepComputation,
    MaximumCpuTimeExceeded,
    NotEnoughDegreesOfFreedom,
    InvalidProblemDefinition,
    InvalidOption,
    InvalidNumberDetected,
    UnrecoverableException,
    NonIpoptExceptionThrown,
    InsufficientMemory,
    InternalError,
}

impl SolveStatus {
    fn from_raw(code: sys::CNLP_ApplicationReturnStatus) -> Self {
        use SolveStatus::*;
        match code {
            sys::CNLP_ApplicationReturnStatus_CNLP_SOLVE_SUCCEEDED => SolveSucceeded,
            sys::CNLP_ApplicationReturnStatus_CNLP_SOLVED_TO_ACCEPTABLE_LEVEL => {
                SolvedToAcceptableLevel
            }
            sys::CNLP_ApplicationReturnStatus_CNLP_INFEASIBLE_PROBLEM_DETECTED => {
                InfeasibleProblemDetected
            }
            sys::CNLP_ApplicationReturnStatus_CNLP_SEARCH_DIRECTION_BECOMES_TOO_SMALL => {
                SearchDirectionBecomesTooSmall
            }
            sys::CNLP_ApplicationReturnStatus_CNLP_DIVERGING_ITERATES => DivergingIterates,
            sys::CNLP_ApplicationReturnStatus_CNLP_USER_REQUESTED_STOP => UserRequestedStop,
            sys::CNLP_ApplicationReturnStatus_CNLP_FEASIBLE_POINT_FOUND => FeasiblePointFound,
            sys::CNLP_ApplicationReturnStatus_CNLP_MAXIMUM_ITERATIONS_EXCEEDED => {
                MaximumIterationsExceeded
            }
            sys::CNLP_ApplicationReturnStatus_CNLP_RESTORATION_FAILED => RestorationFailed,
            sys::CNLP_ApplicationReturnStatus_CNLP_ERROR_IN_STEP_COMPUTATION => {
                ErrorInStepComputation
            }
            sys::CNLP_ApplicationReturnStatus_CNLP_MAXIMUM_CPUTIME_EXCEEDED => {
                MaximumCpuTimeExceeded
            }
            sys::CNLP_ApplicationReturnStatus_CNLP_NOT_ENOUGH_DEGREES_OF_FREEDOM => {
                NotEnoughDegreesOfFreedom
            }
            sys::CNLP_ApplicationReturnStatus_CNLP_INVALID_PROBLEM_DEFINITION => {
                InvalidProblemDefinition
            }
            sys::CNLP_ApplicationReturnStatus_CNLP_INVALID_OPTION => InvalidOption,
            sys::CNLP_ApplicationReturnStatus_CNLP_INVALID_NUMBER_DETECTED => InvalidNumberDetected,
            sys::CNLP_ApplicationReturnStatus_CNLP_UNRECOVERABLE_EXCEPTION => {
                UnrecoverableException
            }
            sys::CNLP_ApplicationReturnStatus_CNLP_NONIPOPT_EXCEPTION_THROWN => {
                NonIpoptExceptionThrown
            }
            sys::CNLP_ApplicationReturnStatus_CNLP_INSUFFICIENT_MEMORY => InsufficientMemory,
            // The shim maps unknown codes to INTERNAL_ERROR too.
            _ => InternalError,
        }
    }

    /// IPOPT's numeric code (`Solve_Succeeded` = 0, `Maximum_Iterations_Exceeded` = -1, ...).
    pub fn code(self) -> i32 {
        use SolveStatus::*;
        match self {
            SolveSucceeded => 0,
            SolvedToAcceptableLevel => 1,
            InfeasibleProblemDetected => 2,
            SearchDirectionBecomesTooSmall => 3,
            DivergingIterates => 4,
            UserRequestedStop => 5,
            FeasiblePointFound => 6,
            MaximumIterationsExceeded => -1,
            RestorationFailed => -2,
            ErrorInStepComputation => -3,
            MaximumCpuTimeExceeded => -4,
            NotEnoughDegreesOfFreedom => -10,
            InvalidProblemDefinition => -11,
            InvalidOption => -12,
            InvalidNumberDetected => -13,
            UnrecoverableException => -100,
            NonIpoptExceptionThrown => -101,
            InsufficientMemory => -102,
            InternalError => -199,
        }
    }

    /// IPOPT's name of the status (`Solve_Succeeded`, ...).
    pub fn name(self) -> &'static str {
        use SolveStatus::*;
        match self {
            SolveSucceeded => "Solve_Succeeded",
            SolvedToAcceptableLevel => "Solved_To_Acceptable_Level",
            InfeasibleProblemDetected => "Infeasible_Problem_Detected",
            SearchDirectionBecomesTooSmall => "Search_Direction_Becomes_Too_Small",
            DivergingIterates => "Diverging_Iterates",
            UserRequestedStop => "User_Requested_Stop",
            FeasiblePointFound => "Feasible_Point_Found",
            MaximumIterationsExceeded => "Maximum_Iterations_Exceeded",
            RestorationFailed => "Restoration_Failed",
            ErrorInStepComputation => "Error_In_Step_Computation",
            MaximumCpuTimeExceeded => "Maximum_CpuTime_Exceeded",
            NotEnoughDegreesOfFreedom => "Not_Enough_Degrees_Of_Freedom",
            InvalidProblemDefinition => "Invalid_Problem_Definition",
            InvalidOption => "Invalid_Option",
            InvalidNumberDetected => "Invalid_Number_Detected",
            UnrecoverableException => "Unrecoverable_Exception",
            NonIpoptExceptionThrown => "NonIpopt_Exception_Thrown",
            InsufficientMemory => "Insufficient_Memory",
            InternalError => "Internal_Error",
        }
    }

    /// A short explanation, after IPOPT's `EXIT:` messages.
    pub fn description(self) -> &'static str {
        use SolveStatus::*;
        match self {
            SolveSucceeded => "optimal solution found",
            SolvedToAcceptableLevel => "solved to acceptable level",
            InfeasibleProblemDetected => {
                "converged to a point of local infeasibility (problem may be infeasible)"
            }
            SearchDirectionBecomesTooSmall => "search direction becomes too small",
            DivergingIterates => "iterates diverging (problem may be unbounded)",
            UserRequestedStop => "stopped at the current point as requested by the user",
            FeasiblePointFound => "feasible point found",
            MaximumIterationsExceeded => "maximum number of iterations exceeded",
            RestorationFailed => "restoration phase failed (problem may be infeasible)",
            ErrorInStepComputation => "error in step computation (regularization too large?)",
            MaximumCpuTimeExceeded => "maximum CPU time exceeded",
            NotEnoughDegreesOfFreedom => "problem has too few degrees of freedom",
            InvalidProblemDefinition => "problem definition is invalid",
            InvalidOption => "invalid option",
            InvalidNumberDetected => "invalid number (NaN or Inf) in an NLP function or derivative",
            UnrecoverableException => "unrecoverable exception",
            NonIpoptExceptionThrown => "unknown (non-IPOPT) exception",
            InsufficientMemory => "not enough memory",
            InternalError => "internal error",
        }
    }

    /// `SolveSucceeded` or `SolvedToAcceptableLevel`.
    pub fn is_success(self) -> bool {
        matches!(
            self,
            SolveStatus::SolveSucceeded | SolveStatus::SolvedToAcceptableLevel
        )
    }

    /// Statuses after which IPOPT did not produce an iterate (the [`Solution`] then holds the
    /// starting point and a NaN objective).
    fn has_no_iterate(self) -> bool {
        use SolveStatus::*;
        matches!(
            self,
            InvalidProblemDefinition
                | InvalidOption
                | UnrecoverableException
                | NonIpoptExceptionThrown
                | InsufficientMemory
                | InternalError
        )
    }
}

impl fmt::Display for SolveStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.name(), self.description())
    }
}

/// The result of [`solve`].
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// IPOPT's return status; check it (see [`SolveStatus::is_success`]).
    pub status: SolveStatus,
    /// Final primal point.
    pub x: Vec<f64>,
    /// Objective at `x` (NaN if IPOPT stopped before producing an iterate).
    pub objective: f64,
    /// Number of IPOPT iterations: the last iteration number given to the intermediate
    /// callback (IPOPT's log says one less if it stopped inside the restoration phase, see the
    /// module documentation).
    pub iterations: usize,
    /// Constraint multipliers `lambda` (IPOPT's sign convention: the Lagrangian is
    /// `f + lambda^T g - z_L^T (x - x_L) + z_U^T (x - x_U)`).
    pub constraint_multipliers: Vec<f64>,
    /// Multipliers of the lower variable bounds (>= 0; 0 where there is no bound).
    pub z_lower: Vec<f64>,
    /// Multipliers of the upper variable bounds (>= 0; 0 where there is no bound).
    pub z_upper: Vec<f64>,
    /// Constraint values `g(x)`.
    pub g: Vec<f64>,
    /// Wall-clock time of the IPOPT call, in seconds.
    pub solve_seconds: f64,
    /// The information of the last intermediate callback (final infeasibilities, mu, ...), if
    /// any iteration was reported.
    pub last_iteration: Option<IterationInfo>,
}

/// Errors on the wrapper's side (IPOPT's own outcomes are [`SolveStatus`]es).
#[derive(Debug, thiserror::Error)]
pub enum IpoptError {
    /// IPOPT refused an option (unknown name, wrong type, value out of range or not allowed).
    #[error("IPOPT rejected option `{name}` = {value}")]
    InvalidOption { name: String, value: String },
    /// The problem is inconsistent (dimensions, sparsity pattern, bounds, starting point).
    #[error("invalid problem: {0}")]
    InvalidProblem(String),
    /// A callback (a [`Problem`] method, `on_iteration` or [`Options::progress`]) panicked.
    #[error("callback `{callback}` panicked: {message}")]
    CallbackPanicked {
        callback: &'static str,
        message: String,
    },
    /// IPOPT accepted each option but refused them when the solve started (status
    /// `Invalid_Option`), typically a `linear_solver` that this IPOPT build can't load (only
    /// `mumps` exists in Debian's); IPOPT's log (`print_level`, `output_file`) says why.
    #[error(
        "IPOPT refused the options when the solve started (Invalid_Option; linear_solver = \
         {linear_solver:?}); see IPOPT's log for the cause"
    )]
    OptionsRefused { linear_solver: String },
    /// IPOPT could not open [`Options::output_file`].
    #[error("IPOPT could not open the output file {}", path.display())]
    OutputFile { path: PathBuf },
    /// The C shim could not create the IPOPT problem.
    #[error("could not create the IPOPT problem (cnlp status {0})")]
    CreateFailed(u32),
    /// [`solve`] was called from inside one of its own callbacks.
    #[error("ipopt::solve called from inside an IPOPT callback (IPOPT is not re-entrant)")]
    Reentrant,
}

/// Serializes every solve of the process (see the module documentation).
static SOLVE_LOCK: Mutex<()> = Mutex::new(());

thread_local! {
    static IN_SOLVE: Cell<bool> = const { Cell::new(false) };
}

/// Resets [`IN_SOLVE`] when a solve ends, however it ends.
struct InSolveGuard;

impl Drop for InSolveGuard {
    fn drop(&mut self) {
        IN_SOLVE.with(|f| f.set(false));
    }
}

/// Owns a `CNLP_ProblemPtr`.
struct ProblemHandle(sys::CNLP_ProblemPtr);

impl Drop for ProblemHandle {
    fn drop(&mut self) {
        // SAFETY: created by cnlp_create_problem, freed exactly once.
        unsafe { sys::cnlp_free_problem(self.0) }
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".to_owned()
    }
}

/// Runs user code outside IPOPT, turning a panic into an error.
fn call_user<T>(callback: &'static str, f: impl FnOnce() -> T) -> Result<T, IpoptError> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|p| IpoptError::CallbackPanicked {
        callback,
        message: panic_message(&*p),
    })
}

fn to_index(value: usize, what: &str) -> Result<sys::CNLP_Index, IpoptError> {
    sys::CNLP_Index::try_from(value).map_err(|_| {
        IpoptError::InvalidProblem(format!(
            "{what} = {value} exceeds IPOPT's 32-bit index range"
        ))
    })
}

/// Validates a sparsity pattern and converts it to IPOPT's 0-based `i32` triplet indices.
fn convert_structure(
    structure: &[(usize, usize)],
    rows: usize,
    cols: usize,
    name: &str,
    lower_triangle: bool,
) -> Result<(Vec<sys::CNLP_Index>, Vec<sys::CNLP_Index>), IpoptError> {
    to_index(structure.len(), &format!("{name} nonzero count"))?;
    let mut irow = Vec::with_capacity(structure.len());
    let mut jcol = Vec::with_capacity(structure.len());
    for (k, &(r, c)) in structure.iter().enumerate() {
        if r >= rows || c >= cols {
            return Err(IpoptError::InvalidProblem(format!(
                "{name} entry {k} is ({r}, {c}), outside the {rows}x{cols} matrix"
            )));
        }
        if lower_triangle && r < c {
            return Err(IpoptError::InvalidProblem(format!(
                "{name} entry {k} is ({r}, {c}), above the diagonal (give the lower triangle, \
                 row >= col)"
            )));
        }
        // In range of i32 because rows, cols passed to_index.
        irow.push(r as sys::CNLP_Index);
        jcol.push(c as sys::CNLP_Index);
    }
    Ok((irow, jcol))
}

fn check_bounds(lower: &[f64], upper: &[f64], what: &str) -> Result<(), IpoptError> {
    for (i, (&l, &u)) in lower.iter().zip(upper).enumerate() {
        if l.is_nan() || u.is_nan() {
            return Err(IpoptError::InvalidProblem(format!(
                "{what} bound {i} is NaN ([{l}, {u}])"
            )));
        }
        if l == f64::INFINITY || u == f64::NEG_INFINITY || l > u {
            return Err(IpoptError::InvalidProblem(format!(
                "{what} bounds {i} are inconsistent: [{l}, {u}]"
            )));
        }
    }
    Ok(())
}

fn check_finite(values: &[f64], what: &str) -> Result<(), IpoptError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(IpoptError::InvalidProblem(format!(
            "{what}[{i}] = {} is not finite",
            values[i]
        ))),
        None => Ok(()),
    }
}

/// Replaces infinite bounds by IPOPT's "no bound" values.
fn convert_infinities(values: &mut [f64], lower_inf: f64, upper_inf: f64) {
    for v in values {
        if *v == f64::NEG_INFINITY {
            *v = lower_inf;
        } else if *v == f64::INFINITY {
            *v = upper_inf;
        }
    }
}

/// Everything the C callbacks need, computed before IPOPT is called.
struct Context<'p, 'f, P: Problem + ?Sized> {
    problem: &'p P,
    n: usize,
    m: usize,
    x_lower: Vec<f64>,
    x_upper: Vec<f64>,
    g_lower: Vec<f64>,
    g_upper: Vec<f64>,
    x0: Vec<f64>,
    /// Whether [`Problem::initial_multipliers`] gave multipliers.
    warm_start: bool,
    z_lower0: Vec<f64>,
    z_upper0: Vec<f64>,
    lambda0: Vec<f64>,
    jac_rows: Vec<sys::CNLP_Index>,
    jac_cols: Vec<sys::CNLP_Index>,
    hess_rows: Vec<sys::CNLP_Index>,
    hess_cols: Vec<sys::CNLP_Index>,
    on_iteration: Option<&'f mut dyn FnMut(&IterationInfo) -> bool>,
    progress: Option<ProgressCallback>,
    last_iteration: Option<IterationInfo>,
    /// The first panic caught in a callback.
    failure: Option<IpoptError>,
}

impl<P: Problem + ?Sized> Context<'_, '_, P> {
    /// Runs `f` (which calls user code) unless a callback already failed; a panic is recorded
    /// and makes the callback return false.
    fn guard(
        &mut self,
        callback: &'static str,
        f: impl FnOnce(&mut Self) -> bool,
    ) -> sys::CNLP_Bool {
        if self.failure.is_some() {
            return 0;
        }
        match catch_unwind(AssertUnwindSafe(|| f(&mut *self))) {
            Ok(ok) => sys::CNLP_Bool::from(ok),
            Err(payload) => {
                self.failure = Some(IpoptError::CallbackPanicked {
                    callback,
                    message: panic_message(&*payload),
                });
                0
            }
        }
    }
}

/// # Safety
/// `user_data` must be the `Context<P>` pointer passed to `cnlp_init_solution`/`cnlp_solve`,
/// with no other live reference to it (IPOPT calls the callbacks one at a time).
unsafe fn context<'c, 'p, 'f, P: Problem + ?Sized>(
    user_data: sys::CNLP_UserDataPtr,
) -> &'c mut Context<'p, 'f, P> {
    &mut *(user_data as *mut Context<'p, 'f, P>)
}

/// A slice from a C array; `None` for a null pointer with a nonzero length.
///
/// # Safety
/// A non-null `ptr` must point to `len` valid `f64`s for the returned lifetime.
unsafe fn slice<'s>(ptr: *const f64, len: usize) -> Option<&'s [f64]> {
    if len == 0 {
        Some(&[])
    } else if ptr.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(ptr, len))
    }
}

/// Mutable counterpart of [`slice`].
///
/// # Safety
/// A non-null `ptr` must point to `len` valid, unaliased `f64`s for the returned lifetime.
unsafe fn slice_mut<'s>(ptr: *mut f64, len: usize) -> Option<&'s mut [f64]> {
    if len == 0 {
        Some(&mut [])
    } else if ptr.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(ptr, len))
    }
}

fn dims_match(n: sys::CNLP_Index, expected: usize) -> bool {
    usize::try_from(n).is_ok_and(|n| n == expected)
}

unsafe extern "C" fn cb_sizes<P: Problem + ?Sized>(
    n: *mut sys::CNLP_Index,
    m: *mut sys::CNLP_Index,
    nnz_jac_g: *mut sys::CNLP_Index,
    nnz_h_lag: *mut sys::CNLP_Index,
    user_data: sys::CNLP_UserDataPtr,
) -> sys::CNLP_Bool {
    let ctx = context::<P>(user_data);
    ctx.guard("sizes", |ctx| {
        if n.is_null() || m.is_null() || nnz_jac_g.is_null() || nnz_h_lag.is_null() {
            return false;
        }
        // All four were range-checked in `prepare`.
        *n = ctx.n as sys::CNLP_Index;
        *m = ctx.m as sys::CNLP_Index;
        *nnz_jac_g = ctx.jac_rows.len() as sys::CNLP_Index;
        *nnz_h_lag = ctx.hess_rows.len() as sys::CNLP_Index;
        true
    })
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn cb_init<P: Problem + ?Sized>(
    n: sys::CNLP_Index,
    init_x: sys::CNLP_Bool,
    x: *mut sys::CNLP_Number,
    init_z: sys::CNLP_Bool,
    z_l: *mut sys::CNLP_Number,
    z_u: *mut sys::CNLP_Number,
    m: sys::CNLP_Index,
    init_lambda: sys::CNLP_Bool,
    lambda: *mut sys::CNLP_Number,
    user_data: sys::CNLP_UserDataPtr,
) -> sys::CNLP_Bool {
    let ctx = context::<P>(user_data);
    ctx.guard("initial_point", |ctx| {
        if !dims_match(n, ctx.n) || !dims_match(m, ctx.m) {
            return false;
        }
        if init_x != 0 {
            let Some(x) = slice_mut(x, ctx.n) else {
                return false;
            };
            x.copy_from_slice(&ctx.x0);
        }
        if init_z != 0 {
            let (Some(z_l), Some(z_u)) = (slice_mut(z_l, ctx.n), slice_mut(z_u, ctx.n)) else {
                return false;
            };
            z_l.copy_from_slice(&ctx.z_lower0);
            z_u.copy_from_slice(&ctx.z_upper0);
        }
        if init_lambda != 0 {
            let Some(lambda) = slice_mut(lambda, ctx.m) else {
                return false;
            };
            lambda.copy_from_slice(&ctx.lambda0);
        }
        true
    })
}

unsafe extern "C" fn cb_bounds<P: Problem + ?Sized>(
    n: sys::CNLP_Index,
    x_l: *mut sys::CNLP_Number,
    x_u: *mut sys::CNLP_Number,
    m: sys::CNLP_Index,
    g_l: *mut sys::CNLP_Number,
    g_u: *mut sys::CNLP_Number,
    user_data: sys::CNLP_UserDataPtr,
) -> sys::CNLP_Bool {
    let ctx = context::<P>(user_data);
    ctx.guard("bounds", |ctx| {
        if !dims_match(n, ctx.n) || !dims_match(m, ctx.m) {
            return false;
        }
        let (Some(x_l), Some(x_u), Some(g_l), Some(g_u)) = (
            slice_mut(x_l, ctx.n),
            slice_mut(x_u, ctx.n),
            slice_mut(g_l, ctx.m),
            slice_mut(g_u, ctx.m),
        ) else {
            return false;
        };
        x_l.copy_from_slice(&ctx.x_lower);
        x_u.copy_from_slice(&ctx.x_upper);
        g_l.copy_from_slice(&ctx.g_lower);
        g_u.copy_from_slice(&ctx.g_upper);
        true
    })
}

unsafe extern "C" fn cb_eval_f<P: Problem + ?Sized>(
    n: sys::CNLP_Index,
    x: *const sys::CNLP_Number,
    _new_x: sys::CNLP_Bool,
    obj_value: *mut sys::CNLP_Number,
    user_data: sys::CNLP_UserDataPtr,
) -> sys::CNLP_Bool {
    let ctx = context::<P>(user_data);
    ctx.guard("objective", |ctx| {
        if !dims_match(n, ctx.n) || obj_value.is_null() {
            return false;
        }
        let Some(x) = slice(x, ctx.n) else {
            return false;
        };
        *obj_value = ctx.problem.objective(x);
        true
    })
}

unsafe extern "C" fn cb_eval_grad_f<P: Problem + ?Sized>(
    n: sys::CNLP_Index,
    x: *const sys::CNLP_Number,
    _new_x: sys::CNLP_Bool,
    grad_f: *mut sys::CNLP_Number,
    user_data: sys::CNLP_UserDataPtr,
) -> sys::CNLP_Bool {
    let ctx = context::<P>(user_data);
    ctx.guard("gradient", |ctx| {
        if !dims_match(n, ctx.n) {
            return false;
        }
        let (Some(x), Some(grad)) = (slice(x, ctx.n), slice_mut(grad_f, ctx.n)) else {
            return false;
        };
        ctx.problem.gradient(x, grad);
        true
    })
}

unsafe extern "C" fn cb_eval_g<P: Problem + ?Sized>(
    n: sys::CNLP_Index,
    x: *const sys::CNLP_Number,
    _new_x: sys::CNLP_Bool,
    m: sys::CNLP_Index,
    g: *mut sys::CNLP_Number,
    user_data: sys::CNLP_UserDataPtr,
) -> sys::CNLP_Bool {
    let ctx = context::<P>(user_data);
    ctx.guard("constraints", |ctx| {
        if !dims_match(n, ctx.n) || !dims_match(m, ctx.m) {
            return false;
        }
        let (Some(x), Some(g)) = (slice(x, ctx.n), slice_mut(g, ctx.m)) else {
            return false;
        };
        ctx.problem.constraints(x, g);
        true
    })
}

/// Writes a cached structure into IPOPT's index arrays.
///
/// # Safety
/// Non-null pointers must point to `rows.len()` writable indices.
unsafe fn write_structure(
    i_row: *mut sys::CNLP_Index,
    j_col: *mut sys::CNLP_Index,
    rows: &[sys::CNLP_Index],
    cols: &[sys::CNLP_Index],
) -> bool {
    if rows.is_empty() {
        return true;
    }
    if i_row.is_null() || j_col.is_null() {
        return false;
    }
    std::slice::from_raw_parts_mut(i_row, rows.len()).copy_from_slice(rows);
    std::slice::from_raw_parts_mut(j_col, cols.len()).copy_from_slice(cols);
    true
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn cb_eval_jac_g<P: Problem + ?Sized>(
    n: sys::CNLP_Index,
    x: *const sys::CNLP_Number,
    _new_x: sys::CNLP_Bool,
    m: sys::CNLP_Index,
    nele_jac: sys::CNLP_Index,
    i_row: *mut sys::CNLP_Index,
    j_col: *mut sys::CNLP_Index,
    values: *mut sys::CNLP_Number,
    user_data: sys::CNLP_UserDataPtr,
) -> sys::CNLP_Bool {
    let ctx = context::<P>(user_data);
    ctx.guard("jacobian_values", |ctx| {
        let nnz = ctx.jac_rows.len();
        if !dims_match(n, ctx.n) || !dims_match(m, ctx.m) || !dims_match(nele_jac, nnz) {
            return false;
        }
        if values.is_null() {
            return write_structure(i_row, j_col, &ctx.jac_rows, &ctx.jac_cols);
        }
        let (Some(x), Some(values)) = (slice(x, ctx.n), slice_mut(values, nnz)) else {
            return false;
        };
        ctx.problem.jacobian_values(x, values);
        true
    })
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn cb_eval_h<P: Problem + ?Sized>(
    n: sys::CNLP_Index,
    x: *const sys::CNLP_Number,
    _new_x: sys::CNLP_Bool,
    obj_factor: sys::CNLP_Number,
    m: sys::CNLP_Index,
    lambda: *const sys::CNLP_Number,
    _new_lambda: sys::CNLP_Bool,
    nele_hess: sys::CNLP_Index,
    i_row: *mut sys::CNLP_Index,
    j_col: *mut sys::CNLP_Index,
    values: *mut sys::CNLP_Number,
    user_data: sys::CNLP_UserDataPtr,
) -> sys::CNLP_Bool {
    let ctx = context::<P>(user_data);
    ctx.guard("hessian_values", |ctx| {
        let nnz = ctx.hess_rows.len();
        if !dims_match(n, ctx.n) || !dims_match(m, ctx.m) || !dims_match(nele_hess, nnz) {
            return false;
        }
        if values.is_null() {
            return write_structure(i_row, j_col, &ctx.hess_rows, &ctx.hess_cols);
        }
        let (Some(x), Some(lambda), Some(values)) = (
            slice(x, ctx.n),
            slice(lambda, ctx.m),
            slice_mut(values, nnz),
        ) else {
            return false;
        };
        ctx.problem.hessian_values(x, obj_factor, lambda, values);
        true
    })
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn cb_intermediate<P: Problem + ?Sized>(
    alg_mod: sys::CNLP_AlgorithmMode,
    iter_count: sys::CNLP_Index,
    obj_value: sys::CNLP_Number,
    inf_pr: sys::CNLP_Number,
    inf_du: sys::CNLP_Number,
    mu: sys::CNLP_Number,
    d_norm: sys::CNLP_Number,
    regularization_size: sys::CNLP_Number,
    alpha_du: sys::CNLP_Number,
    alpha_pr: sys::CNLP_Number,
    ls_trials: sys::CNLP_Index,
    user_data: sys::CNLP_UserDataPtr,
) -> sys::CNLP_Bool {
    let ctx = context::<P>(user_data);
    let info = IterationInfo {
        iteration: usize::try_from(iter_count).unwrap_or(0),
        restoration: alg_mod == sys::CNLP_AlgorithmMode_CNLP_RESTORATION_PHASE_MODE,
        objective: obj_value,
        inf_pr,
        inf_du,
        mu,
        d_norm,
        regularization_size,
        alpha_du,
        alpha_pr,
        ls_trials: usize::try_from(ls_trials).unwrap_or(0),
    };
    // Recorded even after a failure, so the iteration count stays right.
    ctx.last_iteration = Some(info);
    let mut keep_going = true;
    if let Some(on_iteration) = ctx.on_iteration.take() {
        keep_going = ctx.guard("on_iteration", |_| on_iteration(&info)) != 0;
        ctx.on_iteration = Some(on_iteration);
    }
    if let Some(progress) = ctx.progress.clone() {
        keep_going &= ctx.guard("progress", |_| {
            progress(&info);
            true
        }) != 0;
    }
    // A panic in any earlier callback also stops the solve here.
    sys::CNLP_Bool::from(keep_going && ctx.failure.is_none())
}

/// Reads a C array of `len` values into a `Vec`.
///
/// # Safety
/// A non-null `ptr` must point to `len` valid `f64`s.
unsafe fn read_vec(ptr: *const f64, len: usize) -> Vec<f64> {
    match slice(ptr, len) {
        Some(s) => s.to_vec(),
        None => vec![f64::NAN; len],
    }
}

/// Queries the problem (all user code but the evaluations) and validates it.
fn prepare<'p, 'f, P: Problem + ?Sized>(
    problem: &'p P,
    options: &Options,
    on_iteration: Option<&'f mut dyn FnMut(&IterationInfo) -> bool>,
) -> Result<Context<'p, 'f, P>, IpoptError> {
    let n = call_user("num_variables", || problem.num_variables())?;
    let m = call_user("num_constraints", || problem.num_constraints())?;
    if n == 0 {
        return Err(IpoptError::InvalidProblem("no variables (n = 0)".into()));
    }
    to_index(n, "number of variables")?;
    to_index(m, "number of constraints")?;

    let mut x_lower = vec![f64::NEG_INFINITY; n];
    let mut x_upper = vec![f64::INFINITY; n];
    let mut g_lower = vec![f64::NEG_INFINITY; m];
    let mut g_upper = vec![f64::INFINITY; m];
    call_user("bounds", || {
        problem.bounds(&mut x_lower, &mut x_upper, &mut g_lower, &mut g_upper)
    })?;
    check_bounds(&x_lower, &x_upper, "variable")?;
    check_bounds(&g_lower, &g_upper, "constraint")?;
    let lower_inf = options
        .extra_num("nlp_lower_bound_inf")
        .unwrap_or(-BOUND_INFINITY);
    let upper_inf = options
        .extra_num("nlp_upper_bound_inf")
        .unwrap_or(BOUND_INFINITY);
    for v in [&mut x_lower, &mut x_upper, &mut g_lower, &mut g_upper] {
        convert_infinities(v, lower_inf, upper_inf);
    }

    let mut x0 = vec![0.0; n];
    call_user("initial_point", || problem.initial_point(&mut x0))?;
    check_finite(&x0, "initial point")?;

    let mut z_lower0 = vec![0.0; n];
    let mut z_upper0 = vec![0.0; n];
    let mut lambda0 = vec![0.0; m];
    let warm = call_user("initial_multipliers", || {
        problem.initial_multipliers(&mut z_lower0, &mut z_upper0, &mut lambda0)
    })?;
    if warm {
        check_finite(&z_lower0, "initial z_lower")?;
        check_finite(&z_upper0, "initial z_upper")?;
        check_finite(&lambda0, "initial lambda")?;
    }

    let jac = call_user("jacobian_structure", || problem.jacobian_structure())?;
    let (jac_rows, jac_cols) = convert_structure(&jac, m, n, "Jacobian", false)?;
    let hess = call_user("hessian_structure", || problem.hessian_structure())?;
    let (hess_rows, hess_cols) = convert_structure(&hess, n, n, "Hessian", true)?;

    Ok(Context {
        problem,
        n,
        m,
        x_lower,
        x_upper,
        g_lower,
        g_upper,
        x0,
        warm_start: warm,
        z_lower0,
        z_upper0,
        lambda0,
        jac_rows,
        jac_cols,
        hess_rows,
        hess_cols,
        on_iteration,
        progress: options.progress.clone(),
        last_iteration: None,
        failure: None,
    })
}

fn set_option(handle: &ProblemHandle, name: &str, value: &OptionValue) -> Result<(), IpoptError> {
    let invalid = || IpoptError::InvalidOption {
        name: name.to_owned(),
        value: value.to_string(),
    };
    let c_name = CString::new(name).map_err(|_| invalid())?;
    // SAFETY: valid problem handle and NUL-terminated strings that outlive the call.
    let ok = unsafe {
        match value {
            OptionValue::Str(s) => {
                let c_value = CString::new(s.as_str()).map_err(|_| invalid())?;
                sys::cnlp_add_str_option(handle.0, c_name.as_ptr(), c_value.as_ptr())
            }
            OptionValue::Int(i) => {
                let i = sys::CNLP_Int::try_from(*i).map_err(|_| invalid())?;
                sys::cnlp_add_int_option(handle.0, c_name.as_ptr(), i)
            }
            OptionValue::Num(x) => sys::cnlp_add_num_option(handle.0, c_name.as_ptr(), *x),
        }
    };
    if ok == 0 {
        Err(invalid())
    } else {
        Ok(())
    }
}

/// Solves `problem` with IPOPT.
///
/// `on_iteration` is called once per iteration (starting with iteration 0); returning `false`
/// stops IPOPT, which then reports [`SolveStatus::UserRequestedStop`] with the current iterate.
///
/// Returns `Ok` for every IPOPT outcome but `Invalid_Option` (check [`Solution::status`]) and
/// `Err` for invalid problems, refused options, panicking callbacks, an output file that can't
/// be opened, or a nested call. Solves are serialized process-wide (see the module
/// documentation).
pub fn solve<P: Problem + ?Sized>(
    problem: &P,
    options: &Options,
    on_iteration: Option<&mut dyn FnMut(&IterationInfo) -> bool>,
) -> Result<Solution, IpoptError> {
    if IN_SOLVE.with(Cell::get) {
        return Err(IpoptError::Reentrant);
    }
    let mut ctx = prepare(problem, options, on_iteration)?;

    // A panic can't poison the lock (all user code runs under catch_unwind), but don't let a
    // poisoned lock block every later solve either.
    let _lock = SOLVE_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    IN_SOLVE.with(|f| f.set(true));
    let _in_solve = InSolveGuard;

    let mut raw: sys::CNLP_ProblemPtr = std::ptr::null_mut();
    // SAFETY: all callbacks are provided; `raw` receives the new problem.
    let status = unsafe {
        sys::cnlp_create_problem(
            &mut raw,
            0, // C-style (0-based) indices
            Some(cb_sizes::<P>),
            Some(cb_init::<P>),
            Some(cb_bounds::<P>),
            Some(cb_eval_f::<P>),
            Some(cb_eval_g::<P>),
            Some(cb_eval_grad_f::<P>),
            Some(cb_eval_jac_g::<P>),
            Some(cb_eval_h::<P>),
            None,
        )
    };
    if status != sys::CNLP_CreateProblemStatus_CNLP_SUCCESS || raw.is_null() {
        if !raw.is_null() {
            drop(ProblemHandle(raw));
        }
        return Err(IpoptError::CreateFailed(status));
    }
    let handle = ProblemHandle(raw);

    for (name, value) in options.ipopt_options(ctx.warm_start) {
        set_option(&handle, &name, &value)?;
    }
    if let Some(path) = &options.output_file {
        let error = || IpoptError::OutputFile { path: path.clone() };
        let c_path = CString::new(path.as_os_str().as_encoded_bytes()).map_err(|_| error())?;
        let level = options.file_print_level;
        if !(0..=12).contains(&level) {
            return Err(IpoptError::InvalidOption {
                name: "file_print_level".into(),
                value: level.to_string(),
            });
        }
        // SAFETY: valid handle and NUL-terminated path.
        if unsafe { sys::cnlp_open_output_file(handle.0, c_path.as_ptr(), level) } == 0 {
            return Err(error());
        }
    }
    // SAFETY: valid handle; the callback matches the context type.
    unsafe { sys::cnlp_set_intermediate_callback(handle.0, Some(cb_intermediate::<P>)) };

    let user_data = (&mut ctx as *mut Context<'_, '_, P>).cast::<c_void>();
    // Sizes the shim's solution arrays (n, m) and fills them with the starting point, so they
    // can be read whatever happens in the solve (IPOPT doesn't write them if it fails early).
    // SAFETY: `user_data` points to `ctx`, untouched until cnlp_solve returns.
    if unsafe { sys::cnlp_init_solution(handle.0, user_data) } == 0 {
        return Err(ctx.failure.take().unwrap_or_else(|| {
            IpoptError::InvalidProblem("the starting point could not be set".into())
        }));
    }
    let start = Instant::now();
    // SAFETY: as above.
    let result = unsafe { sys::cnlp_solve(handle.0, user_data) };
    let solve_seconds = start.elapsed().as_secs_f64();

    if let Some(failure) = ctx.failure.take() {
        return Err(failure);
    }
    let status = SolveStatus::from_raw(result.status);
    if status == SolveStatus::InvalidOption {
        let linear_solver = options
            .extra
            .iter()
            .rev()
            .find_map(|(n, v)| match v {
                OptionValue::Str(s) if n == "linear_solver" => Some(s.clone()),
                _ => None,
            })
            .unwrap_or_else(|| options.linear_solver.clone());
        return Err(IpoptError::OptionsRefused { linear_solver });
    }
    let (n, m) = (ctx.n, ctx.m);
    // SAFETY: the arrays belong to `handle` (still alive) and have n resp. m entries (sized by
    // cnlp_init_solution above).
    let (x, z_lower, z_upper, constraint_multipliers, g) = unsafe {
        (
            read_vec(result.data.x, n),
            read_vec(result.data.mult_x_L, n),
            read_vec(result.data.mult_x_U, n),
            read_vec(result.data.mult_g, m),
            read_vec(result.g, m),
        )
    };
    drop(handle);

    let no_iterate = status.has_no_iterate();
    Ok(Solution {
        status,
        x,
        objective: if no_iterate { f64::NAN } else { result.obj_val },
        iterations: ctx.last_iteration.map_or(0, |i| i.iteration),
        constraint_multipliers,
        z_lower,
        z_upper,
        g: if no_iterate { vec![f64::NAN; m] } else { g },
        solve_seconds,
        last_iteration: ctx.last_iteration,
    })
}
