//! The OBCA rows of one (site, body, obstacle) block in local coordinates: values, gradients
//! and Hessians with respect to the site's configuration (the vehicle's
//! [`crate::vehicle::PlannedVehicle::CONFIGURATION`], at most four states; unused
//! coordinates have zero derivatives), `lambda` and `mu`.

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
