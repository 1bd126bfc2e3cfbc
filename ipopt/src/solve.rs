//! The FFI: checks the problem, builds the C-side problem, runs IPOPT with every callback
//! guarded against panics, and serializes all solves of the process behind one lock.

use std::cell::Cell;
use std::ffi::{c_void, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Mutex, Once, OnceLock};
use std::time::Instant;

use ipopt_sys as sys;

use crate::error::IpoptError;
use crate::options::{OptionValue, Options, ProgressCallback};
use crate::problem::{Problem, BOUND_INFINITY};
use crate::solution::{IterationInfo, Solution, SolveStatus};

/// Serializes every solve of the process (see the module documentation).
static SOLVE_LOCK: Mutex<()> = Mutex::new(());

/// The environment variable that sets how many threads SCOTCH (MUMPS's ordering
/// `mumps_pivot_order = 3`) orders with.
pub const SCOTCH_THREADS_VARIABLE: &str = "SCOTCH_PTHREAD_NUMBER";

/// Makes SCOTCH's orderings reproducible, before every solve (under [`SOLVE_LOCK`]).
///
/// SCOTCH orders with a pseudo-random generator whose state lives on from one ordering to the
/// next in the process, and, in SCOTCH 7, with several threads whose timing changes the
/// result; either way the pivots MUMPS takes and so IPOPT's iterates would depend on what ran
/// before (on the window scenario: 87 to 119 iterations for the same problem). So the first
/// solve sets [`SCOTCH_THREADS_VARIABLE`] to 1 unless the environment already sets it (glibc
/// keeps old environment blocks alive, and no IPOPT or MUMPS code runs concurrently), and
/// every solve resets SCOTCH's generator to its seed (`SCOTCH_randomReset`, looked up among the
/// libraries already loaded; without SCOTCH there is nothing to reset).
fn make_ordering_reproducible() {
    static PINNED: Once = Once::new();
    static RESET: OnceLock<Option<unsafe extern "C" fn()>> = OnceLock::new();
    PINNED.call_once(|| {
        if std::env::var_os(SCOTCH_THREADS_VARIABLE).is_none() {
            std::env::set_var(SCOTCH_THREADS_VARIABLE, "1");
        }
    });
    let reset = RESET.get_or_init(|| {
        let this = libloading::os::unix::Library::this();
        // SAFETY: SCOTCH_randomReset is `void SCOTCH_randomReset(void)` (scotch.h).
        let symbol = unsafe { this.get::<unsafe extern "C" fn()>(b"SCOTCH_randomReset\0") };
        symbol.ok().map(|s| *s)
    });
    if let Some(reset) = reset {
        // SAFETY: takes no arguments, only resets SCOTCH's global generator; no other solve
        // runs (SOLVE_LOCK is held).
        unsafe { reset() };
    }
}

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
    make_ordering_reproducible();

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
