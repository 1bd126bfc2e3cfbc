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

mod blocks;
mod derivatives;
mod dynamics;
mod layout;
mod margins;
mod obca;
mod pattern;
mod problem;
mod spec;

use std::collections::HashSet;

use nalgebra::SVector;
use num_dual::DualNum;
use quadload_physics::Params;

use crate::vehicle::{check_layout, PlannedVehicle};
pub use blocks::{block_key, BlockKey, KeyedBlock, RowLabel};
use dynamics::{N_PATH, N_TENSION};
pub use layout::{Layout, Rows};
use layout::{ObcaBlock, Site, WorldKnot};
pub use margins::Margins;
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
            + self.spec.bodies[block.body].clearance_margin
            + self
                .margins
                .clearance_extra(&intervals[..count], block.body, block.obstacle)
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

    fn site_state(&self, z: &[f64], site: &Site) -> SVector<f64, NX> {
        let mut x = SVector::<f64, NX>::zeros();
        for &(k, w) in &site.knots {
            if w != 0.0 {
                x += self.layout.state(z, k) * w;
            }
        }
        x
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
}
