//! The OBCA rows of one (site, body, obstacle) block in local coordinates: values, gradients
//! and Hessians with respect to the site's configuration (the vehicle's
//! [`crate::vehicle::PlannedVehicle::CONFIGURATION`], at most four states; unused
//! coordinates have zero derivatives), `lambda` and `mu`.

use super::layout::ObcaBlock;
use super::ObcaNlp;
use crate::vehicle::PlannedVehicle;

pub(super) struct ObcaLocal {
    pub(super) n_lambda: usize,
    pub(super) value: [f64; 4],
    pub(super) grad_state: [[f64; 4]; 4],
    pub(super) grad_mu: [[f64; 4]; 4],
    pub(super) hess_state: [[[f64; 4]; 4]; 4],
    /// Everything indexed by `lambda`, in one allocation (the callbacks build one
    /// `ObcaLocal` per block per evaluation; a vector per row cost 25 allocations each):
    /// the gradient in `lambda` (4 rows), the state-`lambda` Hessian (4 rows, 4 states) and
    /// the `lambda`-`lambda` Hessian of row 3.
    by_lambda: Vec<f64>,
}

impl ObcaLocal {
    pub(super) fn new(n_lambda: usize) -> Self {
        Self {
            n_lambda,
            value: [0.0; 4],
            grad_state: [[0.0; 4]; 4],
            grad_mu: [[0.0; 4]; 4],
            hess_state: [[[0.0; 4]; 4]; 4],
            by_lambda: vec![0.0; (4 + 16 + n_lambda) * n_lambda],
        }
    }

    fn grad_lambda_at(&self, r: usize, i: usize) -> usize {
        r * self.n_lambda + i
    }

    fn hess_state_lambda_at(&self, r: usize, s: usize, i: usize) -> usize {
        (4 + 4 * r + s) * self.n_lambda + i
    }

    fn hess_lambda_c3_at(&self, i: usize, j: usize) -> usize {
        (20 + i) * self.n_lambda + j
    }

    /// `d row r / d lambda_i`.
    pub(super) fn grad_lambda(&self, r: usize, i: usize) -> f64 {
        self.by_lambda[self.grad_lambda_at(r, i)]
    }

    /// `d2 row r / d s d lambda_i`.
    pub(super) fn hess_state_lambda(&self, r: usize, s: usize, i: usize) -> f64 {
        self.by_lambda[self.hess_state_lambda_at(r, s, i)]
    }

    /// `d2 row 3 / d lambda_i d lambda_j` (`||A' lambda||^2`).
    pub(super) fn hess_lambda_c3(&self, i: usize, j: usize) -> f64 {
        self.by_lambda[self.hess_lambda_c3_at(i, j)]
    }

    fn set_grad_lambda(&mut self, r: usize, i: usize, v: f64) {
        let at = self.grad_lambda_at(r, i);
        self.by_lambda[at] = v;
    }

    fn set_hess_state_lambda(&mut self, r: usize, s: usize, i: usize, v: f64) {
        let at = self.hess_state_lambda_at(r, s, i);
        self.by_lambda[at] = v;
    }

    fn set_hess_lambda_c3(&mut self, i: usize, j: usize, v: f64) {
        let at = self.hess_lambda_c3_at(i, j);
        self.by_lambda[at] = v;
    }
}

impl<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>
    ObcaNlp<V, NX, NU, NR>
{
    /// The four OBCA rows of a block and their derivatives in the local configuration `s`,
    /// `lambda`, `mu`.
    pub(super) fn obca_local(&self, z: &[f64], block: &ObcaBlock) -> ObcaLocal {
        let x = self.site_state(z, &self.sites[block.site]);
        let body = &self.spec.bodies[block.body];
        let obstacle = &self.spec.obstacles[block.obstacle];
        let n_lambda = obstacle.b.len();
        let lam = &z[block.lambda..block.lambda + n_lambda];
        let mu = &z[block.mu..block.mu + 4];
        let nc = V::CONFIGURATION.len();
        let s: [f64; 4] = std::array::from_fn(|a| V::CONFIGURATION.get(a).map_or(0.0, |&i| x[i]));
        // Translation t(s), its first and second derivatives, and the rotation angle.
        let pose = self.spec.params.local_pose(body.kind, &s);
        let t = pose.centre;
        let dt = pose.d_centre;
        let theta_local = pose.angle;
        let theta = s[theta_local];
        let (st, ct) = theta.sin_cos();
        let w = obstacle.a.iter().zip(lam).fold([0.0, 0.0], |acc, (a, li)| {
            [acc[0] + li * a[0], acc[1] + li * a[1]]
        });
        let rt = |v: [f64; 2]| [ct * v[0] + st * v[1], -st * v[0] + ct * v[1]];
        let drt = |v: [f64; 2]| [-st * v[0] + ct * v[1], -ct * v[0] - st * v[1]];
        let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
        let mut d = ObcaLocal::new(n_lambda);
        let g = &body.g_matrix;
        let gv = &body.g_vector;
        // c1 = -g'mu + (A t - b)'lambda
        d.value[0] = -(0..4).map(|j| gv[j] * mu[j]).sum::<f64>()
            + (0..n_lambda)
                .map(|i| lam[i] * (dot(obstacle.a[i], t) - obstacle.b[i]))
                .sum::<f64>();
        for s in 0..4 {
            d.grad_state[0][s] = dot(w, dt[s]);
        }
        for s in 0..nc {
            for u in 0..nc {
                if pose.dd_centre[s][u] != [0.0, 0.0] {
                    d.hess_state[0][s][u] = dot(w, pose.dd_centre[s][u]);
                }
            }
        }
        for i in 0..n_lambda {
            d.set_grad_lambda(0, i, dot(obstacle.a[i], t) - obstacle.b[i]);
            for s in 0..4 {
                d.set_hess_state_lambda(0, s, i, dot(obstacle.a[i], dt[s]));
            }
        }
        for j in 0..4 {
            d.grad_mu[0][j] = -gv[j];
        }
        // c2 = G'mu + R(theta)' A' lambda
        let rw = rt(w);
        let drw = drt(w);
        for r in 0..2 {
            d.value[1 + r] = (0..4).map(|j| g[j][r] * mu[j]).sum::<f64>() + rw[r];
            d.grad_state[1 + r][theta_local] = drw[r];
            d.hess_state[1 + r][theta_local][theta_local] = -rw[r];
            for i in 0..n_lambda {
                d.set_grad_lambda(1 + r, i, rt(obstacle.a[i])[r]);
                d.set_hess_state_lambda(1 + r, theta_local, i, drt(obstacle.a[i])[r]);
            }
            for j in 0..4 {
                d.grad_mu[1 + r][j] = g[j][r];
            }
        }
        // c3 = ||A' lambda||^2
        d.value[3] = dot(w, w);
        for i in 0..n_lambda {
            d.set_grad_lambda(3, i, 2.0 * dot(obstacle.a[i], w));
            for j in 0..n_lambda {
                d.set_hess_lambda_c3(i, j, 2.0 * dot(obstacle.a[i], obstacle.a[j]));
            }
        }
        d
    }
}
