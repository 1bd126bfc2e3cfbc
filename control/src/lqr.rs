//! Discrete-time LQR: the algebraic Riccati equation by the structure-preserving doubling
//! algorithm, and gains; for any vehicle (`NX` states, `NU` inputs, known at compile time).

use nalgebra::{SMatrix, SVector};

/// The load vehicle's state-by-state matrix.
pub type Mat8 = SMatrix<f64, 8, 8>;
pub type Mat2 = SMatrix<f64, 2, 2>;
/// The load vehicle's gain.
pub type Gain = SMatrix<f64, 2, 8>;

/// Why a Riccati equation has no usable solution.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RiccatiError {
    #[error("the Riccati iteration did not converge (pair not stabilizable?)")]
    NoConvergence,
    #[error("a matrix in the Riccati iteration is singular")]
    Singular,
}

/// The stabilizing solution `P` of `P = Q + A'PA - A'PB (R + B'PB)^-1 B'PA`.
///
/// Doubling algorithm (Chu, Fan, Lin 2005): with `G = B R^-1 B'`, iterate
/// `W = I + G H`, `A <- A W^-1 A`, `G <- G + A W^-1 G A'`, `H <- H + A' H W^-1 A`, from `H = Q`;
/// `H` converges quadratically to `P`.
pub fn dare<const NX: usize, const NU: usize>(
    a: &SMatrix<f64, NX, NX>,
    b: &SMatrix<f64, NX, NU>,
    q: &SMatrix<f64, NX, NX>,
    r: &SMatrix<f64, NU, NU>,
) -> Result<SMatrix<f64, NX, NX>, RiccatiError> {
    let r_inv = r.try_inverse().ok_or(RiccatiError::Singular)?;
    let mut ak = *a;
    let mut gk = b * r_inv * b.transpose();
    let mut hk = *q;
    for _ in 0..100 {
        let w = SMatrix::<f64, NX, NX>::identity() + gk * hk;
        let w_inv = w.try_inverse().ok_or(RiccatiError::Singular)?;
        let a_w = ak * w_inv;
        let h_next = hk + ak.transpose() * hk * w_inv * ak;
        let g_next = gk + a_w * gk * ak.transpose();
        let a_next = a_w * ak;
        let change = (h_next - hk).norm();
        hk = 0.5 * (h_next + h_next.transpose());
        gk = 0.5 * (g_next + g_next.transpose());
        ak = a_next;
        if !hk.iter().all(|v| v.is_finite()) {
            return Err(RiccatiError::NoConvergence);
        }
        if change <= 1e-11 * hk.norm().max(1.0) {
            return Ok(hk);
        }
    }
    Err(RiccatiError::NoConvergence)
}

/// `K = (R + B'PB)^-1 B'PA`, so that `u = -K x` minimizes the cost with value matrix `P`.
pub fn gain<const NX: usize, const NU: usize>(
    a: &SMatrix<f64, NX, NX>,
    b: &SMatrix<f64, NX, NU>,
    p: &SMatrix<f64, NX, NX>,
    r: &SMatrix<f64, NU, NU>,
) -> Result<SMatrix<f64, NU, NX>, RiccatiError> {
    let s = r + b.transpose() * p * b;
    let s_inv = s.try_inverse().ok_or(RiccatiError::Singular)?;
    Ok(s_inv * b.transpose() * p * a)
}

/// One backward Riccati step of the finite-horizon problem: `(K_j, P_j)` from `P_{j+1}`.
pub fn riccati_step<const NX: usize, const NU: usize>(
    a: &SMatrix<f64, NX, NX>,
    b: &SMatrix<f64, NX, NU>,
    q: &SMatrix<f64, NX, NX>,
    r: &SMatrix<f64, NU, NU>,
    p_next: &SMatrix<f64, NX, NX>,
) -> Result<(SMatrix<f64, NU, NX>, SMatrix<f64, NX, NX>), RiccatiError> {
    let k = gain(a, b, p_next, r)?;
    let p = q + a.transpose() * p_next * (a - b * k);
    Ok((k, 0.5 * (p + p.transpose())))
}

/// Diagonal matrix from weights.
pub fn diag<const N: usize>(w: &[f64; N]) -> SMatrix<f64, N, N> {
    SMatrix::from_diagonal(&SVector::from(*w))
}

pub fn diag8(w: &[f64; 8]) -> Mat8 {
    diag(w)
}

pub fn diag2(w: &[f64; 2]) -> Mat2 {
    diag(w)
}
