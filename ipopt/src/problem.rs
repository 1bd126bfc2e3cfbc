//! The nonlinear program the caller implements: sizes, bounds, starting point, values and
//! sparse derivatives (fixed `(row, col)` patterns, 0-based; the Hessian in the lower triangle).

/// The value the wrapper gives IPOPT for an infinite bound (`nlp_upper_bound_inf`; its negative
/// is `nlp_lower_bound_inf`), unless overridden in [`Options::extra`](crate::Options::extra).
pub const BOUND_INFINITY: f64 = 1e19;

/// A nonlinear program for [`solve`](crate::solve).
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
    /// [`Options::extra`](crate::Options::extra)); consider lowering `warm_start_bound_push` and friends too. If
    /// `warm_start_init_point` = `yes` is set in [`Options::extra`](crate::Options::extra) while this returns `false`,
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
