//! A sample's QP: the shifted targets and the free response, every row's bound, the
//! condensed Hessian and gradient (the backward recursion `M_i = Q + A_i' M_{i+1} A_i`, in
//! `O(N^2)`), the constraint matrix's values and its pattern, fixed once the constrained
//! steps are known.

use nalgebra::{SMatrix, SVector};
use quadload_physics::Vehicle;

use super::{Layout, Mpc};
use crate::obstacles::{constrained_steps, row_sample, ROWS_PER_STEP};
use crate::offset_free::Disturbance;
use crate::schedule::Schedule;

/// The room `b` of an unused obstacle row (all its input coefficients zero): never binding
/// (its slack is at least 0). Not larger: rows far from binding slow the interior-point
/// iterations (1e6 took 11.6 iterations per QP on the window flight, 1 m 8.4 to 10).
const INACTIVE_ROOM: f64 = 1.0;

impl<const NX: usize, const NU: usize> Mpc<NX, NU> {
    /// `Gamma_{i,l}` (effect of `du_l` on `e_i`, `1 <= i <= N`, `l < i`), row-major by `i`.
    pub(super) fn gamma_index(&self, i: usize, l: usize) -> usize {
        (i - 1) * self.n + l
    }

    /// The parts of sample `j`'s QP that every solution path needs: the shifted targets,
    /// the free response, every row's bound `b` and the obstacle rows' samples.
    pub(super) fn prepare<V: Vehicle<NX, NU>>(
        &mut self,
        s: &Schedule<V, NX, NU>,
        j: usize,
        x: &SVector<f64, NX>,
        disturbance: &Disturbance,
    ) {
        let n = self.n;
        let last = s.len() - 1;
        let at = |i: usize| (j + i).min(last);
        if self.solver.is_none() && self.constrained.is_empty() {
            self.constrained = if s.has_obstacle_rows() {
                constrained_steps(n).collect()
            } else {
                Vec::new()
            };
        }
        // Free response e_free_i (no input deviation), i = 0..N.
        // The error is taken from the reference shifted, at every predicted sample, to the
        // equilibrium under the estimated force (`offset_free`): then the shifted error obeys
        // the same dynamics with the residual `r_i + dx_s(i) - dx_s(i + 1)`.
        self.targets.clear();
        for i in 0..=n {
            self.targets.push(disturbance.target(s, at(i)));
        }
        self.e_free.clear();
        self.e_free.push(x - s.x[at(0)] - self.targets[0].dx);
        for i in 0..n {
            let next = s.a[at(i)] * self.e_free[i] + self.step_residual(s, j, i);
            self.e_free.push(next);
        }
        // Bounds: input bounds, then the optional pitch bounds, the obstacle rows and the
        // slacks' own rows.
        let set = &s.settings;
        self.b.clear();
        for i in 0..n {
            for c in 0..NU {
                self.b
                    .push(set.f_max - (s.u[at(i)][c] + self.targets[i].du[c]));
            }
        }
        for i in 0..n {
            for c in 0..NU {
                self.b
                    .push((s.u[at(i)][c] + self.targets[i].du[c]) - set.f_min);
            }
        }
        if let Some(phi_max) = set.phi_q_max {
            for (i, e) in self.e_free.iter().enumerate().skip(1) {
                let phi_ref = s.x[at(i)][V::PITCH] + self.targets[i].dx[V::PITCH] + e[V::PITCH];
                self.b.push(phi_max - phi_ref);
                self.b.push(phi_max + phi_ref);
            }
        }
        // The rows of each constrained step come from the reference sample nearest in space
        // to the step's predicted load position (`obstacles::row_sample`): where the vehicle
        // lags its reference, the rows of where it is, not of where the reference is.
        self.row_samples.clear();
        for &i in &self.constrained {
            let predicted = s.x[at(i)] + self.e_free[i] + self.targets[i].dx;
            let m = row_sample(s, at(i), &predicted);
            self.row_samples.push(m);
            let rows = &s.obstacles[m];
            // The rows are linearized at x_ref(m): the error is taken from there.
            let error = predicted - s.x[m];
            for k in 0..ROWS_PER_STEP {
                self.b.push(match rows.get(k) {
                    Some(row) => row.bound - row.gradient.dot(&error),
                    None => INACTIVE_ROOM,
                });
            }
        }
        self.b
            .extend(std::iter::repeat_n(0.0, self.constrained.len()));
    }

    /// The affine term of predicted step `i` of sample `j`: the model's residual, and the
    /// move of the shifted reference (offset-free tracking).
    pub(super) fn step_residual<V: Vehicle<NX, NU>>(
        &self,
        s: &Schedule<V, NX, NU>,
        j: usize,
        i: usize,
    ) -> SVector<f64, NX> {
        let at = (j + i).min(s.len() - 1);
        s.residual[at] + self.targets[i].dx - self.targets[i + 1].dx
    }

    /// The condensed QP of sample `j` (after [`Mpc::prepare`]): Hessian, gradient and the
    /// constraint matrix's values, as Clarabel and the active-set solver take them.
    pub(super) fn condense<V: Vehicle<NX, NU>>(&mut self, s: &Schedule<V, NX, NU>, j: usize) {
        let n = self.n;
        let last = s.len() - 1;
        let at = |i: usize| (j + i).min(last);
        // Gamma blocks.
        for l in 0..n {
            let mut g = s.b[at(l)];
            for i in l + 1..=n {
                let gi = self.gamma_index(i, l);
                self.gamma[gi] = g;
                if i < n {
                    g = s.a[at(i)] * g;
                }
            }
        }
        let e_free = &self.e_free;
        // Backward recursions: M_i (cost-to-go of e_i) and lambda_i = M-weighted free response.
        let p_term = s.p[at(n)];
        // The recursions' vectors are kept between samples (no allocation per sample).
        let Recursion {
            mut m,
            mut lambda,
            mut mb,
        } = std::mem::take(&mut self.recursion);
        m.resize(n + 1, SMatrix::zeros());
        lambda.resize(n + 1, SVector::zeros());
        m[n] = p_term;
        lambda[n] = p_term * e_free[n];
        for i in (1..n).rev() {
            m[i] = s.q + s.a[at(i)].transpose() * m[i + 1] * s.a[at(i)];
            lambda[i] = s.q * e_free[i] + s.a[at(i)].transpose() * lambda[i + 1];
        }
        // Hessian (upper triangle, column-major) and gradient of 0.5 du' P du + q' du.
        let nv = NU * n;
        self.p_values.clear();
        mb.clear();
        mb.extend((0..n).map(|mm| m[mm + 1] * s.b[at(mm)]));
        for col in 0..nv {
            let (mcol, ccol) = (col / NU, col % NU);
            for row in 0..=col {
                let (l, crow) = (row / NU, row % NU);
                // H_{l, mcol} with l <= mcol: Gamma_{mcol+1, l}' M_{mcol+1} B_mcol.
                let g = &self.gamma[self.gamma_index(mcol + 1, l)];
                let mut v = 0.0;
                for k in 0..NX {
                    v += g[(k, crow)] * mb[mcol][(k, ccol)];
                }
                if l == mcol && crow == ccol {
                    v += s.r[(crow, crow)];
                }
                self.p_values.push(2.0 * v);
            }
        }
        self.q.clear();
        for l in 0..n {
            let g = s.b[at(l)].transpose() * lambda[l + 1];
            self.q.extend(g.iter().map(|v| 2.0 * v));
        }
        self.recursion = Recursion { m, lambda, mb };
        let constrained = std::mem::take(&mut self.constrained);
        self.q.extend(std::iter::repeat_n(
            s.settings.obstacle_penalty,
            constrained.len(),
        ));
        // A in CSC order: column v has its +1 and -1 bound rows, then pitch rows i > l, then
        // obstacle rows i > l; a slack column its obstacle rows, then its own bound row.
        let set = &s.settings;
        self.a_values.clear();
        for col in 0..nv {
            let (l, c) = (col / NU, col % NU);
            self.a_values.push(1.0);
            self.a_values.push(-1.0);
            if set.phi_q_max.is_some() {
                for i in l + 1..=n {
                    let g = self.gamma[self.gamma_index(i, l)][(V::PITCH, c)];
                    self.a_values.push(g);
                    self.a_values.push(-g);
                }
            }
            for (&i, &m) in constrained
                .iter()
                .zip(&self.row_samples)
                .filter(|(&i, _)| i > l)
            {
                let rows = &s.obstacles[m];
                let gamma = self.gamma[self.gamma_index(i, l)].column(c);
                for k in 0..ROWS_PER_STEP {
                    self.a_values
                        .push(rows.get(k).map_or(0.0, |row| row.gradient.dot(&gamma)));
                }
            }
        }
        for _ in &constrained {
            self.a_values
                .extend(std::iter::repeat_n(-1.0, ROWS_PER_STEP + 1));
        }
        self.constrained = constrained;
    }

    /// Where each kind of row starts in `A x <= b`.
    pub(super) fn layout<V: Vehicle<NX, NU>>(&self, s: &Schedule<V, NX, NU>) -> Layout {
        let n = self.n;
        let nu = NU * n;
        let pitch = s.settings.phi_q_max.is_some();
        let obstacle = 2 * nu + if pitch { 2 * n } else { 0 };
        let slack = obstacle + ROWS_PER_STEP * self.constrained.len();
        Layout {
            pitch: pitch.then_some(2 * nu),
            obstacle,
            slack,
            rows: slack + self.constrained.len(),
        }
    }

    /// The CSC pattern (column pointers, row indices) of `A`, in the order of
    /// [`Mpc::condense`]'s values.
    pub(super) fn constraint_pattern<V: Vehicle<NX, NU>>(
        &self,
        s: &Schedule<V, NX, NU>,
    ) -> (Vec<usize>, Vec<usize>) {
        let n = self.n;
        let nu = NU * n;
        let layout = self.layout(s);
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        for col in 0..nu {
            let l = col / NU;
            rowval.push(col);
            rowval.push(nu + col);
            if let Some(pitch) = layout.pitch {
                for i in l + 1..=n {
                    rowval.push(pitch + 2 * (i - 1));
                    rowval.push(pitch + 2 * (i - 1) + 1);
                }
            }
            for (q, _) in self.constrained.iter().enumerate().filter(|(_, &i)| i > l) {
                rowval.extend((0..ROWS_PER_STEP).map(|k| layout.obstacle + ROWS_PER_STEP * q + k));
            }
            colptr.push(rowval.len());
        }
        for q in 0..self.constrained.len() {
            rowval.extend((0..ROWS_PER_STEP).map(|k| layout.obstacle + ROWS_PER_STEP * q + k));
            rowval.push(layout.slack + q);
            colptr.push(rowval.len());
        }
        (colptr, rowval)
    }
}

/// The condensing recursions' `M_i` (cost-to-go of `e_i`), `lambda_i` (the `M`-weighted free
/// response) and `M_{i+1} B_i`.
pub(super) struct Recursion<const NX: usize, const NU: usize> {
    m: Vec<SMatrix<f64, NX, NX>>,
    lambda: Vec<SVector<f64, NX>>,
    mb: Vec<SMatrix<f64, NX, NU>>,
}

impl<const NX: usize, const NU: usize> Default for Recursion<NX, NU> {
    fn default() -> Self {
        Self {
            m: Vec::new(),
            lambda: Vec::new(),
            mb: Vec::new(),
        }
    }
}
