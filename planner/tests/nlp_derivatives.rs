//! Every constraint block's Jacobian and the Hessian of the Lagrangian against central finite
//! differences, and the sparsity patterns against the dense finite-difference matrices, for
//! both vehicles (the quadrotor with a load, with a cable and a rod; the plain quadrotor as a
//! box and as a point).

use nalgebra::SVector;
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::{Link, Params, State};
use quadload_planner::ipopt::Problem;
use quadload_planner::nlp::{BodyKind, BodySpec, Layout, NlpSpec, ObcaNlp, ObstacleSpec, SUBSTEPS};

fn box_body(kind: BodyKind, w: f64, h: f64) -> BodySpec {
    BodySpec {
        kind,
        g_matrix: [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]],
        g_vector: [w / 2.0, h / 2.0, w / 2.0, h / 2.0],
        clearance_margin: 0.0,
    }
}

/// A square and a triangle with unit outward normals.
fn obstacles() -> Vec<ObstacleSpec> {
    let s2 = std::f64::consts::FRAC_1_SQRT_2;
    vec![
        ObstacleSpec {
            a: vec![[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]],
            b: vec![1.5, -1.0, -0.5, 2.0],
        },
        ObstacleSpec {
            a: vec![[0.0, -1.0], [s2, s2], [-s2, s2]],
            b: vec![-2.0, 3.0 * s2, s2],
        },
    ]
}

/// The plain quadrotor's NLP with one body of `width` x `height` (0 x 0: a point).
fn quadrotor_spec(width: f64, height: f64) -> NlpSpec<QuadrotorParams, 6, 2> {
    NlpSpec {
        params: QuadrotorParams::default(),
        n: 4,
        q1: 1.0,
        q2: 0.3,
        r: [[0.02, 0.005], [0.005, 0.03]],
        d_min: 0.05,
        h_min: 0.01,
        h_max: 0.5,
        f_min: 0.0,
        f_max: 8.0,
        phi_q_max: 1.2,
        dphi_q_max: 10.0,
        phi_l_max: None,
        t_min: None,
        world_y: [-5.0, 5.0],
        world_z: [-5.0, 5.0],
        world_margin: 0.025,
        start: SVector::zeros(),
        goal: SVector::from([2.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        bodies: vec![box_body(BodyKind::Quadrotor, width, height)],
        obstacles: obstacles(),
        midpoints: true,
    }
}

fn spec(link: Link) -> NlpSpec {
    NlpSpec {
        params: Params {
            link,
            ..Params::default()
        },
        n: 4,
        q1: 1.0,
        q2: 0.3,
        r: [[0.02, 0.005], [0.005, 0.03]],
        d_min: 0.05,
        h_min: 0.01,
        h_max: 0.5,
        f_min: 0.0,
        f_max: 8.0,
        phi_q_max: 1.2,
        dphi_q_max: 10.0,
        phi_l_max: None,
        t_min: (link == Link::Cable).then_some(0.05),
        world_y: [-5.0, 5.0],
        world_z: [-5.0, 5.0],
        world_margin: 0.025,
        start: State::zeros(),
        goal: State::from([2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        bodies: vec![
            box_body(BodyKind::Quadrotor, 0.5, 0.12),
            box_body(BodyKind::Load, 0.2, 0.2),
            // Wider than the quadrotor box is high, so its corners get world-box rows too.
            box_body(BodyKind::Link, 0.15, 1.0),
        ],
        obstacles: obstacles(),
        midpoints: true,
    }
}

/// A deterministic, generic point: every variable away from special values.
fn point(nlp: &impl Problem, l: Layout) -> Vec<f64> {
    let n = nlp.num_variables();
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut z: Vec<f64> = (0..n)
        .map(|_| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        })
        .collect();
    z[Layout::H] = 0.12;
    for k in 0..l.n {
        z[l.u(k, 0)] = 2.5 + 0.5 * z[l.u(k, 0)];
        z[l.u(k, 1)] = 3.0 + 0.5 * z[l.u(k, 1)];
    }
    for v in z.iter_mut().skip(l.duals0) {
        *v = v.abs();
    }
    z
}

fn dense_jacobian(nlp: &impl Problem, z: &[f64]) -> Vec<Vec<f64>> {
    let (m, n) = (nlp.num_constraints(), nlp.num_variables());
    let pattern = nlp.jacobian_structure();
    let mut values = vec![0.0; pattern.len()];
    nlp.jacobian_values(z, &mut values);
    let mut j = vec![vec![0.0; n]; m];
    for (&(r, c), v) in pattern.iter().zip(&values) {
        j[r][c] += v;
    }
    j
}

fn check(link: Link) {
    let nlp = ObcaNlp::new(spec(link));
    // Every constraint group is present: dynamics, path rows (tension for a cable, pitch),
    // world-box corners of all three bodies, OBCA for three bodies and two obstacles.
    let n = nlp.layout.n;
    let tension_rows = if link == Link::Cable { SUBSTEPS + 1 } else { 0 };
    assert_eq!(nlp.rows.n_path, n * (tension_rows + 2 * SUBSTEPS - 1));
    assert_eq!(nlp.rows.n_world, 3 * 8 * (n - 1));
    let sites = (n - 1) + quadload_planner::nlp::BETWEEN_KNOT_SITES.len() * n;
    assert_eq!(nlp.rows.n_obca, 4 * sites * 3 * 2);
    against_finite_differences(&nlp, nlp.layout, &format!("{link:?}"));
}

/// The Jacobian, the objective's gradient and the Hessian of the Lagrangian at a generic
/// point against central finite differences.
fn against_finite_differences(nlp: &impl Problem, layout: Layout, label: &str) {
    let link = label;
    let z = point(nlp, layout);
    let (m, n) = (nlp.num_constraints(), nlp.num_variables());
    let jac = dense_jacobian(nlp, &z);
    let eps = 1e-6;
    let mut g_plus = vec![0.0; m];
    let mut g_minus = vec![0.0; m];
    for c in 0..n {
        let mut zp = z.clone();
        let mut zm = z.clone();
        zp[c] += eps;
        zm[c] -= eps;
        nlp.constraints(&zp, &mut g_plus);
        nlp.constraints(&zm, &mut g_minus);
        for r in 0..m {
            let fd = (g_plus[r] - g_minus[r]) / (2.0 * eps);
            let tol = 1e-6 * (1.0 + fd.abs());
            assert!(
                (jac[r][c] - fd).abs() < tol,
                "{link} Jacobian row {r} col {c}: {} vs fd {fd}",
                jac[r][c]
            );
        }
    }
    // Objective gradient.
    let mut grad = vec![0.0; n];
    nlp.gradient(&z, &mut grad);
    for c in 0..n {
        let mut zp = z.clone();
        let mut zm = z.clone();
        zp[c] += eps;
        zm[c] -= eps;
        let fd = (nlp.objective(&zp) - nlp.objective(&zm)) / (2.0 * eps);
        assert!(
            (grad[c] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
            "gradient {c}"
        );
    }
    // Hessian of the Lagrangian: finite differences of its gradient.
    let obj_factor = 0.7;
    let lambda: Vec<f64> = (0..m)
        .map(|i| ((i * 7919) % 13) as f64 / 6.5 - 1.0)
        .collect();
    let lagrangian_gradient = |z: &[f64]| -> Vec<f64> {
        let mut g = vec![0.0; n];
        nlp.gradient(z, &mut g);
        let j = dense_jacobian(nlp, z);
        (0..n)
            .map(|c| obj_factor * g[c] + (0..m).map(|r| lambda[r] * j[r][c]).sum::<f64>())
            .collect()
    };
    let pattern = nlp.hessian_structure();
    let mut values = vec![0.0; pattern.len()];
    nlp.hessian_values(&z, obj_factor, &lambda, &mut values);
    let mut h = vec![vec![0.0; n]; n];
    for (&(r, c), v) in pattern.iter().zip(&values) {
        assert!(
            r >= c,
            "Hessian entry ({r}, {c}) is not in the lower triangle"
        );
        h[r][c] += v;
        if r != c {
            h[c][r] += v;
        }
    }
    for c in 0..n {
        let mut zp = z.clone();
        let mut zm = z.clone();
        zp[c] += eps;
        zm[c] -= eps;
        let (gp, gm) = (lagrangian_gradient(&zp), lagrangian_gradient(&zm));
        for r in 0..n {
            let fd = (gp[r] - gm[r]) / (2.0 * eps);
            let tol = 2e-5 * (1.0 + fd.abs());
            assert!(
                (h[r][c] - fd).abs() < tol,
                "{link} Hessian ({r}, {c}): {} vs fd {fd}",
                h[r][c]
            );
        }
    }
}

#[test]
fn derivatives_match_finite_differences_with_a_cable() {
    check(Link::Cable);
}

#[test]
fn derivatives_match_finite_differences_with_a_rod() {
    check(Link::RigidRod);
}

fn check_quadrotor(width: f64, height: f64) {
    let nlp = ObcaNlp::new(quadrotor_spec(width, height));
    // No tension rows (no cable), one body: its world-box corners and OBCA blocks.
    let n = nlp.layout.n;
    assert_eq!(nlp.rows.n_path, n * (2 * SUBSTEPS - 1));
    assert_eq!(nlp.rows.n_world, 8 * (n - 1));
    let sites = (n - 1) + quadload_planner::nlp::BETWEEN_KNOT_SITES.len() * n;
    assert_eq!(nlp.rows.n_obca, 4 * sites * 2);
    against_finite_differences(&nlp, nlp.layout, &format!("quadrotor {width} x {height}"));
}

#[test]
fn quadrotor_derivatives_match_finite_differences_as_a_box() {
    check_quadrotor(0.5, 0.12);
}

#[test]
fn quadrotor_derivatives_match_finite_differences_as_a_point() {
    check_quadrotor(0.0, 0.0);
}
