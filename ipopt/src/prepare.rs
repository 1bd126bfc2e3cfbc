//! Before IPOPT is called: the problem queried (every user call but the evaluations) and
//! checked on the Rust side: sizes within IPOPT's 32-bit indices, patterns in range (the
//! Hessian in its lower triangle), bounds without NaN and ordered, a finite starting point and
//! multipliers; infinite bounds turned into IPOPT's "no bound" values.

use ipopt_sys as sys;

use crate::callbacks::{call_user, Context};
use crate::error::IpoptError;
use crate::options::Options;
use crate::problem::{Problem, BOUND_INFINITY};
use crate::solution::IterationInfo;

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

/// Queries the problem (all user code but the evaluations) and validates it.
pub(crate) fn prepare<'p, 'f, P: Problem + ?Sized>(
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
