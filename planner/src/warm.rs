//! Warm start: a kinematically plausible initial trajectory along a path for the vehicle's
//! position (the load's, for the load vehicle), and dual variables from a small dual (distance) problem per site, body and obstacle, solved
//! with Clarabel, as the OBCA authors do.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::SVector;

use std::collections::HashMap;

use crate::nlp::{block_key, BlockKey, NlpSpec, ObcaNlp};
use crate::trajectory::Trajectory;
use crate::vehicle::{search_configuration, PlannedVehicle};

/// Nominal speed of the warm-start path (m/s), which sets the initial final time.
pub const NOMINAL_SPEED: f64 = 1.5;

/// Smooth 0-to-1 ramp with zero slope at both ends, and its derivative.
fn smoothstep(s: f64) -> (f64, f64) {
    (s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s))
}

/// The point at arc length `s` along a polyline, and the unit tangent there.
fn along(path: &[[f64; 2]], cumulative: &[f64], s: f64) -> ([f64; 2], [f64; 2]) {
    let i = cumulative
        .partition_point(|&c| c <= s)
        .clamp(1, path.len() - 1);
    let (a, b) = (path[i - 1], path[i]);
    let len = cumulative[i] - cumulative[i - 1];
    let f = if len > 0.0 {
        ((s - cumulative[i - 1]) / len).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let tangent = if len > 0.0 {
        [(b[0] - a[0]) / len, (b[1] - a[1]) / len]
    } else {
        [0.0, 0.0]
    };
    (
        [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])],
        tangent,
    )
}

/// The cable angle at arc length `s` (piecewise linear over the path vertices) and its
/// derivative with respect to `s`.
fn angle_along(angles: &[f64], cumulative: &[f64], s: f64) -> (f64, f64) {
    let i = cumulative
        .partition_point(|&c| c <= s)
        .clamp(1, angles.len() - 1);
    let len = cumulative[i] - cumulative[i - 1];
    // A segment of no length, or of a length beyond f64's range (waypoints 1e308 apart make
    // the arc lengths infinite and their difference NaN), has no slope to follow.
    if len.is_nan() || len <= 0.0 {
        return (angles[i], 0.0);
    }
    let slope = (angles[i] - angles[i - 1]) / len;
    (
        angles[i - 1] + slope * (s - cumulative[i - 1]).clamp(0.0, len),
        slope,
    )
}

/// A point of the warm-start path for the position (the load's, for the load vehicle),
/// optionally with the swing angle there (the cable angle, to swing the load through a gap
/// the hanging vehicle does not fit; ignored by a vehicle without a swing).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Waypoint {
    pub y: f64,
    pub z: f64,
    pub phi_l: Option<f64>,
}

/// Cable angles at every path vertex: given ones kept, missing ones interpolated in arc
/// length between their given neighbours.
fn vertex_angles(given: &[Option<f64>], cumulative: &[f64]) -> Vec<f64> {
    let known: Vec<usize> = (0..given.len()).filter(|&i| given[i].is_some()).collect();
    (0..given.len())
        .map(|i| {
            if let Some(a) = given[i] {
                return a;
            }
            let before = known.iter().rev().find(|&&j| j < i).copied();
            let after = known.iter().find(|&&j| j > i).copied();
            match (before, after) {
                (Some(a), Some(b)) => {
                    let (ga, gb) = (given[a].unwrap_or(0.0), given[b].unwrap_or(0.0));
                    let span = cumulative[b] - cumulative[a];
                    let f = if span > 0.0 {
                        (cumulative[i] - cumulative[a]) / span
                    } else {
                        0.0
                    };
                    ga + f * (gb - ga)
                }
                (Some(a), None) => given[a].unwrap_or(0.0),
                (None, Some(b)) => given[b].unwrap_or(0.0),
                (None, None) => 0.0,
            }
        })
        .collect()
}

/// A trajectory whose position (the load's) follows the waypoints from the start to the
/// goal with a smooth speed profile, the swing angle (the cable's) interpolated along the
/// path, the pitch blended from start to goal, and hover thrust.
pub fn initial_trajectory<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    spec: &NlpSpec<V, NX, NU>,
    waypoints: &[Waypoint],
) -> Trajectory<NX, NU> {
    let n = spec.n;
    let [py, pz] = V::POSITION;
    let mut path = vec![[spec.start[py], spec.start[pz]]];
    path.extend(waypoints.iter().map(|w| [w.y, w.z]));
    path.push([spec.goal[py], spec.goal[pz]]);
    let angle = |x: &SVector<f64, NX>| search_configuration::<V, NX, NU, NR>(x)[2];
    let mut given = vec![Some(angle(&spec.start))];
    given.extend(waypoints.iter().map(|w| w.phi_l));
    given.push(Some(angle(&spec.goal)));
    let mut cumulative = vec![0.0];
    for w in path.windows(2) {
        let d = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
        cumulative.push(cumulative.last().copied().unwrap_or(0.0) + d);
    }
    let length = cumulative.last().copied().unwrap_or(0.0);
    let angles = vertex_angles(&given, &cumulative);
    let angle_change: f64 = angles.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
    // Long enough to cover the path at the nominal speed, and to swing the load through
    // large angles at about one radian per second.
    let t_final = (length / NOMINAL_SPEED).max(angle_change).max(1.0);
    let h = (t_final / n as f64).clamp(spec.h_min, spec.h_max);
    let t_final = h * n as f64;
    let states = (0..=n)
        .map(|k| {
            let (sigma, dsigma) = smoothstep(k as f64 / n as f64);
            let (pos, tangent) = along(&path, &cumulative, sigma * length);
            let speed = dsigma * length / t_final;
            let mut x = spec.start + (spec.goal - spec.start) * sigma;
            let rate = dsigma / t_final;
            let (phi, dphi_ds) = angle_along(&angles, &cumulative, sigma * length);
            x[py] = pos[0];
            x[pz] = pos[1];
            x[V::VELOCITY[0]] = tangent[0] * speed;
            x[V::VELOCITY[1]] = tangent[1] * speed;
            if let Some((swing, swing_rate)) = V::SWING {
                x[swing] = phi;
                x[swing_rate] = dphi_ds * speed;
            }
            x[V::PITCH_RATE] = (spec.goal[V::PITCH] - spec.start[V::PITCH]) * rate;
            x
        })
        .collect::<Vec<SVector<f64, NX>>>();
    Trajectory {
        h,
        states,
        inputs: vec![spec.params.hover_input(); n],
    }
}

/// The distance dual of one body against one obstacle at a fixed pose:
/// `max -g'mu + (A t - b)'lambda  s.t.  G'mu + R'A'lambda = 0, ||A'lambda|| <= 1, lambda, mu >= 0`.
/// Its optimal value is the distance between the two sets. Returns `(lambda, mu)`.
pub fn distance_dual(
    a: &[[f64; 2]],
    b: &[f64],
    g_matrix: &[[f64; 2]; 4],
    g_vector: &[f64; 4],
    center: [f64; 2],
    angle: f64,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let nl = b.len();
    let nv = nl + 4;
    let (s, c) = angle.sin_cos();
    // Columns of R' A' for each lambda_i, and of G' for each mu_j.
    let rta = |v: [f64; 2]| [c * v[0] + s * v[1], -s * v[0] + c * v[1]];
    let mut q = vec![0.0; nv];
    for i in 0..nl {
        q[i] = -(a[i][0] * center[0] + a[i][1] * center[1] - b[i]);
    }
    q[nl..].copy_from_slice(g_vector);
    // Rows: 2 equalities, nv non-negativities, 3 for the second-order cone (1, A' lambda).
    let m = 2 + nv + 3;
    let mut dense = vec![vec![0.0; nv]; m];
    let mut rhs = vec![0.0; m];
    for i in 0..nl {
        let col = rta(a[i]);
        dense[0][i] = col[0];
        dense[1][i] = col[1];
        dense[2 + nv + 1][i] = -a[i][0];
        dense[2 + nv + 2][i] = -a[i][1];
    }
    for j in 0..4 {
        dense[0][nl + j] = g_matrix[j][0];
        dense[1][nl + j] = g_matrix[j][1];
    }
    for (v, row) in dense.iter_mut().skip(2).take(nv).enumerate() {
        row[v] = -1.0;
    }
    rhs[2 + nv] = 1.0;
    let a_csc = CscMatrix::from(&dense);
    let p = CscMatrix::zeros((nv, nv));
    let cones = [
        SupportedConeT::ZeroConeT(2),
        SupportedConeT::NonnegativeConeT(nv),
        SupportedConeT::SecondOrderConeT(3),
    ];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(&p, &q, &a_csc, &rhs, &cones, settings).ok()?;
    solver.solve();
    matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    )
    .then(|| {
        let x = &solver.solution.x;
        (
            x[..nl].iter().map(|v| v.max(0.0)).collect(),
            x[nl..].iter().map(|v| v.max(0.0)).collect(),
        )
    })
}

/// The full warm-start vector: the trajectory and, for every OBCA block, the distance duals
/// at the block's pose on that trajectory.
pub fn initial_point<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    nlp: &ObcaNlp<V, NX, NU, NR>,
    traj: &Trajectory<NX, NU>,
) -> Vec<f64> {
    initial_point_reusing(nlp, traj, &HashMap::new())
}

/// The duals `(lambda, mu)` of every block of a solved NLP, by block (for the next solve of
/// the same start).
pub fn solved_duals<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    nlp: &ObcaNlp<V, NX, NU, NR>,
    z: &[f64],
) -> HashMap<BlockKey, Vec<f64>> {
    nlp.keyed_blocks()
        .map(|b| (b.key, z[b.lambda..b.mu + 4].to_vec()))
        .collect()
}

/// [`initial_point`], taking the duals of the blocks in `known` (a solved NLP's,
/// [`solved_duals`]) instead of solving for them.
pub fn initial_point_reusing<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    nlp: &ObcaNlp<V, NX, NU, NR>,
    traj: &Trajectory<NX, NU>,
    known: &HashMap<BlockKey, Vec<f64>>,
) -> Vec<f64> {
    let mut z = vec![0.0; nlp.layout.n_vars];
    traj.write_into(&nlp.layout, &mut z);
    for b in nlp.keyed_blocks() {
        if let Some(duals) = known.get(&b.key).filter(|d| d.len() == b.mu + 4 - b.lambda) {
            z[b.lambda..b.mu + 4].copy_from_slice(duals);
        }
    }
    let spec = &nlp.spec;
    let blocks: Vec<_> = nlp
        .dual_blocks()
        .filter(|(knots, body, obstacle, _, _)| {
            !known.contains_key(&block_key(*knots, *body, *obstacle))
        })
        .collect();
    for (knots, body, obstacle, lambda, mu) in blocks {
        let mut x = SVector::<f64, NX>::zeros();
        for (k, w) in knots {
            x += traj.states[k] * w;
        }
        let body_spec = &spec.bodies[body];
        let obstacle_spec = &spec.obstacles[obstacle];
        let (center, angle) = spec.params.body_pose(body_spec.kind, &x);
        if let Some((l, m)) = distance_dual(
            &obstacle_spec.a,
            &obstacle_spec.b,
            &body_spec.g_matrix,
            &body_spec.g_vector,
            center,
            angle,
        ) {
            z[lambda..lambda + l.len()].copy_from_slice(&l);
            z[mu..mu + 4].copy_from_slice(&m);
        }
    }
    z
}

/// The multipliers of a solved NLP `old` (`z_lower`, `z_upper`, `lambda` of its solution)
/// carried to `new`, another NLP of the same start: the same trajectory variables and the
/// same dynamics and path rows, the blocks and world rows they share by what they are, zero
/// for what `new` adds.
pub fn carried_multipliers<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    old: &ObcaNlp<V, NX, NU, NR>,
    (z_lower, z_upper, lambda): (&[f64], &[f64], &[f64]),
    new: &ObcaNlp<V, NX, NU, NR>,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut zl = vec![0.0; new.layout.n_vars];
    let mut zu = vec![0.0; new.layout.n_vars];
    let mut l = vec![0.0; new.rows.m];
    let shared = old.layout.duals0.min(new.layout.duals0);
    zl[..shared].copy_from_slice(&z_lower[..shared]);
    zu[..shared].copy_from_slice(&z_upper[..shared]);
    let rows = old.rows.world.min(new.rows.world);
    l[..rows].copy_from_slice(&lambda[..rows]);
    let old_blocks: HashMap<BlockKey, (usize, usize)> = old
        .keyed_blocks()
        .map(|b| (b.key, (b.lambda, b.row)))
        .collect();
    for b in new.keyed_blocks() {
        if let Some(&(lambda0, row0)) = old_blocks.get(&b.key) {
            let count = b.mu + 4 - b.lambda;
            zl[b.lambda..b.lambda + count].copy_from_slice(&z_lower[lambda0..lambda0 + count]);
            zu[b.lambda..b.lambda + count].copy_from_slice(&z_upper[lambda0..lambda0 + count]);
            l[b.row..b.row + 4].copy_from_slice(&lambda[row0..row0 + 4]);
        }
    }
    let old_world: HashMap<(usize, usize), usize> = old.world_row_starts().collect();
    for (key, row) in new.world_row_starts() {
        if let Some(&row0) = old_world.get(&key) {
            l[row..row + 8].copy_from_slice(&lambda[row0..row0 + 8]);
        }
    }
    (zl, zu, l)
}
