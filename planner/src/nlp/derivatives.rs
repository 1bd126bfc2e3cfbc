//! The exact first and second derivatives of the NLP's rows, emitted entry by entry in a fixed
//! order: the dynamics and path rows by automatic differentiation over the vehicle's
//! nonlinear interval variables (the linear position/velocity entries by hand), the
//! world-box corners by automatic differentiation over the knot's configuration, the OBCA
//! rows from their local derivatives ([`super::obca`]).

use nalgebra::{Const, SVector, U1};
use num_dual::{Derivative, Dual2Vec, DualVec};

use super::dynamics::{interval, with_nonlinear, N_PATH};
use super::layout::Layout;
use super::{path_first, ObcaNlp, MAX_WORLD_ROWS};
use crate::vehicle::PlannedVehicle;

impl<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>
    ObcaNlp<V, NX, NU, NR>
{
    /// Emits `(row, col, value)` for every Jacobian entry, in a fixed order.
    pub(super) fn visit_jacobian(&self, z: &[f64], sink: &mut dyn FnMut(usize, usize, f64)) {
        let layout = &self.layout;
        let vehicle = &self.spec.params;
        let n = layout.n;
        let nc = V::CONFIGURATION.len();
        // Dynamics and path rows.
        let first = path_first(&self.spec);
        let per = N_PATH - first;
        for k in 0..n {
            let (x, u, h) = self.interval_vars(z, k);
            let cols = |j: usize| self.interval_col(k, j);
            // The positions enter Phi linearly and their velocities only through
            // h * velocity (see the Hessian below), the path rows not at all: the automatic
            // differentiation runs over the NONLINEAR variables, and those entries are added
            // by hand.
            let reduced: [f64; NR] = std::array::from_fn(|i| packed(&x, &u, h, V::NONLINEAR[i]));
            let (phi, path) = interval(
                vehicle,
                with_nonlinear::<V, _, NX, NU, NR>(&x, &u, h, &seeded(&reduced)),
            );
            let eps = |d: &DualVec<f64, Const<NR>>| d.eps.unwrap_generic(Const, U1);
            for i in 0..NX {
                let row = self.rows.dynamics + NX * k + i;
                let d = eps(&phi[i]);
                sink(row, layout.x(k + 1, i), 1.0);
                for (r, &j) in V::NONLINEAR.iter().enumerate() {
                    sink(row, cols(j), -d[r]);
                }
                if V::POSITION.contains(&i) || V::VELOCITY.contains(&i) {
                    sink(row, cols(i), -1.0);
                }
                if let Some(p) = V::POSITION.iter().position(|&p| p == i) {
                    sink(row, cols(V::VELOCITY[p]), -h);
                }
            }
            for r in 0..per {
                let row = self.rows.path + per * k + r;
                let d = eps(&path[first + r]);
                for (a, &j) in V::NONLINEAR.iter().enumerate() {
                    sink(row, cols(j), d[a]);
                }
            }
        }
        // Box corners inside the world box.
        for wk in &self.world {
            let k = wk.knot;
            let s = self.world_local(z, k);
            let (_, jac) = num_dual::jacobian(
                |v: SVector<DualVec<f64, Const<4>>, 4>| {
                    let arr: [DualVec<f64, Const<4>>; 4] = std::array::from_fn(|i| v[i]);
                    let values = self.world_values(&wk.bodies, &arr);
                    SVector::<_, MAX_WORLD_ROWS>::from_fn(|i, _| {
                        values.get(i).copied().unwrap_or(DualVec::from_re(0.0))
                    })
                },
                &SVector::from(s),
            );
            for r in 0..8 * wk.bodies.len() {
                let row = wk.row + r;
                for (a, &state) in V::CONFIGURATION.iter().enumerate() {
                    sink(row, layout.x(k, state), jac[(r, a)]);
                }
            }
        }
        // OBCA.
        for block in &self.blocks {
            let d = self.obca_local(z, block);
            let site = self.sites[block.site];
            for r in 0..4 {
                for &(k, w) in &site.knots {
                    if w == 0.0 {
                        continue;
                    }
                    for s in 0..nc {
                        sink(
                            block.row + r,
                            layout.x(k, V::CONFIGURATION[s]),
                            w * d.grad_state[r][s],
                        );
                    }
                }
                for i in 0..d.n_lambda {
                    sink(block.row + r, block.lambda + i, d.grad_lambda(r, i));
                }
                for j in 0..4 {
                    sink(block.row + r, block.mu + j, d.grad_mu[r][j]);
                }
            }
        }
    }

    /// Emits `(row, col, value)` (either triangle) of `obj_factor * Hess f + sum lambda_i Hess g_i`.
    pub(super) fn visit_hessian(
        &self,
        z: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        sink: &mut dyn FnMut(usize, usize, f64),
    ) {
        let layout = &self.layout;
        let vehicle = &self.spec.params;
        let n = layout.n;
        let spec = &self.spec;
        let nc = V::CONFIGURATION.len();
        // Objective: q2 (N h)^2 and the input quadratic form.
        sink(
            Layout::H,
            Layout::H,
            obj_factor * 2.0 * spec.q2 * (n * n) as f64,
        );
        for k in 0..n {
            for a in 0..NU {
                for c in 0..=a {
                    sink(
                        layout.u(k, a),
                        layout.u(k, c),
                        obj_factor * (spec.r[a][c] + spec.r[c][a]),
                    );
                }
            }
        }
        // Dynamics and path rows: the Hessian of
        // `-sum lambda_i Phi_i + sum lambda_r path_r`. The positions enter Phi linearly and
        // their velocities only through h * velocity (the path rows not at all), so the
        // automatic differentiation runs over the NONLINEAR variables and those cross terms
        // are added by hand.
        let first = path_first(spec);
        let per = N_PATH - first;
        for k in 0..n {
            let (x, u, h) = self.interval_vars(z, k);
            let cols = |j: usize| self.interval_col(k, j);
            let weights: [f64; NX] =
                std::array::from_fn(|i| lambda[self.rows.dynamics + NX * k + i]);
            let path_weights: [f64; N_PATH] = std::array::from_fn(|i| {
                if i < first {
                    0.0
                } else {
                    lambda[self.rows.path + per * k + i - first]
                }
            });
            let reduced: [f64; NR] = std::array::from_fn(|i| packed(&x, &u, h, V::NONLINEAR[i]));
            let (_, _, hess) = num_dual::hessian(
                |v: SVector<Dual2Vec<f64, Const<NR>>, NR>| {
                    let v: [Dual2Vec<f64, Const<NR>>; NR] = std::array::from_fn(|i| v[i]);
                    let (phi, path) =
                        interval(vehicle, with_nonlinear::<V, _, NX, NU, NR>(&x, &u, h, &v));
                    let mut s = Dual2Vec::from_re(0.0);
                    for i in 0..NX {
                        s -= phi[i] * weights[i];
                    }
                    for i in first..N_PATH {
                        s += path[i] * path_weights[i];
                    }
                    s
                },
                &SVector::from(reduced),
            );
            for a in 0..NR {
                for c in 0..=a {
                    sink(cols(V::NONLINEAR[a]), cols(V::NONLINEAR[c]), hess[(a, c)]);
                }
            }
            // d2 Phi_position / dh d(velocity) = 1.
            for (p, v) in V::POSITION.iter().zip(V::VELOCITY) {
                sink(cols(v), cols(NX + NU), -weights[*p]);
            }
        }
        // Box corners inside the world box: the Hessian of the weighted corner coordinates
        // over the knot's configuration.
        for wk in &self.world {
            let k = wk.knot;
            let s = self.world_local(z, k);
            let (_, _, hess) = num_dual::hessian(
                |v: SVector<Dual2Vec<f64, Const<4>>, 4>| {
                    let arr: [Dual2Vec<f64, Const<4>>; 4] = std::array::from_fn(|i| v[i]);
                    let mut s = Dual2Vec::from_re(0.0);
                    for (r, value) in self.world_values(&wk.bodies, &arr).into_iter().enumerate() {
                        s += value * lambda[wk.row + r];
                    }
                    s
                },
                &SVector::from(s),
            );
            for a in 0..nc {
                for c in 0..nc {
                    let (ca, cc) = (
                        layout.x(k, V::CONFIGURATION[a]),
                        layout.x(k, V::CONFIGURATION[c]),
                    );
                    if ca >= cc {
                        sink(ca, cc, hess[(a, c)]);
                    }
                }
            }
        }
        // OBCA.
        for block in &self.blocks {
            let d = self.obca_local(z, block);
            let site = self.sites[block.site];
            let mult: [f64; 4] = std::array::from_fn(|r| lambda[block.row + r]);
            // State-state.
            for &(ka, wa) in &site.knots {
                for &(kb, wb) in &site.knots {
                    if wa == 0.0 || wb == 0.0 {
                        continue;
                    }
                    for s in 0..nc {
                        for t in 0..nc {
                            let v: f64 = (0..4).map(|r| mult[r] * d.hess_state[r][s][t]).sum();
                            let (ra, cb) = (
                                layout.x(ka, V::CONFIGURATION[s]),
                                layout.x(kb, V::CONFIGURATION[t]),
                            );
                            // Each unordered pair once, in the lower triangle.
                            if ra >= cb {
                                sink(ra, cb, wa * wb * v);
                            }
                        }
                    }
                }
            }
            // State-lambda.
            for &(k, w) in &site.knots {
                if w == 0.0 {
                    continue;
                }
                for s in 0..nc {
                    for i in 0..d.n_lambda {
                        let v: f64 = (0..4).map(|r| mult[r] * d.hess_state_lambda(r, s, i)).sum();
                        sink(block.lambda + i, layout.x(k, V::CONFIGURATION[s]), w * v);
                    }
                }
            }
            // Lambda-lambda (from ||A' lambda||^2).
            for i in 0..d.n_lambda {
                for j in 0..=i {
                    sink(
                        block.lambda + i,
                        block.lambda + j,
                        mult[3] * d.hess_lambda_c3(i, j),
                    );
                }
            }
        }
    }
}

/// `R` seeded dual numbers at `values`, direction `i` for variable `i` (as
/// `num_dual::jacobian` seeds them).
fn seeded<const R: usize>(values: &[f64; R]) -> [DualVec<f64, Const<R>>; R] {
    std::array::from_fn(|i| {
        let mut d = DualVec::from_re(values[i]);
        d.eps = Derivative::derivative_generic(Const::<R>, U1, i);
        d
    })
}

/// Packed interval variable `i` of `(x, u, h)`.
fn packed<const NX: usize, const NU: usize>(x: &[f64; NX], u: &[f64; NU], h: f64, i: usize) -> f64 {
    if i < NX {
        x[i]
    } else if i < NX + NU {
        u[i - NX]
    } else {
        h
    }
}
