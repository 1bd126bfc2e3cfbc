//! What a solve returns: the status, the final point and multipliers, the per-iteration report.

use std::fmt;

use ipopt_sys as sys;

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

/// IPOPT's `ApplicationReturnStatus` (serialized by its variant name, as `Debug` prints it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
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
    pub(crate) fn from_raw(code: sys::CNLP_ApplicationReturnStatus) -> Self {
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
    pub(crate) fn has_no_iterate(self) -> bool {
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

/// The result of [`solve`](crate::solve).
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
