//! The OBCA nonlinear program (paper eq. 6 with `shared/physics.md`) and its exact
//! derivatives.
//!
//! Variables, in this order: the time step `h`; the states `x_0 .. x_N`; the inputs
//! `u_0 .. u_{N-1}` (held over each interval); then, for every collision site, body and
//! obstacle, the dual pair `(lambda, mu)`.
//!
//! Constraints, in this order:
//! - dynamics `x_{k+1} - Phi(x_k, u_k, h) = 0`, where `Phi` is one classic 4th-order
//!   Runge-Kutta step of the taut model (local error `O(h^5)`);
//! - for a cable, the tension at the start, the middle (mean state) and the end of each
//!   interval under its input, `T >= T_min`, so that the taut model stays valid;
//! - the quadrotor position inside the world box at every interior knot;
//! - OBCA, for every site, body and obstacle: `-g'mu + (A t - b)'lambda >= d_min`,
//!   `G'mu + R' A' lambda = 0` (two rows) and `||A' lambda||^2 <= 1`.
//!
//! Sites are the interior knots and, optionally, the midpoints of the intervals (the mean of
//! the two knot states), which keeps fast bodies from cutting corners between knots.
//! Start and goal are fixed through equal variable bounds; input, angle and load-position
//! bounds are variable bounds. The cost is `q1 T + q2 T^2 + sum (u_k - u_hover)' R (u_k - u_hover)`
//! with `T = N h`.
//!
//! Derivatives are exact: the RK4 step and the tension by automatic differentiation
//! (`num-dual`) of the same equations the simulation uses, the OBCA rows by hand.

// Index loops mirror the formulas, which index several arrays in step.
#![allow(clippy::needless_range_loop)]

use std::collections::HashMap;

use nalgebra::{Const, SVector};
use num_dual::{Dual2Vec, DualNum, DualVec};
use quadload_physics::taut::{self, idx};
use quadload_physics::{rk4, Input, Params, State};

use quadload_ipopt::Problem;

pub const NX: usize = 8;
pub const NU: usize = 2;
/// Local variables of one interval: `x_k`, `u_k`, `h`.
const NW: usize = NX + NU + 1;
/// Interval variables (indices into `(x_k, u_k, h)`) on which the RK4 step depends
/// nonlinearly: `phi_L, phi_Q, dphi_L, dphi_Q, F1, F2, h`.
const NONLINEAR: [usize; 7] = [
    idx::PHI_L,
    idx::PHI_Q,
    idx::DPHI_L,
    idx::DPHI_Q,
    NX,
    NX + 1,
    NW - 1,
];
const NR: usize = NONLINEAR.len();
/// Where in each interval the tension is bounded: the start, the mean of the two knot states
/// (the tension can dip between knots), and the end; as weights of `(x_k, x_{k+1})`.
pub const TENSION_POINTS: [(f64, f64); 3] = [(1.0, 0.0), (0.5, 0.5), (0.0, 1.0)];

/// Which body a collision box is attached to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyKind {
    /// Centred at the quadrotor, rotated by `phi_Q`.
    Quadrotor,
    /// Centred at the load, rotated by `phi_L`.
    Load,
}

/// A body box `{y : G y <= g}` in its own frame.
#[derive(Clone, Debug)]
pub struct BodySpec {
    pub kind: BodyKind,
    pub g_matrix: [[f64; 2]; 4],
    pub g_vector: [f64; 4],
}

/// An obstacle `{y : A y <= b}`.
#[derive(Clone, Debug)]
pub struct ObstacleSpec {
    pub a: Vec<[f64; 2]>,
    pub b: Vec<f64>,
}

/// Everything the NLP needs, independent of the scenario file format.
#[derive(Clone, Debug)]
pub struct NlpSpec {
    pub params: Params,
    pub n: usize,
    pub q1: f64,
    pub q2: f64,
    pub r: [[f64; 2]; 2],
    pub d_min: f64,
    pub h_min: f64,
    pub h_max: f64,
    pub f_min: f64,
    pub f_max: f64,
    pub phi_q_max: f64,
    pub dphi_q_max: f64,
    pub phi_l_max: Option<f64>,
    /// Minimum tension; `None` for a rod.
    pub t_min: Option<f64>,
    pub world_y: [f64; 2],
    pub world_z: [f64; 2],
    pub start: State,
    pub goal: State,
    pub bodies: Vec<BodySpec>,
    pub obstacles: Vec<ObstacleSpec>,
    /// Also impose the collision constraints at interval midpoints.
    pub midpoints: bool,
}

/// A point where the collision constraints hold: a weighted mean of one or two knots.
#[derive(Clone, Copy, Debug)]
struct Site {
    knots: [(usize, f64); 2],
}

/// One (site, body, obstacle) triple of OBCA constraints and its dual variables.
#[derive(Clone, Copy, Debug)]
struct ObcaBlock {
    site: usize,
    body: usize,
    obstacle: usize,
    lambda: usize,
    mu: usize,
    row: usize,
}

/// Index arithmetic of the variable vector.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    pub n: usize,
    pub x0: usize,
    pub u0: usize,
    pub duals0: usize,
    pub n_vars: usize,
}

impl Layout {
    pub const H: usize = 0;
    pub fn x(&self, k: usize, i: usize) -> usize {
        self.x0 + NX * k + i
    }
    pub fn u(&self, k: usize, j: usize) -> usize {
        self.u0 + NU * k + j
    }
    pub fn state(&self, z: &[f64], k: usize) -> State {
        State::from_column_slice(&z[self.x(k, 0)..self.x(k, 0) + NX])
    }
    pub fn input(&self, z: &[f64], k: usize) -> Input {
        Input::from_column_slice(&z[self.u(k, 0)..self.u(k, 0) + NU])
    }
}

/// `Phi(w)` with `w = (x, u, h)` packed as one vector.
fn rk4_packed<D: DualNum<Primitive = f64> + Copy>(p: &Params, w: &[D; NW]) -> [D; NX] {
    let x: [D; NX] = std::array::from_fn(|i| w[i]);
    let u = [w[NX], w[NX + 1]];
    rk4::step_generic(p, &x, &u, w[NW - 1])
}

/// Accumulates sparse entries into a fixed pattern, merging duplicates.
#[derive(Default)]
struct Pattern {
    entries: Vec<(usize, usize)>,
    index: HashMap<(usize, usize), usize>,
    /// For each emitted entry, in emission order, its slot.
    slots: Vec<usize>,
}

impl Pattern {
    fn push(&mut self, row: usize, col: usize) {
        let next = self.entries.len();
        let slot = *self.index.entry((row, col)).or_insert(next);
        if slot == next {
            self.entries.push((row, col));
        }
        self.slots.push(slot);
    }
}

/// The OBCA NLP of one scenario.
pub struct ObcaNlp {
    pub spec: NlpSpec,
    pub layout: Layout,
    sites: Vec<Site>,
    blocks: Vec<ObcaBlock>,
    pub rows: Rows,
    hover: Input,
    initial: Vec<f64>,
    jac: Pattern,
    hess: Pattern,
}

/// Row offsets of the constraint groups.
#[derive(Clone, Copy, Debug)]
pub struct Rows {
    pub dynamics: usize,
    pub tension: usize,
    pub n_tension: usize,
    pub world: usize,
    pub n_world: usize,
    pub obca: usize,
    pub n_obca: usize,
    pub m: usize,
}

impl ObcaNlp {
    /// Builds the NLP; `initial` is the warm start (length [`ObcaNlp::num_variables`], or
    /// shorter to be padded with zeros for the duals).
    pub fn new(spec: NlpSpec) -> Self {
        Self::with_blocks(spec, |_, _, _| true)
    }

    /// Like [`ObcaNlp::new`], with collision constraints only for the (site, body, obstacle)
    /// triples that `keep` accepts; a site is given as its knot weights.
    pub fn with_blocks(
        spec: NlpSpec,
        keep: impl Fn([(usize, f64); 2], usize, usize) -> bool,
    ) -> Self {
        let n = spec.n;
        let x0 = 1;
        let u0 = x0 + NX * (n + 1);
        let duals0 = u0 + NU * n;
        let mut sites: Vec<Site> = (1..n)
            .map(|k| Site {
                knots: [(k, 1.0), (k, 0.0)],
            })
            .collect();
        if spec.midpoints {
            sites.extend((0..n).map(|k| Site {
                knots: [(k, 0.5), (k + 1, 0.5)],
            }));
        }
        let n_dyn = NX * n;
        let n_tension = if spec.t_min.is_some() {
            TENSION_POINTS.len() * n
        } else {
            0
        };
        let n_world = 2 * (n - 1);
        let mut blocks = Vec::new();
        let mut var = duals0;
        let mut row = n_dyn + n_tension + n_world;
        for site in 0..sites.len() {
            for body in 0..spec.bodies.len() {
                for obstacle in 0..spec.obstacles.len() {
                    if !keep(sites[site].knots, body, obstacle) {
                        continue;
                    }
                    let n_lambda = spec.obstacles[obstacle].b.len();
                    blocks.push(ObcaBlock {
                        site,
                        body,
                        obstacle,
                        lambda: var,
                        mu: var + n_lambda,
                        row,
                    });
                    var += n_lambda + 4;
                    row += 4;
                }
            }
        }
        let rows = Rows {
            dynamics: 0,
            tension: n_dyn,
            n_tension,
            world: n_dyn + n_tension,
            n_world,
            obca: n_dyn + n_tension + n_world,
            n_obca: 4 * blocks.len(),
            m: row,
        };
        let layout = Layout {
            n,
            x0,
            u0,
            duals0,
            n_vars: var,
        };
        let hover = taut::hover_input(&spec.params);
        let mut nlp = Self {
            spec,
            layout,
            sites,
            blocks,
            rows,
            hover,
            initial: vec![0.0; var],
            jac: Pattern::default(),
            hess: Pattern::default(),
        };
        // The patterns do not depend on the point (no entry is skipped for its value).
        let z = nlp.initial.clone();
        let mut jac = Pattern::default();
        nlp.visit_jacobian(&z, &mut |r, c, _| jac.push(r, c));
        let lambda = vec![1.0; nlp.rows.m];
        let mut hess = Pattern::default();
        nlp.visit_hessian(&z, 1.0, &lambda, &mut |r, c, _| {
            hess.push(r.max(c), r.min(c))
        });
        nlp.jac = jac;
        nlp.hess = hess;
        nlp
    }

    pub fn set_initial_point(&mut self, z: Vec<f64>) {
        assert_eq!(
            z.len(),
            self.layout.n_vars,
            "initial point has the wrong length"
        );
        self.initial = z;
    }

    pub fn initial(&self) -> &[f64] {
        &self.initial
    }

    /// Number of (site, body, obstacle) blocks and their dual offsets, for warm starts and
    /// reports: `(site_state_weights, body, obstacle, lambda_index, mu_index)`.
    pub fn dual_blocks(
        &self,
    ) -> impl Iterator<Item = ([(usize, f64); 2], usize, usize, usize, usize)> + '_ {
        self.blocks
            .iter()
            .map(|b| (self.sites[b.site].knots, b.body, b.obstacle, b.lambda, b.mu))
    }

    fn site_state(&self, z: &[f64], site: &Site) -> State {
        let mut x = State::zeros();
        for &(k, w) in &site.knots {
            if w != 0.0 {
                x += self.layout.state(z, k) * w;
            }
        }
        x
    }

    /// Emits `(row, col, value)` for every Jacobian entry, in a fixed order.
    fn visit_jacobian(&self, z: &[f64], sink: &mut dyn FnMut(usize, usize, f64)) {
        let l = &self.layout;
        let p = &self.spec.params;
        let n = l.n;
        // Dynamics.
        for k in 0..n {
            let w = self.interval_vars(z, k);
            let cols = self.interval_cols(k);
            let (_, jac) = num_dual::jacobian(
                |v: SVector<DualVec<f64, Const<NW>>, NW>| {
                    let arr: [DualVec<f64, Const<NW>>; NW] = std::array::from_fn(|i| v[i]);
                    SVector::from(rk4_packed(p, &arr))
                },
                &SVector::from(w),
            );
            for i in 0..NX {
                let row = self.rows.dynamics + NX * k + i;
                sink(row, l.x(k + 1, i), 1.0);
                for (j, &c) in cols.iter().enumerate() {
                    sink(row, c, -jac[(i, j)]);
                }
            }
        }
        // Tension at the start, middle and end of each interval.
        if self.spec.t_min.is_some() {
            for k in 0..n {
                for (point, &(wa, wb)) in TENSION_POINTS.iter().enumerate() {
                    let row = self.rows.tension + TENSION_POINTS.len() * k + point;
                    let (_, grad) = self.tension_gradient(z, k, (wa, wb));
                    for (knot, w) in [(k, wa), (k + 1, wb)] {
                        if w != 0.0 {
                            for i in 0..NX {
                                sink(row, l.x(knot, i), w * grad[i]);
                            }
                        }
                    }
                    for j in 0..NU {
                        sink(row, l.u(k, j), grad[NX + j]);
                    }
                }
            }
        }
        // Quadrotor inside the world box.
        for k in 1..n {
            let phi = z[l.x(k, idx::PHI_L)];
            let row = self.rows.world + 2 * (k - 1);
            sink(row, l.x(k, idx::Y_L), 1.0);
            sink(row, l.x(k, idx::PHI_L), -p.l * phi.cos());
            sink(row + 1, l.x(k, idx::Z_L), 1.0);
            sink(row + 1, l.x(k, idx::PHI_L), -p.l * phi.sin());
        }
        // OBCA.
        for b in &self.blocks {
            let d = self.obca_local(z, b);
            let site = self.sites[b.site];
            for r in 0..4 {
                for &(k, w) in &site.knots {
                    if w == 0.0 {
                        continue;
                    }
                    for s in 0..4 {
                        sink(b.row + r, l.x(k, STATE_OF_LOCAL[s]), w * d.grad_state[r][s]);
                    }
                }
                for i in 0..d.n_lambda {
                    sink(b.row + r, b.lambda + i, d.grad_lambda[r][i]);
                }
                for j in 0..4 {
                    sink(b.row + r, b.mu + j, d.grad_mu[r][j]);
                }
            }
        }
    }

    /// Emits `(row, col, value)` (either triangle) of `obj_factor * Hess f + sum lambda_i Hess g_i`.
    fn visit_hessian(
        &self,
        z: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        sink: &mut dyn FnMut(usize, usize, f64),
    ) {
        let l = &self.layout;
        let p = &self.spec.params;
        let n = l.n;
        let sp = &self.spec;
        // Objective: q2 (N h)^2 and the input quadratic form.
        sink(
            Layout::H,
            Layout::H,
            obj_factor * 2.0 * sp.q2 * (n * n) as f64,
        );
        for k in 0..n {
            for a in 0..NU {
                for c in 0..=a {
                    sink(l.u(k, a), l.u(k, c), obj_factor * (sp.r[a][c] + sp.r[c][a]));
                }
            }
        }
        // Dynamics: -sum lambda_i Hess Phi_i. Positions enter Phi linearly and the
        // velocities dy_L, dz_L only through h dy_L and h dz_L, so the automatic
        // differentiation runs over the other seven variables and those two cross terms are
        // added by hand.
        for k in 0..n {
            let w = self.interval_vars(z, k);
            let cols = self.interval_cols(k);
            let weights: [f64; NX] =
                std::array::from_fn(|i| lambda[self.rows.dynamics + NX * k + i]);
            let reduced: [f64; NR] = std::array::from_fn(|i| w[NONLINEAR[i]]);
            let (_, _, hess) = num_dual::hessian(
                |v: SVector<Dual2Vec<f64, Const<NR>>, NR>| {
                    let full: [Dual2Vec<f64, Const<NR>>; NW] =
                        std::array::from_fn(|i| match NONLINEAR.iter().position(|&j| j == i) {
                            Some(r) => v[r],
                            None => Dual2Vec::from_re(w[i]),
                        });
                    let phi = rk4_packed(p, &full);
                    let mut s = Dual2Vec::from_re(0.0);
                    for i in 0..NX {
                        s -= phi[i] * weights[i];
                    }
                    s
                },
                &SVector::from(reduced),
            );
            for a in 0..NR {
                for c in 0..=a {
                    sink(cols[NONLINEAR[a]], cols[NONLINEAR[c]], hess[(a, c)]);
                }
            }
            // d2 Phi_0 / dh d(dy_L) = 1 and d2 Phi_1 / dh d(dz_L) = 1.
            sink(cols[idx::DY_L], cols[NW - 1], -weights[idx::Y_L]);
            sink(cols[idx::DZ_L], cols[NW - 1], -weights[idx::Z_L]);
        }
        // Tension: the local Hessian over (x, u) with x = wa x_k + wb x_{k+1}.
        if sp.t_min.is_some() {
            for k in 0..n {
                for (point, &(wa, wb)) in TENSION_POINTS.iter().enumerate() {
                    let weight = lambda[self.rows.tension + TENSION_POINTS.len() * k + point];
                    let hess = self.tension_hessian(z, k, (wa, wb));
                    // Each local variable as (global column, weight).
                    let mut locals: Vec<(usize, usize, f64)> = Vec::with_capacity(2 * NX + NU);
                    for (knot, w) in [(k, wa), (k + 1, wb)] {
                        if w != 0.0 {
                            locals.extend((0..NX).map(|i| (i, l.x(knot, i), w)));
                        }
                    }
                    locals.extend((0..NU).map(|j| (NX + j, l.u(k, j), 1.0)));
                    for &(a, ca, wa2) in &locals {
                        for &(c, cc, wc) in &locals {
                            if ca >= cc {
                                sink(ca, cc, weight * wa2 * wc * hess[(a, c)]);
                            }
                        }
                    }
                }
            }
        }
        // World box for the quadrotor: y_Q'' = l sin(phi_L), z_Q'' = -l cos(phi_L).
        for k in 1..n {
            let phi = z[l.x(k, idx::PHI_L)];
            let row = self.rows.world + 2 * (k - 1);
            let v = lambda[row] * p.l * phi.sin() - lambda[row + 1] * p.l * phi.cos();
            sink(l.x(k, idx::PHI_L), l.x(k, idx::PHI_L), v);
        }
        // OBCA.
        for b in &self.blocks {
            let d = self.obca_local(z, b);
            let site = self.sites[b.site];
            let mult: [f64; 4] = std::array::from_fn(|r| lambda[b.row + r]);
            // State-state.
            for &(ka, wa) in &site.knots {
                for &(kb, wb) in &site.knots {
                    if wa == 0.0 || wb == 0.0 {
                        continue;
                    }
                    for s in 0..4 {
                        for t in 0..4 {
                            let v: f64 = (0..4).map(|r| mult[r] * d.hess_state[r][s][t]).sum();
                            let (ra, cb) = (l.x(ka, STATE_OF_LOCAL[s]), l.x(kb, STATE_OF_LOCAL[t]));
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
                for s in 0..4 {
                    for i in 0..d.n_lambda {
                        let v: f64 = (0..4).map(|r| mult[r] * d.hess_state_lambda[r][s][i]).sum();
                        sink(b.lambda + i, l.x(k, STATE_OF_LOCAL[s]), w * v);
                    }
                }
            }
            // Lambda-lambda (from ||A' lambda||^2).
            for i in 0..d.n_lambda {
                for j in 0..=i {
                    sink(b.lambda + i, b.lambda + j, mult[3] * d.hess_lambda_c3[i][j]);
                }
            }
        }
    }

    fn interval_vars(&self, z: &[f64], k: usize) -> [f64; NW] {
        let cols = self.interval_cols(k);
        std::array::from_fn(|i| z[cols[i]])
    }

    fn interval_cols(&self, k: usize) -> [usize; NW] {
        let l = &self.layout;
        std::array::from_fn(|i| {
            if i < NX {
                l.x(k, i)
            } else if i < NX + NU {
                l.u(k, i - NX)
            } else {
                Layout::H
            }
        })
    }

    /// `(wa x_k + wb x_{k+1}, u_k)`.
    fn tension_vars(&self, z: &[f64], k: usize, (wa, wb): (f64, f64)) -> SVector<f64, { NX + NU }> {
        let l = &self.layout;
        SVector::from_fn(|i, _| {
            if i < NX {
                wa * z[l.x(k, i)] + wb * z[l.x(k + 1, i)]
            } else {
                z[l.u(k, i - NX)]
            }
        })
    }

    fn tension_gradient(
        &self,
        z: &[f64],
        k: usize,
        weights: (f64, f64),
    ) -> (f64, SVector<f64, { NX + NU }>) {
        let p = &self.spec.params;
        num_dual::gradient(
            |v: SVector<DualVec<f64, Const<{ NX + NU }>>, { NX + NU }>| {
                let x: [_; NX] = std::array::from_fn(|i| v[i]);
                taut::tension_generic(p, &x, &[v[NX], v[NX + 1]])
            },
            &self.tension_vars(z, k, weights),
        )
    }

    fn tension_hessian(
        &self,
        z: &[f64],
        k: usize,
        weights: (f64, f64),
    ) -> nalgebra::SMatrix<f64, { NX + NU }, { NX + NU }> {
        let p = &self.spec.params;
        let (_, _, h) = num_dual::hessian(
            |v: SVector<Dual2Vec<f64, Const<{ NX + NU }>>, { NX + NU }>| {
                let x: [_; NX] = std::array::from_fn(|i| v[i]);
                taut::tension_generic(p, &x, &[v[NX], v[NX + 1]])
            },
            &self.tension_vars(z, k, weights),
        );
        h
    }

    /// The four OBCA rows of a block and their derivatives in local coordinates
    /// `s = (y_L, z_L, phi_L, phi_Q)`, `lambda`, `mu`.
    fn obca_local(&self, z: &[f64], b: &ObcaBlock) -> ObcaLocal {
        let x = self.site_state(z, &self.sites[b.site]);
        let body = &self.spec.bodies[b.body];
        let obs = &self.spec.obstacles[b.obstacle];
        let n_lambda = obs.b.len();
        let lam = &z[b.lambda..b.lambda + n_lambda];
        let mu = &z[b.mu..b.mu + 4];
        let p = &self.spec.params;
        let (yl, zl, phil) = (x[idx::Y_L], x[idx::Z_L], x[idx::PHI_L]);
        // Translation t(s), its first and second derivatives, and the rotation angle.
        let (t, dt, ddt_phil, theta_local) = match body.kind {
            BodyKind::Quadrotor => (
                [yl - p.l * phil.sin(), zl + p.l * phil.cos()],
                [
                    [1.0, 0.0],
                    [0.0, 1.0],
                    [-p.l * phil.cos(), -p.l * phil.sin()],
                    [0.0, 0.0],
                ],
                [p.l * phil.sin(), -p.l * phil.cos()],
                3usize,
            ),
            BodyKind::Load => (
                [yl, zl],
                [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0]],
                [0.0, 0.0],
                2usize,
            ),
        };
        let theta = x[STATE_OF_LOCAL[theta_local]];
        let (st, ct) = theta.sin_cos();
        let w = obs.a.iter().zip(lam).fold([0.0, 0.0], |acc, (a, li)| {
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
                .map(|i| lam[i] * (dot(obs.a[i], t) - obs.b[i]))
                .sum::<f64>();
        for s in 0..4 {
            d.grad_state[0][s] = dot(w, dt[s]);
        }
        d.hess_state[0][2][2] = dot(w, ddt_phil);
        for i in 0..n_lambda {
            d.grad_lambda[0][i] = dot(obs.a[i], t) - obs.b[i];
            for s in 0..4 {
                d.hess_state_lambda[0][s][i] = dot(obs.a[i], dt[s]);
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
                d.grad_lambda[1 + r][i] = rt(obs.a[i])[r];
                d.hess_state_lambda[1 + r][theta_local][i] = drt(obs.a[i])[r];
            }
            for j in 0..4 {
                d.grad_mu[1 + r][j] = g[j][r];
            }
        }
        // c3 = ||A' lambda||^2
        d.value[3] = dot(w, w);
        for i in 0..n_lambda {
            d.grad_lambda[3][i] = 2.0 * dot(obs.a[i], w);
            for j in 0..n_lambda {
                d.hess_lambda_c3[i][j] = 2.0 * dot(obs.a[i], obs.a[j]);
            }
        }
        d
    }

    /// Values of the OBCA rows of every block (for tests and reports).
    pub fn constraint_values(&self, z: &[f64]) -> Vec<f64> {
        let mut g = vec![0.0; self.rows.m];
        self.constraints(z, &mut g);
        g
    }
}

/// Map from local OBCA state coordinates to state indices.
const STATE_OF_LOCAL: [usize; 4] = [idx::Y_L, idx::Z_L, idx::PHI_L, idx::PHI_Q];

struct ObcaLocal {
    n_lambda: usize,
    value: [f64; 4],
    grad_state: [[f64; 4]; 4],
    grad_lambda: [Vec<f64>; 4],
    grad_mu: [[f64; 4]; 4],
    hess_state: [[[f64; 4]; 4]; 4],
    hess_state_lambda: [[Vec<f64>; 4]; 4],
    hess_lambda_c3: Vec<Vec<f64>>,
}

impl ObcaLocal {
    fn new(n_lambda: usize) -> Self {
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

impl Problem for ObcaNlp {
    fn num_variables(&self) -> usize {
        self.layout.n_vars
    }

    fn num_constraints(&self) -> usize {
        self.rows.m
    }

    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
        let sp = &self.spec;
        let l = &self.layout;
        xl.fill(f64::NEG_INFINITY);
        xu.fill(f64::INFINITY);
        xl[Layout::H] = sp.h_min;
        xu[Layout::H] = sp.h_max;
        for k in 0..=l.n {
            let i = |s| l.x(k, s);
            xl[i(idx::Y_L)] = sp.world_y[0];
            xu[i(idx::Y_L)] = sp.world_y[1];
            xl[i(idx::Z_L)] = sp.world_z[0];
            xu[i(idx::Z_L)] = sp.world_z[1];
            xl[i(idx::PHI_Q)] = -sp.phi_q_max;
            xu[i(idx::PHI_Q)] = sp.phi_q_max;
            xl[i(idx::DPHI_Q)] = -sp.dphi_q_max;
            xu[i(idx::DPHI_Q)] = sp.dphi_q_max;
            if let Some(m) = sp.phi_l_max {
                xl[i(idx::PHI_L)] = -m;
                xu[i(idx::PHI_L)] = m;
            }
        }
        for (k, x) in [(0, &sp.start), (l.n, &sp.goal)] {
            for s in 0..NX {
                xl[l.x(k, s)] = x[s];
                xu[l.x(k, s)] = x[s];
            }
        }
        for k in 0..l.n {
            for j in 0..NU {
                xl[l.u(k, j)] = sp.f_min;
                xu[l.u(k, j)] = sp.f_max;
            }
        }
        for v in l.duals0..l.n_vars {
            xl[v] = 0.0;
        }
        gl.fill(0.0);
        gu.fill(0.0);
        if let Some(t_min) = sp.t_min {
            for r in 0..self.rows.n_tension {
                gl[self.rows.tension + r] = t_min;
                gu[self.rows.tension + r] = f64::INFINITY;
            }
        }
        for k in 0..self.rows.n_world / 2 {
            let r = self.rows.world + 2 * k;
            gl[r] = sp.world_y[0];
            gu[r] = sp.world_y[1];
            gl[r + 1] = sp.world_z[0];
            gu[r + 1] = sp.world_z[1];
        }
        for b in &self.blocks {
            gl[b.row] = sp.d_min;
            gu[b.row] = f64::INFINITY;
            gl[b.row + 3] = f64::NEG_INFINITY;
            gu[b.row + 3] = 1.0;
        }
    }

    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.initial);
    }

    fn objective(&self, z: &[f64]) -> f64 {
        let sp = &self.spec;
        let t = sp.n as f64 * z[Layout::H];
        let mut f = sp.q1 * t + sp.q2 * t * t;
        for k in 0..self.layout.n {
            let du = self.layout.input(z, k) - self.hover;
            for a in 0..NU {
                for c in 0..NU {
                    f += du[a] * sp.r[a][c] * du[c];
                }
            }
        }
        f
    }

    fn gradient(&self, z: &[f64], grad: &mut [f64]) {
        let sp = &self.spec;
        grad.fill(0.0);
        let n = sp.n as f64;
        grad[Layout::H] = sp.q1 * n + 2.0 * sp.q2 * n * n * z[Layout::H];
        for k in 0..self.layout.n {
            let du = self.layout.input(z, k) - self.hover;
            for a in 0..NU {
                grad[self.layout.u(k, a)] =
                    (0..NU).map(|c| (sp.r[a][c] + sp.r[c][a]) * du[c]).sum();
            }
        }
    }

    fn constraints(&self, z: &[f64], g: &mut [f64]) {
        let l = &self.layout;
        let p = &self.spec.params;
        for k in 0..l.n {
            let phi = rk4_packed(p, &self.interval_vars(z, k));
            for i in 0..NX {
                g[self.rows.dynamics + NX * k + i] = z[l.x(k + 1, i)] - phi[i];
            }
        }
        if self.spec.t_min.is_some() {
            for k in 0..l.n {
                let u = l.input(z, k);
                let (xa, xb) = (l.state(z, k), l.state(z, k + 1));
                for (point, &(wa, wb)) in TENSION_POINTS.iter().enumerate() {
                    g[self.rows.tension + TENSION_POINTS.len() * k + point] =
                        taut::tension(p, &(xa * wa + xb * wb), &u);
                }
            }
        }
        for k in 1..l.n {
            let q = taut::quad_position(p, &l.state(z, k));
            g[self.rows.world + 2 * (k - 1)] = q[0];
            g[self.rows.world + 2 * (k - 1) + 1] = q[1];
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
        values.fill(0.0);
        let mut i = 0;
        let slots = &self.jac.slots;
        self.visit_jacobian(z, &mut |_, _, v| {
            values[slots[i]] += v;
            i += 1;
        });
    }

    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hess.entries.clone()
    }

    fn hessian_values(&self, z: &[f64], obj_factor: f64, lambda: &[f64], values: &mut [f64]) {
        values.fill(0.0);
        let mut i = 0;
        let slots = &self.hess.slots;
        self.visit_hessian(z, obj_factor, lambda, &mut |_, _, v| {
            values[slots[i]] += v;
            i += 1;
        });
    }
}

/// Centre and rotation angle of a body box at state `x` (the pose the OBCA rows use).
pub fn body_pose(kind: BodyKind, p: &Params, x: &State) -> ([f64; 2], f64) {
    match kind {
        BodyKind::Quadrotor => {
            let q = taut::quad_position(p, x);
            ([q[0], q[1]], x[idx::PHI_Q])
        }
        BodyKind::Load => ([x[idx::Y_L], x[idx::Z_L]], x[idx::PHI_L]),
    }
}
