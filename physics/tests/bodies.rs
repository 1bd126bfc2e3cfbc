//! Where the load vehicle's bodies sit (`taut::body_pose`, `vehicle::world_vertices`) and
//! the exact Jacobian of their vertices against central differences.

use quadload_physics::bodies::{corners, BodyKind};
use quadload_physics::taut::{body_pose, idx, quad_position};
use quadload_physics::vehicle::{vertices_jacobian, world_vertices};
use quadload_physics::{Params, State};

fn state() -> State {
    State::from_column_slice(&[0.3, -1.2, 0.4, -0.25, 1.0, -0.5, 0.2, 0.1])
}

#[test]
fn names_round_trip() {
    for kind in BodyKind::ALL {
        assert_eq!(BodyKind::from_name(kind.name()), Some(kind));
    }
    assert_eq!(BodyKind::from_name("rotor"), None);
}

#[test]
fn vertices_are_the_pose_applied_to_the_corners() {
    let params = Params::default();
    let x = state();
    let g = [0.3, 0.05, 0.25, 0.07];
    for kind in BodyKind::ALL {
        let (centre, angle) = body_pose(kind, &params, &x);
        let (s, c) = angle.sin_cos();
        for (v, corner) in world_vertices(kind, &g, &params, &x)
            .iter()
            .zip(corners(&g))
        {
            let expected = [
                centre[0] + c * corner[0] - s * corner[1],
                centre[1] + s * corner[0] + c * corner[1],
            ];
            assert!((v[0] - expected[0]).abs() < 1e-15 && (v[1] - expected[1]).abs() < 1e-15);
        }
    }
    // The quadrotor's box is centred at the quadrotor, the load's at the load.
    let quad = quad_position(&params, &x);
    let (centre, angle) = body_pose(BodyKind::Quadrotor, &params, &x);
    assert!((centre[0] - quad[0]).abs() < 1e-15 && (centre[1] - quad[1]).abs() < 1e-15);
    assert_eq!(angle, x[idx::PHI_Q]);
    let (centre, angle) = body_pose(BodyKind::Load, &params, &x);
    assert_eq!(centre, [x[idx::Y_L], x[idx::Z_L]]);
    assert_eq!(angle, x[idx::PHI_L]);
}

#[test]
fn jacobian_matches_finite_differences() {
    let params = Params::default();
    let x = state();
    let g = [0.3, 0.05, 0.25, 0.07];
    let flat = |x: &State, kind| -> [f64; 8] {
        let v = world_vertices(kind, &g, &params, x);
        std::array::from_fn(|r| v[r / 2][r % 2])
    };
    for kind in BodyKind::ALL {
        let (vertices, jacobian) = vertices_jacobian(kind, &g, &params, &x);
        assert_eq!(vertices, world_vertices(kind, &g, &params, &x));
        for state in 0..8 {
            let h = 1e-6;
            let (mut plus, mut minus) = (x, x);
            plus[state] += h;
            minus[state] -= h;
            let (p, m) = (flat(&plus, kind), flat(&minus, kind));
            for r in 0..8 {
                let fd = (p[r] - m[r]) / (2.0 * h);
                assert!(
                    (jacobian[(r, state)] - fd).abs() < 1e-8,
                    "{kind:?} row {r} state {state}: {} vs {fd}",
                    jacobian[(r, state)]
                );
            }
        }
    }
}
