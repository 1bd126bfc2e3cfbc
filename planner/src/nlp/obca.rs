//! The OBCA rows of one (site, body, obstacle) block in local coordinates: values, gradients
//! and Hessians with respect to the site state `(y_L, z_L, phi_L, phi_Q)`, `lambda` and `mu`.

use quadload_physics::taut::idx;

/// Map from local OBCA state coordinates to state indices.
pub(super) const STATE_OF_LOCAL: [usize; 4] = [idx::Y_L, idx::Z_L, idx::PHI_L, idx::PHI_Q];

pub(super) struct ObcaLocal {
    pub(super) n_lambda: usize,
    pub(super) value: [f64; 4],
    pub(super) grad_state: [[f64; 4]; 4],
    pub(super) grad_lambda: [Vec<f64>; 4],
    pub(super) grad_mu: [[f64; 4]; 4],
    pub(super) hess_state: [[[f64; 4]; 4]; 4],
    pub(super) hess_state_lambda: [[Vec<f64>; 4]; 4],
    pub(super) hess_lambda_c3: Vec<Vec<f64>>,
}

impl ObcaLocal {
    pub(super) fn new(n_lambda: usize) -> Self {
        Self {
            n_lambda,
            value: [0.0; 4],
            grad_state: [[0.0; 4]; 4],
            grad_lambda: std::array::from_fn(|_| vec![0.0; n_lambda]),
            grad_mu: [[0.0; 4]; 4],
            hess_state: [[[0.0; 4]; 4]; 4],
            hess_state_lambda: std::array::from_fn(|_| {
                std::array::from_fn(|_| vec![0.0; n_lambda])
            }),
            hess_lambda_c3: vec![vec![0.0; n_lambda]; n_lambda],
        }
    }
}
