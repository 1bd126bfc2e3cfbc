//! Where things are in the NLP's vectors: the variable layout, the row offsets of the
//! constraint groups, the collision sites and the OBCA blocks with their dual variables.

use nalgebra::SVector;

/// A point where the collision constraints hold: a weighted mean of one or two knots.
#[derive(Clone, Copy, Debug)]
pub(super) struct Site {
    pub(super) knots: [(usize, f64); 2],
}

/// One (site, body, obstacle) triple of OBCA constraints and its dual variables.
#[derive(Clone, Copy, Debug)]
pub(super) struct ObcaBlock {
    pub(super) site: usize,
    pub(super) body: usize,
    pub(super) obstacle: usize,
    pub(super) lambda: usize,
    pub(super) mu: usize,
    pub(super) row: usize,
}

/// An interior knot whose bodies' corners are kept inside the world box: 8 rows per body
/// (`y` and `z` of each corner) from `row`.
#[derive(Clone, Debug)]
pub(super) struct WorldKnot {
    pub(super) knot: usize,
    pub(super) bodies: Vec<usize>,
    pub(super) row: usize,
}

/// Index arithmetic of the variable vector.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    pub n: usize,
    /// States and inputs per knot.
    pub nx: usize,
    pub nu: usize,
    pub x0: usize,
    pub u0: usize,
    pub duals0: usize,
    pub n_vars: usize,
}

impl Layout {
    pub const H: usize = 0;
    pub fn x(&self, k: usize, i: usize) -> usize {
        self.x0 + self.nx * k + i
    }
    pub fn u(&self, k: usize, j: usize) -> usize {
        self.u0 + self.nu * k + j
    }
    /// `x_k` (`NX` must be the layout's `nx`).
    pub fn state<const NX: usize>(&self, z: &[f64], k: usize) -> SVector<f64, NX> {
        debug_assert_eq!(NX, self.nx);
        SVector::from_column_slice(&z[self.x(k, 0)..self.x(k, 0) + NX])
    }
    /// `u_k` (`NU` must be the layout's `nu`).
    pub fn input<const NU: usize>(&self, z: &[f64], k: usize) -> SVector<f64, NU> {
        debug_assert_eq!(NU, self.nu);
        SVector::from_column_slice(&z[self.u(k, 0)..self.u(k, 0) + NU])
    }
}

/// Row offsets of the constraint groups.
#[derive(Clone, Copy, Debug)]
pub struct Rows {
    pub dynamics: usize,
    /// Path rows (tension and pitch at the substep states), `n_path / N` per interval.
    pub path: usize,
    pub n_path: usize,
    pub world: usize,
    pub n_world: usize,
    pub obca: usize,
    pub n_obca: usize,
    pub m: usize,
}
