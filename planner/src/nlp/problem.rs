//! The NLP as an IPOPT [`Problem`]: bounds, starting point, objective, constraints and the
//! exact derivatives in the fixed sparsity patterns.

use quadload_ipopt::Problem;

use super::dynamics::{interval, N_PATH, N_TENSION};
use super::layout::Layout;
use super::{path_first, ObcaNlp};
use crate::vehicle::PlannedVehicle;

impl<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize> Problem
    for ObcaNlp<V, NX, NU, NR>
{
    fn num_variables(&self) -> usize {
        self.layout.n_vars
    }

    fn num_constraints(&self) -> usize {
        self.rows.m
    }

    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
        let spec = &self.spec;
        let layout = &self.layout;
        xl.fill(f64::NEG_INFINITY);
        xu.fill(f64::INFINITY);
        xl[Layout::H] = spec.h_min;
        xu[Layout::H] = spec.h_max;
        for k in 0..=layout.n {
            let i = |s| layout.x(k, s);
            let [y, z] = V::POSITION;
            xl[i(y)] = spec.world_y[0];
            xu[i(y)] = spec.world_y[1];
            xl[i(z)] = spec.world_z[0];
            xu[i(z)] = spec.world_z[1];
            xl[i(V::PITCH)] = -spec.phi_q_max;
            xu[i(V::PITCH)] = spec.phi_q_max;
            xl[i(V::PITCH_RATE)] = -spec.dphi_q_max;
            xu[i(V::PITCH_RATE)] = spec.dphi_q_max;
            if let (Some(m), Some((swing, _))) = (spec.phi_l_max, V::SWING) {
                xl[i(swing)] = -m;
                xu[i(swing)] = m;
            }
        }
        for (k, x) in [(0, &spec.start), (layout.n, &spec.goal)] {
            for s in 0..NX {
                xl[layout.x(k, s)] = x[s];
                xu[layout.x(k, s)] = x[s];
            }
        }
        for k in 0..layout.n {
            for j in 0..NU {
                xl[layout.u(k, j)] = spec.f_min;
                xu[layout.u(k, j)] = spec.f_max;
            }
        }
        for v in layout.duals0..layout.n_vars {
            xl[v] = 0.0;
        }
        gl.fill(0.0);
        gu.fill(0.0);
        let first = path_first(spec);
        let per = N_PATH - first;
        for r in 0..self.rows.n_path {
            let row = self.rows.path + r;
            let k = r / per;
            if first + r % per < N_TENSION {
                let factor = self.margins.tension_factor(k);
                gl[row] = spec.t_min.map_or(f64::NEG_INFINITY, |t| t * factor);
                gu[row] = f64::INFINITY;
            } else {
                let limit = spec.phi_q_max - self.margins.pitch_cut(k);
                gl[row] = -limit;
                gu[row] = limit;
            }
        }
        for wk in &self.world {
            let margin = spec.world_margin + self.margins.world_extra(wk.knot);
            for c in 0..4 * wk.bodies.len() {
                let r = wk.row + 2 * c;
                gl[r] = spec.world_y[0] + margin;
                gu[r] = spec.world_y[1] - margin;
                gl[r + 1] = spec.world_z[0] + margin;
                gu[r + 1] = spec.world_z[1] - margin;
            }
        }
        for b in &self.blocks {
            gl[b.row] = self.block_clearance(b);
            gu[b.row] = f64::INFINITY;
            gl[b.row + 3] = f64::NEG_INFINITY;
            gu[b.row + 3] = 1.0;
        }
    }

    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.initial);
    }

    fn initial_multipliers(
        &self,
        z_lower: &mut [f64],
        z_upper: &mut [f64],
        lambda: &mut [f64],
    ) -> bool {
        match &self.multipliers {
            Some((zl, zu, l)) => {
                z_lower.copy_from_slice(zl);
                z_upper.copy_from_slice(zu);
                lambda.copy_from_slice(l);
                true
            }
            None => false,
        }
    }

    fn objective(&self, z: &[f64]) -> f64 {
        let spec = &self.spec;
        let t = spec.n as f64 * z[Layout::H];
        let mut f = spec.q1 * t + spec.q2 * t * t;
        for k in 0..self.layout.n {
            let du = self.layout.input::<NU>(z, k) - self.hover;
            for a in 0..NU {
                for c in 0..NU {
                    f += du[a] * spec.r[a][c] * du[c];
                }
            }
        }
        f
    }

    fn gradient(&self, z: &[f64], grad: &mut [f64]) {
        let spec = &self.spec;
        grad.fill(0.0);
        let n = spec.n as f64;
        grad[Layout::H] = spec.q1 * n + 2.0 * spec.q2 * n * n * z[Layout::H];
        for k in 0..self.layout.n {
            let du = self.layout.input::<NU>(z, k) - self.hover;
            for a in 0..NU {
                grad[self.layout.u(k, a)] =
                    (0..NU).map(|c| (spec.r[a][c] + spec.r[c][a]) * du[c]).sum();
            }
        }
    }

    fn constraints(&self, z: &[f64], g: &mut [f64]) {
        let layout = &self.layout;
        let vehicle = &self.spec.params;
        let first = path_first(&self.spec);
        let per = N_PATH - first;
        for k in 0..layout.n {
            let (x, u, h) = self.interval_vars(z, k);
            let (phi, path) = interval(vehicle, (x, u, h));
            for i in 0..NX {
                g[self.rows.dynamics + NX * k + i] = z[layout.x(k + 1, i)] - phi[i];
            }
            g[self.rows.path + per * k..self.rows.path + per * (k + 1)]
                .copy_from_slice(&path[first..]);
        }
        for wk in &self.world {
            let values = self.world_values(&wk.bodies, &self.world_local(z, wk.knot));
            g[wk.row..wk.row + values.len()].copy_from_slice(&values);
        }
        for b in &self.blocks {
            let d = self.obca_local(z, b);
            g[b.row..b.row + 4].copy_from_slice(&d.value);
        }
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jac.entries.clone()
    }

    fn jacobian_values(&self, z: &[f64], values: &mut [f64]) {
        self.jac
            .accumulate(values, |sink| self.visit_jacobian(z, sink));
    }

    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hess.entries.clone()
    }

    fn hessian_values(&self, z: &[f64], obj_factor: f64, lambda: &[f64], values: &mut [f64]) {
        self.hess.accumulate(values, |sink| {
            self.visit_hessian(z, obj_factor, lambda, sink)
        });
    }
}
