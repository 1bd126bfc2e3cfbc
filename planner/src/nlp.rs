//! The OBCA nonlinear program (paper eq. 6 with `shared/physics.md`) and its exact
//! derivatives.
//!
//! Variables, in this order: the time step `h`; the states `x_0 .. x_N`; the inputs
//! `u_0 .. u_{N-1}` (held over each interval); then, for every collision site, body and
//! obstacle, the dual pair `(lambda, mu)`.
//!
//! Constraints, in this order:
//! - dynamics `x_{k+1} - Phi(x_k, u_k, h) = 0`, where `Phi` is [`SUBSTEPS`] classic
//!   4th-order Runge-Kutta steps of `h / SUBSTEPS` of the taut model;
//! - path rows of every interval, at the substep states of `Phi` (see `dynamics`): for a
//!   cable the tension `T >= T_min` at every substep state (the knots included); the pitch's
//!   Bezier control points within `+-phi_Q_max`, which bounds the pitch everywhere between
//!   knots (the pitch is a quadratic in time over an interval);
//! - every corner of the quadrotor's and the load's boxes inside the world box at every
//!   interior knot (the link's corners lie inside those two boxes unless the link is wider
//!   than a box; then its corners get rows as well);
//! - OBCA, for every site, body (quadrotor, load, link) and obstacle:
//!   `-g'mu + (A t - b)'lambda >= d_min`, `G'mu + R' A' lambda = 0` (two rows) and
//!   `||A' lambda||^2 <= 1`.
//!
//! Sites are the interior knots and, optionally ([`NlpSpec::midpoints`]), two points inside
//! every interval ([`BETWEEN_KNOT_SITES`]: 1/3 and 2/3 of the way, the weighted means of the
//! two knot states), which keeps fast bodies from cutting corners between knots.
//! Start and goal are fixed through equal variable bounds; input, angle and load-position
//! bounds are variable bounds. The cost is `q1 T + q2 T^2 + sum (u_k - u_hover)' R (u_k - u_hover)`
//! with `T = N h`.
//!
//! Derivatives are exact: the substeps, the path rows and the world-box corners by automatic
//! differentiation (`num-dual`) of the same equations the simulation uses, the OBCA rows by
//! hand.

// Index loops mirror the formulas, which index several arrays in step.
#![allow(clippy::needless_range_loop)]

mod dynamics;
mod layout;
mod obca;
mod pattern;
mod problem;
mod spec;

use std::collections::HashSet;

use nalgebra::{Const, SVector};
use num_dual::{Dual2Vec, DualNum, DualVec};
use quadload_physics::bodies;
use quadload_physics::taut::{self, idx};
use quadload_physics::{Input, State};

use dynamics::{interval_packed, NONLINEAR, NR, NW, N_PATH, N_TENSION};
pub use layout::{Layout, Rows};
use layout::{ObcaBlock, Site, WorldKnot};
use obca::{ObcaLocal, STATE_OF_LOCAL};
use pattern::Pattern;
pub use spec::{body_pose, BodyKind, BodySpec, NlpSpec, ObstacleSpec, NU, NX, SUBSTEPS};

/// Upper bound on the world-box rows of one knot (8 per body, at most three bodies).
const MAX_WORLD_ROWS: usize = 24;

/// Where in each interval (fraction of `h`) the collision sites between knots sit, as the
/// weighted mean of the two knot states.
pub const BETWEEN_KNOT_SITES: [f64; 2] = [1.0 / 3.0, 2.0 / 3.0];

/// The first path row (of [`N_PATH`]) the NLP keeps: the tension rows only for a cable.
fn path_first(spec: &NlpSpec) -> usize {
    if spec.t_min.is_some() {
        0
    } else {
        N_TENSION
    }
}

/// The interval variables `w` with the [`NONLINEAR`] ones taken from `v` (in that order) and
/// the others constant.
fn with_nonlinear<D: DualNum<Primitive = f64> + Copy>(
    w: &[f64; NW],
    v: &SVector<D, NR>,
) -> [D; NW] {
    let mut full: [D; NW] = std::array::from_fn(|i| D::from(w[i]));
    for (r, &i) in NONLINEAR.iter().enumerate() {
        full[i] = v[r];
    }
    full
}

/// The OBCA NLP of one scenario.
pub struct ObcaNlp {
    pub spec: NlpSpec,
    pub layout: Layout,
    sites: Vec<Site>,
    blocks: Vec<ObcaBlock>,
    pub rows: Rows,
    hover: Input,
    /// The knots whose box corners are kept inside the world box, each with its bodies.
    world: Vec<WorldKnot>,
    initial: Vec<f64>,
    jac: Pattern,
    hess: Pattern,
}

impl ObcaNlp {
    /// Builds the NLP; `initial` is the warm start (length [`ObcaNlp::num_variables`], or
    /// shorter to be padded with zeros for the duals).
    pub fn new(spec: NlpSpec) -> Self {
        Self::with_blocks(spec, |_, _, _| true, |_, _| true)
    }

    /// Like [`ObcaNlp::new`], with collision constraints only for the (site, body, obstacle)
    /// triples that `keep` accepts (a site is given as its knot weights), and world-box rows
    /// only for the (interior knot, body) pairs that `keep_world` accepts.
    pub fn with_blocks(
        spec: NlpSpec,
        keep: impl Fn([(usize, f64); 2], usize, usize) -> bool,
        keep_world: impl Fn(usize, usize) -> bool,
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
            for &w in &BETWEEN_KNOT_SITES {
                sites.extend((0..n).map(|k| Site {
                    knots: [(k, 1.0 - w), (k + 1, w)],
                }));
            }
        }
        let n_dyn = NX * n;
        let n_path = n * (N_PATH - path_first(&spec));
        // The link's corners are inside the union of the two other boxes when it is no
        // wider than either (its ends are the two box centres).
        let half_width =
            |body: &BodySpec| body.g_vector.iter().copied().fold(f64::INFINITY, f64::min);
        let narrowest = spec
            .bodies
            .iter()
            .filter(|b| b.kind != BodyKind::Link)
            .map(half_width)
            .fold(f64::INFINITY, f64::min);
        let world_bodies: Vec<usize> = (0..spec.bodies.len())
            .filter(|&b| {
                let body = &spec.bodies[b];
                body.kind != BodyKind::Link || half_width(body) > narrowest
            })
            .collect();
        let mut world = Vec::new();
        let mut n_world = 0;
        for knot in 1..n {
            let bodies: Vec<usize> = world_bodies
                .iter()
                .copied()
                .filter(|&b| keep_world(knot, b))
                .collect();
            if !bodies.is_empty() {
                let rows = 8 * bodies.len();
                world.push(WorldKnot {
                    knot,
                    bodies,
                    row: n_dyn + n_path + n_world,
                });
                n_world += rows;
            }
        }
        let mut blocks = Vec::new();
        let mut var = duals0;
        let mut row = n_dyn + n_path + n_world;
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
            path: n_dyn,
            n_path,
            world: n_dyn + n_path,
            n_world,
            obca: n_dyn + n_path + n_world,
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
            world,
            initial: vec![0.0; var],
            jac: Pattern::default(),
            hess: Pattern::default(),
        };
        // The patterns keep the entries that are nonzero at generic points (see `pattern`).
        let mut jac_nonzero = HashSet::new();
        let mut hess_nonzero = HashSet::new();
        for seed in 0..pattern::GENERIC_POINTS {
            let z = pattern::generic_point(nlp.layout.n_vars, 2 * seed);
            let lambda = pattern::generic_point(nlp.rows.m, 2 * seed + 1);
            nlp.visit_jacobian(&z, &mut |r, c, v| {
                if v != 0.0 {
                    jac_nonzero.insert((r, c));
                }
            });
            nlp.visit_hessian(&z, 1.0, &lambda, &mut |r, c, v| {
                if v != 0.0 {
                    hess_nonzero.insert((r.max(c), r.min(c)));
                }
            });
        }
        let z = nlp.initial.clone();
        let lambda = vec![1.0; nlp.rows.m];
        let jac = Pattern::build(&jac_nonzero, |sink| {
            nlp.visit_jacobian(&z, &mut |r, c, _| sink(r, c))
        });
        let hess = Pattern::build(&hess_nonzero, |sink| {
            nlp.visit_hessian(&z, 1.0, &lambda, &mut |r, c, _| sink(r.max(c), r.min(c)))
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
        self.blocks.iter().map(|block| {
            (
                self.sites[block.site].knots,
                block.body,
                block.obstacle,
                block.lambda,
                block.mu,
            )
        })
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
        let layout = &self.layout;
        let params = &self.spec.params;
        let n = layout.n;
        // Dynamics and path rows.
        let first = path_first(&self.spec);
        let per = N_PATH - first;
        for k in 0..n {
            let w = self.interval_vars(z, k);
            let cols = self.interval_cols(k);
            // Positions and the velocities dy_L, dz_L enter Phi linearly (see the Hessian
            // below) and the path rows not at all: the automatic differentiation runs over
            // the other seven variables, and those entries are added by hand.
            let reduced: [f64; NR] = std::array::from_fn(|i| w[NONLINEAR[i]]);
            let (_, jac) = num_dual::jacobian(
                |v: SVector<DualVec<f64, Const<NR>>, NR>| {
                    let (phi, path) = interval_packed(params, &with_nonlinear(&w, &v));
                    SVector::<_, { NX + N_PATH }>::from_fn(|i, _| {
                        if i < NX {
                            phi[i]
                        } else {
                            path[i - NX]
                        }
                    })
                },
                &SVector::from(reduced),
            );
            let h = w[NW - 1];
            for i in 0..NX {
                let row = self.rows.dynamics + NX * k + i;
                sink(row, layout.x(k + 1, i), 1.0);
                for (r, &j) in NONLINEAR.iter().enumerate() {
                    sink(row, cols[j], -jac[(i, r)]);
                }
                match i {
                    idx::Y_L | idx::Z_L | idx::DY_L | idx::DZ_L => sink(row, cols[i], -1.0),
                    _ => {}
                }
                match i {
                    idx::Y_L => sink(row, cols[idx::DY_L], -h),
                    idx::Z_L => sink(row, cols[idx::DZ_L], -h),
                    _ => {}
                }
            }
            for r in 0..per {
                let row = self.rows.path + per * k + r;
                for (a, &j) in NONLINEAR.iter().enumerate() {
                    sink(row, cols[j], jac[(NX + first + r, a)]);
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
                for (a, &state) in STATE_OF_LOCAL.iter().enumerate() {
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
                    for s in 0..4 {
                        sink(
                            block.row + r,
                            layout.x(k, STATE_OF_LOCAL[s]),
                            w * d.grad_state[r][s],
                        );
                    }
                }
                for i in 0..d.n_lambda {
                    sink(block.row + r, block.lambda + i, d.grad_lambda[r][i]);
                }
                for j in 0..4 {
                    sink(block.row + r, block.mu + j, d.grad_mu[r][j]);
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
        let layout = &self.layout;
        let params = &self.spec.params;
        let n = layout.n;
        let spec = &self.spec;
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
        // `-sum lambda_i Phi_i + sum lambda_r path_r`. Positions enter Phi linearly and the
        // velocities dy_L, dz_L only through h dy_L and h dz_L (the path rows not at all), so
        // the automatic differentiation runs over the other seven variables and those two
        // cross terms are added by hand.
        let first = path_first(spec);
        let per = N_PATH - first;
        for k in 0..n {
            let w = self.interval_vars(z, k);
            let cols = self.interval_cols(k);
            let weights: [f64; NX] =
                std::array::from_fn(|i| lambda[self.rows.dynamics + NX * k + i]);
            let path_weights: [f64; N_PATH] = std::array::from_fn(|i| {
                if i < first {
                    0.0
                } else {
                    lambda[self.rows.path + per * k + i - first]
                }
            });
            let reduced: [f64; NR] = std::array::from_fn(|i| w[NONLINEAR[i]]);
            let (_, _, hess) = num_dual::hessian(
                |v: SVector<Dual2Vec<f64, Const<NR>>, NR>| {
                    let (phi, path) = interval_packed(params, &with_nonlinear(&w, &v));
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
                    sink(cols[NONLINEAR[a]], cols[NONLINEAR[c]], hess[(a, c)]);
                }
            }
            // d2 Phi_0 / dh d(dy_L) = 1 and d2 Phi_1 / dh d(dz_L) = 1.
            sink(cols[idx::DY_L], cols[NW - 1], -weights[idx::Y_L]);
            sink(cols[idx::DZ_L], cols[NW - 1], -weights[idx::Z_L]);
        }
        // Box corners inside the world box: the Hessian of the weighted corner coordinates
        // over the knot's (y_L, z_L, phi_L, phi_Q).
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
            for a in 0..4 {
                for c in 0..4 {
                    let (ca, cc) = (
                        layout.x(k, STATE_OF_LOCAL[a]),
                        layout.x(k, STATE_OF_LOCAL[c]),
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
                    for s in 0..4 {
                        for t in 0..4 {
                            let v: f64 = (0..4).map(|r| mult[r] * d.hess_state[r][s][t]).sum();
                            let (ra, cb) = (
                                layout.x(ka, STATE_OF_LOCAL[s]),
                                layout.x(kb, STATE_OF_LOCAL[t]),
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
                for s in 0..4 {
                    for i in 0..d.n_lambda {
                        let v: f64 = (0..4).map(|r| mult[r] * d.hess_state_lambda[r][s][i]).sum();
                        sink(block.lambda + i, layout.x(k, STATE_OF_LOCAL[s]), w * v);
                    }
                }
            }
            // Lambda-lambda (from ||A' lambda||^2).
            for i in 0..d.n_lambda {
                for j in 0..=i {
                    sink(
                        block.lambda + i,
                        block.lambda + j,
                        mult[3] * d.hess_lambda_c3[i][j],
                    );
                }
            }
        }
    }

    fn interval_vars(&self, z: &[f64], k: usize) -> [f64; NW] {
        let cols = self.interval_cols(k);
        std::array::from_fn(|i| z[cols[i]])
    }

    fn interval_cols(&self, k: usize) -> [usize; NW] {
        let layout = &self.layout;
        std::array::from_fn(|i| {
            if i < NX {
                layout.x(k, i)
            } else if i < NX + NU {
                layout.u(k, i - NX)
            } else {
                Layout::H
            }
        })
    }

    /// `(y_L, z_L, phi_L, phi_Q)` at knot `k`.
    fn world_local(&self, z: &[f64], k: usize) -> [f64; 4] {
        std::array::from_fn(|a| z[self.layout.x(k, STATE_OF_LOCAL[a])])
    }

    /// The corner coordinates `(y, z)` of `bodies` at local state
    /// `s = (y_L, z_L, phi_L, phi_Q)`, in row order (8 rows per body).
    fn world_values<D: DualNum<Primitive = f64> + Copy>(
        &self,
        bodies: &[usize],
        s: &[D; 4],
    ) -> Vec<D> {
        let l = self.spec.params.l;
        let mut values = Vec::with_capacity(8 * bodies.len());
        for &b in bodies {
            let body = &self.spec.bodies[b];
            for v in bodies::world_vertices_generic(body.kind, &body.g_vector, l, s) {
                values.extend(v);
            }
        }
        values
    }

    /// The four OBCA rows of a block and their derivatives in local coordinates
    /// `s = (y_L, z_L, phi_L, phi_Q)`, `lambda`, `mu`.
    fn obca_local(&self, z: &[f64], block: &ObcaBlock) -> ObcaLocal {
        let x = self.site_state(z, &self.sites[block.site]);
        let body = &self.spec.bodies[block.body];
        let obstacle = &self.spec.obstacles[block.obstacle];
        let n_lambda = obstacle.b.len();
        let lam = &z[block.lambda..block.lambda + n_lambda];
        let mu = &z[block.mu..block.mu + 4];
        let params = &self.spec.params;
        let (yl, zl, phil) = (x[idx::Y_L], x[idx::Z_L], x[idx::PHI_L]);
        // Translation t(s) = (y_L - a sin phi_L, z_L + a cos phi_L), its first and second
        // derivatives, and the rotation angle.
        let (along, turns_with_quad) = body.kind.placement();
        let a = along * params.l;
        let (sl, cl) = phil.sin_cos();
        let t = [yl - a * sl, zl + a * cl];
        let dt = [[1.0, 0.0], [0.0, 1.0], [-a * cl, -a * sl], [0.0, 0.0]];
        let ddt_phil = [a * sl, -a * cl];
        let theta_local = if turns_with_quad { 3usize } else { 2 };
        let theta = x[STATE_OF_LOCAL[theta_local]];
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
        d.hess_state[0][2][2] = dot(w, ddt_phil);
        for i in 0..n_lambda {
            d.grad_lambda[0][i] = dot(obstacle.a[i], t) - obstacle.b[i];
            for s in 0..4 {
                d.hess_state_lambda[0][s][i] = dot(obstacle.a[i], dt[s]);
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
                d.grad_lambda[1 + r][i] = rt(obstacle.a[i])[r];
                d.hess_state_lambda[1 + r][theta_local][i] = drt(obstacle.a[i])[r];
            }
            for j in 0..4 {
                d.grad_mu[1 + r][j] = g[j][r];
            }
        }
        // c3 = ||A' lambda||^2
        d.value[3] = dot(w, w);
        for i in 0..n_lambda {
            d.grad_lambda[3][i] = 2.0 * dot(obstacle.a[i], w);
            for j in 0..n_lambda {
                d.hess_lambda_c3[i][j] = 2.0 * dot(obstacle.a[i], obstacle.a[j]);
            }
        }
        d
    }
}
