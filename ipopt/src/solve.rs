//! The FFI's entry: builds the C-side problem from a checked one (`prepare`), sets the
//! options, runs IPOPT with every callback guarded against panics (`callbacks`), reads the
//! solution back, and serializes all solves of the process behind one lock (with SCOTCH's
//! orderings made reproducible).

use std::cell::Cell;
use std::ffi::{c_void, CString};
use std::sync::{Mutex, Once, OnceLock};
use std::time::Instant;

use ipopt_sys as sys;

use crate::callbacks::{
    cb_bounds, cb_eval_f, cb_eval_g, cb_eval_grad_f, cb_eval_h, cb_eval_jac_g, cb_init,
    cb_intermediate, cb_sizes, read_vec, Context,
};
use crate::error::IpoptError;
use crate::options::{OptionValue, Options};
use crate::prepare::prepare;
use crate::problem::Problem;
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
