//! The C side of a solve: the context the callbacks share (the problem, its checked sizes,
//! bounds, starting point and patterns, the user's iteration observer), every callback IPOPT
//! calls, each running user code under `catch_unwind` (a panic never crosses into C: it is
//! recorded and the callback returns false), and the slices over IPOPT's arrays.

use std::panic::{catch_unwind, AssertUnwindSafe};

use ipopt_sys as sys;

use crate::error::IpoptError;
use crate::options::ProgressCallback;
use crate::problem::Problem;
use crate::solution::IterationInfo;

pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".to_owned()
    }
}

/// Runs user code outside IPOPT, turning a panic into an error.
pub(crate) fn call_user<T>(callback: &'static str, f: impl FnOnce() -> T) -> Result<T, IpoptError> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|p| IpoptError::CallbackPanicked {
        callback,
        message: panic_message(&*p),
    })
}

/// Everything the C callbacks need, computed before IPOPT is called.
pub(crate) struct Context<'p, 'f, P: Problem + ?Sized> {
    pub(crate) problem: &'p P,
    pub(crate) n: usize,
    pub(crate) m: usize,
    pub(crate) x_lower: Vec<f64>,
    pub(crate) x_upper: Vec<f64>,
    pub(crate) g_lower: Vec<f64>,
    pub(crate) g_upper: Vec<f64>,
    pub(crate) x0: Vec<f64>,
    /// Whether [`Problem::initial_multipliers`] gave multipliers.
    pub(crate) warm_start: bool,
    pub(crate) z_lower0: Vec<f64>,
    pub(crate) z_upper0: Vec<f64>,
    pub(crate) lambda0: Vec<f64>,
    pub(crate) jac_rows: Vec<sys::CNLP_Index>,
    pub(crate) jac_cols: Vec<sys::CNLP_Index>,
    pub(crate) hess_rows: Vec<sys::CNLP_Index>,
    pub(crate) hess_cols: Vec<sys::CNLP_Index>,
    pub(crate) on_iteration: Option<&'f mut dyn FnMut(&IterationInfo) -> bool>,
    pub(crate) progress: Option<ProgressCallback>,
    pub(crate) last_iteration: Option<IterationInfo>,
    /// The first panic caught in a callback.
    pub(crate) failure: Option<IpoptError>,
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

pub(crate) unsafe extern "C" fn cb_sizes<P: Problem + ?Sized>(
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
pub(crate) unsafe extern "C" fn cb_init<P: Problem + ?Sized>(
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

pub(crate) unsafe extern "C" fn cb_bounds<P: Problem + ?Sized>(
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

pub(crate) unsafe extern "C" fn cb_eval_f<P: Problem + ?Sized>(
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

pub(crate) unsafe extern "C" fn cb_eval_grad_f<P: Problem + ?Sized>(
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

pub(crate) unsafe extern "C" fn cb_eval_g<P: Problem + ?Sized>(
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
pub(crate) unsafe extern "C" fn cb_eval_jac_g<P: Problem + ?Sized>(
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
pub(crate) unsafe extern "C" fn cb_eval_h<P: Problem + ?Sized>(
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
pub(crate) unsafe extern "C" fn cb_intermediate<P: Problem + ?Sized>(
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
pub(crate) unsafe fn read_vec(ptr: *const f64, len: usize) -> Vec<f64> {
    match slice(ptr, len) {
        Some(s) => s.to_vec(),
        None => vec![f64::NAN; len],
    }
}
