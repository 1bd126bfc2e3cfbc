//! The OBCA nonlinear program (paper eq. 6 with `shared/physics.md`) and its exact
//! derivatives, for any vehicle ([`PlannedVehicle`]).
//!
//! Variables, in this order: the time step `h`; the states `x_0 .. x_N`; the inputs
//! `u_0 .. u_{N-1}` (held over each interval); then, for every collision site, body and
//! obstacle, the dual pair `(lambda, mu)`.
//!
//! Constraints, in this order:
//! - dynamics `x_{k+1} - Phi(x_k, u_k, h) = 0`, where `Phi` is [`SUBSTEPS`] classic
//!   4th-order Runge-Kutta steps of `h / SUBSTEPS` of the vehicle (the taut model for the
//!   load vehicle);
//! - path rows of every interval, at the substep states of `Phi` (see `dynamics`): for a
//!   cable the tension `T >= T_min` at every substep state (the knots included); the pitch's
//!   Bezier control points within `+-phi_Q_max`, which bounds the pitch everywhere between
//!   knots (the pitch is a quadratic in time over an interval);
//! - every corner of every body's box inside the world box at every interior knot (the load
//!   vehicle's link's corners lie inside the two other boxes unless the link is wider than a
//!   box; then its corners get rows as well);
//! - OBCA, for every site, body of the vehicle ([`quadload_physics::vehicle::Vehicle::BODIES`])
//!   and obstacle (a point body has `g = 0`):
//!   `-g'mu + (A t - b)'lambda >= d_min`, `G'mu + R' A' lambda = 0` (two rows) and
//!   `||A' lambda||^2 <= 1`.
//!
//! Sites are the interior knots and, optionally ([`NlpSpec::midpoints`]), two points inside
//! every interval ([`BETWEEN_KNOT_SITES`]: 1/3 and 2/3 of the way, the weighted means of the
//! two knot states), which keeps fast bodies from cutting corners between knots.
//! Start and goal are fixed through equal variable bounds; input, pitch, pitch-rate, swing
//! and position bounds are variable bounds. The cost is `q1 T + q2 T^2 + sum (u_k - u_hover)' R (u_k - u_hover)`
//! with `T = N h`.
//!
//! Derivatives are exact: the substeps, the path rows and the world-box corners by automatic
//! differentiation (`num-dual`) of the same equations the simulation uses, over the
//! statically sized `NR` nonlinear interval variables ([`PlannedVehicle::NONLINEAR`]; the
//! linear position/velocity entries are added by hand), the OBCA rows by hand from the
//! vehicle's [`PlannedVehicle::local_pose`].

// Index loops mirror the formulas, which index several arrays in step.
#![allow(clippy::needless_range_loop)]

mod dynamics;
mod layout;
mod margins;
mod obca;
mod pattern;
mod problem;
mod spec;

use std::collections::HashSet;

use nalgebra::{Const, SVector, U1};
use num_dual::{Derivative, Dual2Vec, DualNum, DualVec};
use quadload_physics::Params;

use crate::vehicle::{check_layout, PlannedVehicle};
use dynamics::{interval, with_nonlinear, N_PATH, N_TENSION};
pub use layout::{Layout, Rows};
use layout::{ObcaBlock, Site, WorldKnot};
pub use margins::Margins;
use obca::ObcaLocal;
use pattern::Pattern;
pub use spec::{body_pose, BodyKind, BodySpec, NlpSpec, ObstacleSpec, NU, NX, SUBSTEPS};

/// Upper bound on the world-box rows of one knot (8 per body, at most three bodies).
const MAX_WORLD_ROWS: usize = 24;

/// Where in each interval (fraction of `h`) the collision sites between knots sit, as the
/// weighted mean of the two knot states.
pub const BETWEEN_KNOT_SITES: [f64; 2] = [1.0 / 3.0, 2.0 / 3.0];

/// The first path row (of [`N_PATH`]) the NLP keeps: the tension rows only for a cable.
fn path_first<V, const NX: usize, const NU: usize>(spec: &NlpSpec<V, NX, NU>) -> usize {
    if spec.t_min.is_some() {
        0
    } else {
        N_TENSION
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

/// The OBCA NLP of one scenario of vehicle `V` (`NR` its nonlinear interval variables).
pub struct ObcaNlp<V = Params, const NX: usize = 8, const NU: usize = 2, const NR: usize = 7> {
    pub spec: NlpSpec<V, NX, NU>,
    pub layout: Layout,
    sites: Vec<Site>,
    blocks: Vec<ObcaBlock>,
    pub rows: Rows,
    hover: SVector<f64, NU>,
    /// The knots whose box corners are kept inside the world box, each with its bodies.
    world: Vec<WorldKnot>,
    initial: Vec<f64>,
    /// Back-offs of the rows beyond the scenario's limits (the repair's).
    margins: Margins,
    /// A warm start of the multipliers `(z_lower, z_upper, lambda)`, if any.
    multipliers: Option<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    jac: Pattern,
    hess: Pattern,
}

impl<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>
    ObcaNlp<V, NX, NU, NR>
{
    /// The nonlinear variables and the position/velocity pairs cover the interval.
    const NR_CHECKED: usize = check_layout(NX, NU, NR);

    /// Builds the NLP; `initial` is the warm start (length [`ObcaNlp::num_variables`], or
    /// shorter to be padded with zeros for the duals).
    pub fn new(spec: NlpSpec<V, NX, NU>) -> Self {
        Self::with_blocks(spec, |_, _, _| true, |_, _| true)
    }

    /// Like [`ObcaNlp::new`], with collision constraints only for the (site, body, obstacle)
    /// triples that `keep` accepts (a site is given as its knot weights), and world-box rows
    /// only for the (interior knot, body) pairs that `keep_world` accepts.
    pub fn with_blocks(
        spec: NlpSpec<V, NX, NU>,
        keep: impl Fn([(usize, f64); 2], usize, usize) -> bool,
        keep_world: impl Fn(usize, usize) -> bool,
    ) -> Self {
        let _ = Self::NR_CHECKED;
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
            nx: NX,
            nu: NU,
            x0,
            u0,
            duals0,
            n_vars: var,
        };
        let hover = spec.params.hover_input();
        let mut nlp = Self {
            spec,
            layout,
            sites,
            blocks,
            rows,
            hover,
            world,
            initial: vec![0.0; var],
            margins: Margins::default(),
            multipliers: None,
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

    /// Backs the rows off the scenario's limits by `margins` (the bounds IPOPT sees; the
    /// sparsity patterns do not change).
    pub fn set_margins(&mut self, margins: Margins) {
        self.margins = margins;
    }

    pub fn margins(&self) -> &Margins {
        &self.margins
    }

    /// The intervals a site belongs to: both sides of a knot, the one it lies in otherwise.
    fn site_intervals(&self, site: &Site) -> ([usize; 2], usize) {
        let [(k, _), (_, w)] = site.knots;
        if w == 0.0 {
            ([k.saturating_sub(1), k.min(self.layout.n - 1)], 2)
        } else {
            ([k, k], 1)
        }
    }

    /// The least clearance block `block` keeps: `d_min` and its margin.
    fn block_clearance(&self, block: &ObcaBlock) -> f64 {
        let (intervals, count) = self.site_intervals(&self.sites[block.site]);
        self.spec.d_min
            + self
                .margins
                .clearance_extra(&intervals[..count], block.body, block.obstacle)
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

    /// Every OBCA block by its [`BlockKey`], with its dual offsets `(lambda, mu)` and its
    /// first row.
    pub fn keyed_blocks(&self) -> impl Iterator<Item = KeyedBlock> + '_ {
        self.blocks.iter().map(|block| KeyedBlock {
            key: block_key(self.sites[block.site].knots, block.body, block.obstacle),
            lambda: block.lambda,
            mu: block.mu,
            row: block.row,
        })
    }

    /// The first of the 8 world-box rows of every `(interior knot, body)` that has them.
    pub fn world_row_starts(&self) -> impl Iterator<Item = ((usize, usize), usize)> + '_ {
        self.world.iter().flat_map(|wk| {
            wk.bodies
                .iter()
                .enumerate()
                .map(move |(i, &b)| ((wk.knot, b), wk.row + 8 * i))
        })
    }

    /// Starts IPOPT from these multipliers too (bound multipliers of the variables and the
    /// constraint multipliers, IPOPT's signs), with `warm_start_init_point`.
    pub fn set_initial_multipliers(
        &mut self,
        z_lower: Vec<f64>,
        z_upper: Vec<f64>,
        lambda: Vec<f64>,
    ) {
        assert_eq!(
            z_lower.len(),
            self.layout.n_vars,
            "z_lower has the wrong length"
        );
        assert_eq!(
            z_upper.len(),
            self.layout.n_vars,
            "z_upper has the wrong length"
        );
        assert_eq!(lambda.len(), self.rows.m, "lambda has the wrong length");
        self.multipliers = Some((z_lower, z_upper, lambda));
    }

    /// What constraint row `row` is.
    pub fn row_label(&self, row: usize) -> RowLabel {
        let rows = &self.rows;
        if row < rows.path {
            return RowLabel::Dynamics {
                interval: row / NX,
                state: row % NX,
            };
        }
        if row < rows.world {
            let first = path_first(&self.spec);
            let per = N_PATH - first;
            let r = row - rows.path;
            return if first + r % per < N_TENSION {
                RowLabel::Tension { interval: r / per }
            } else {
                RowLabel::Pitch { interval: r / per }
            };
        }
        if row < rows.obca {
            let knot = self
                .world
                .iter()
                .rev()
                .find(|wk| wk.row <= row)
                .map_or(0, |wk| wk.knot);
            return RowLabel::World { knot };
        }
        let i = (row - rows.obca) / 4;
        let block = &self.blocks[i.min(self.blocks.len().saturating_sub(1))];
        RowLabel::Obca {
            knots: self.sites[block.site].knots,
            body: block.body,
            obstacle: block.obstacle,
            row: (row - rows.obca) % 4,
        }
    }

    /// The `(interior knot, body)` pairs whose box corners have world-box rows.
    pub fn world_rows(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.world
            .iter()
            .flat_map(|wk| wk.bodies.iter().map(move |&b| (wk.knot, b)))
    }

    fn site_state(&self, z: &[f64], site: &Site) -> SVector<f64, NX> {
        let mut x = SVector::<f64, NX>::zeros();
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
                        let v: f64 = (0..4).map(|r| mult[r] * d.hess_state_lambda[r][s][i]).sum();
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
                        mult[3] * d.hess_lambda_c3[i][j],
                    );
                }
            }
        }
    }

    /// `(x_k, u_k, h)`.
    fn interval_vars(&self, z: &[f64], k: usize) -> ([f64; NX], [f64; NU], f64) {
        let layout = &self.layout;
        (
            std::array::from_fn(|i| z[layout.x(k, i)]),
            std::array::from_fn(|j| z[layout.u(k, j)]),
            z[Layout::H],
        )
    }

    /// The column of packed interval variable `j` of `(x_k, u_k, h)`.
    fn interval_col(&self, k: usize, j: usize) -> usize {
        if j < NX {
            self.layout.x(k, j)
        } else if j < NX + NU {
            self.layout.u(k, j - NX)
        } else {
            Layout::H
        }
    }

    /// The configuration at knot `k` (unused coordinates zero).
    fn world_local(&self, z: &[f64], k: usize) -> [f64; 4] {
        std::array::from_fn(|a| {
            V::CONFIGURATION
                .get(a)
                .map_or(0.0, |&state| z[self.layout.x(k, state)])
        })
    }

    /// The corner coordinates `(y, z)` of `bodies` at local configuration `s`, in row order
    /// (8 rows per body), placed by [`Vehicle::body_vertices`].
    fn world_values<D: DualNum<Primitive = f64> + Copy>(
        &self,
        bodies: &[usize],
        s: &[D; 4],
    ) -> Vec<D> {
        let mut x = [D::from(0.0); NX];
        for (a, &state) in V::CONFIGURATION.iter().enumerate() {
            x[state] = s[a];
        }
        let mut values = Vec::with_capacity(8 * bodies.len());
        for &b in bodies {
            let body = &self.spec.bodies[b];
            for v in self
                .spec
                .params
                .body_vertices(body.kind, &body.g_vector, &x)
            {
                values.extend(v);
            }
        }
        values
    }

    /// The four OBCA rows of a block and their derivatives in the local configuration `s`,
    /// `lambda`, `mu`.
    fn obca_local(&self, z: &[f64], block: &ObcaBlock) -> ObcaLocal {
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

/// An OBCA block by its [`BlockKey`]: its `lambda`s from `lambda`, its four `mu`s from `mu`,
/// its four rows from `row`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeyedBlock {
    pub key: BlockKey,
    pub lambda: usize,
    pub mu: usize,
    pub row: usize,
}

/// What a constraint row of the NLP is (for the explanation of a failed solve).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RowLabel {
    /// `x_{k+1} - Phi(x_k, u_k, h)`, component `state`.
    Dynamics { interval: usize, state: usize },
    /// A tension row of interval `interval`.
    Tension { interval: usize },
    /// A pitch row of interval `interval`.
    Pitch { interval: usize },
    /// A box-corner row at knot `knot`.
    World { knot: usize },
    /// Row `row` (0: the distance, 1-2: the rotation, 3: the dual norm) of the block of
    /// `body` and `obstacle` at the site of `knots`.
    Obca {
        knots: [(usize, f64); 2],
        body: usize,
        obstacle: usize,
        row: usize,
    },
}

/// A collision block by what it is, the same in every NLP of a scenario whatever else it
/// keeps: the site's two knots and the second one's weight (as bits; 0 for a knot site), the
/// body and the obstacle.
pub type BlockKey = (usize, usize, u64, usize, usize);

/// The [`BlockKey`] of `(site knots, body, obstacle)`.
pub fn block_key(knots: [(usize, f64); 2], body: usize, obstacle: usize) -> BlockKey {
    (knots[0].0, knots[1].0, knots[1].1.to_bits(), body, obstacle)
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
