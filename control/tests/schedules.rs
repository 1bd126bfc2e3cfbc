//! The schedule and the commands of both vehicles against an independent computation: the
//! discretization by integrating the linearized model (from the automatic-differentiation
//! Jacobians, not the hand-written ones the load vehicle's schedule uses), the Riccati
//! equation's residual, the gain's formula, the LQR command and the two-rotor moment-first
//! saturation written out, and the offset-free target as an equilibrium. The load vehicle's
//! schedule after the generic rewrite must pass these as its old one did.

mod common;

use common::pilot_reference;
use nalgebra::{DMatrix, SVector, Vector2};
use quadload_control::{Saturation, Schedule, Target, TrackerSettings};
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::rk4::vehicle_step;
use quadload_physics::vehicle::ad_jacobians;
use quadload_physics::{Params, Vehicle};

/// `exp(M dt)` of `M = [[A, B, G], [0, 0, 0]]` by 400 RK4 steps of `Z' = M Z` from `I`.
fn integrated_exponential(m: &DMatrix<f64>, dt: f64) -> DMatrix<f64> {
    let n = m.nrows();
    let h = dt / 400.0;
    let mut z = DMatrix::<f64>::identity(n, n);
    for _ in 0..400 {
        let k1 = m * &z;
        let k2 = m * (&z + &k1 * (h / 2.0));
        let k3 = m * (&z + &k2 * (h / 2.0));
        let k4 = m * (&z + &k3 * h);
        z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    z
}

fn close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let worst = got
        .iter()
        .zip(want)
        .fold(0.0f64, |m, (g, w)| m.max((g - w).abs()));
    assert!(
        worst <= tol * scale,
        "{what}: off by {worst:e} (scale {scale})"
    );
}

fn schedule_matches_an_independent_computation<V: Vehicle<NX, 2>, const NX: usize>(
    vehicle: &V,
    q: [f64; NX],
    from: [f64; 2],
    to: [f64; 2],
) {
    let reference = pilot_reference(vehicle, from, to, 2.0, q).unwrap();
    let settings = TrackerSettings {
        f_max: 3.0 * vehicle.hover_input().max(),
        ..TrackerSettings::new(vehicle.clone(), q)
    };
    let s = Schedule::new(&reference, settings).unwrap();
    let dt = s.settings.dt;
    let (qm, r) = (s.q, s.r);
    let mut moved = 0.0f64;
    for j in [0, 37, 80, 150, s.len() - 1] {
        let (x, u) = (s.x[j], s.u[j]);
        // The reference itself, from the table.
        let (xr, ur) = reference.at(vehicle, s.t0 + j as f64 * dt);
        assert_eq!((x, u), (xr, ur), "{}: sample {j}", V::NAME);
        let (a, b) = ad_jacobians(vehicle, &x, &u);
        let g = vehicle.tracked_force_jacobian(&x);
        let n = NX + 4;
        let mut m = DMatrix::<f64>::zeros(n, n);
        m.view_mut((0, 0), (NX, NX)).copy_from(&a);
        m.view_mut((0, NX), (NX, 2)).copy_from(&b);
        m.view_mut((0, NX + 2), (NX, 2)).copy_from(&g);
        let e = integrated_exponential(&m, dt);
        let block = |c: usize, w: usize| -> Vec<f64> {
            (0..w)
                .flat_map(|jj| (0..NX).map(move |i| (i, jj)))
                .map(|(i, jj)| e[(i, c + jj)])
                .collect()
        };
        let name = V::NAME;
        close(
            &format!("{name} A_d[{j}]"),
            s.a[j].as_slice(),
            &block(0, NX),
            1e-10,
        );
        close(
            &format!("{name} B_d[{j}]"),
            s.b[j].as_slice(),
            &block(NX, 2),
            1e-10,
        );
        close(
            &format!("{name} force effect[{j}]"),
            s.load_force[j].as_slice(),
            &block(NX + 2, 2),
            1e-10,
        );
        let next = s.x[(j + 1).min(s.len() - 1)];
        let residual = vehicle_step(vehicle, &x, &u, dt) - next;
        assert_eq!(s.residual[j], residual, "{name}: residual at {j}");
        // The Riccati matrix solves the algebraic equation of this sample's model, and the
        // gain is its formula.
        let (ad, bd, p) = (s.a[j], s.b[j], s.p[j]);
        let inner = (r + bd.transpose() * p * bd).try_inverse().unwrap();
        let k = inner * bd.transpose() * p * ad;
        let riccati = qm + ad.transpose() * p * ad - ad.transpose() * p * bd * k;
        close(
            &format!("{name} Riccati[{j}]"),
            riccati.as_slice(),
            p.as_slice(),
            1e-8,
        );
        close(
            &format!("{name} K[{j}]"),
            s.k[j].as_slice(),
            k.as_slice(),
            1e-8,
        );
        // The LQR command: inside the limits, `u_ref - K (x - x_ref)`; beyond them, the two
        // rotors' difference clipped to the span and the sum to what it leaves.
        let dx = SVector::<f64, NX>::from_fn(|i, _| 0.01 * (1.0 + i as f64).sin());
        let want = u - k * dx;
        close(
            &format!("{name} LQR[{j}]"),
            s.lqr(j, &(x + dx)).as_slice(),
            want.as_slice(),
            1e-9,
        );
        moved = moved.max((want - u).amax());
        let far = u - k * (dx * 200.0);
        let (lo, hi) = (s.settings.f_min, s.settings.f_max);
        assert_eq!(s.settings.saturation, Saturation::KeepMoment);
        assert!(
            far.iter().any(|f| *f < lo || *f > hi),
            "{name}: {far} saturates"
        );
        let difference = (far[1] - far[0]).clamp(lo - hi, hi - lo);
        let sum = (far[0] + far[1]).clamp(2.0 * lo + difference.abs(), 2.0 * hi - difference.abs());
        let two_rotor = [0.5 * (sum - difference), 0.5 * (sum + difference)];
        close(
            &format!("{name} saturated LQR[{j}]"),
            s.lqr(j, &(x + dx * 200.0)).as_slice(),
            &two_rotor,
            1e-12,
        );
        // The offset-free target is an equilibrium of the continuous model with the force,
        // and leaves the tracked point where the reference has it.
        let force = Vector2::new(0.03, -0.05);
        let target = Target::for_force(&s, j, &force);
        let (ac, bc) = (a, b);
        let rest: SVector<f64, NX> = ac * target.dx + bc * target.du + g * force;
        assert!(
            rest.amax() < 1e-9,
            "{name}: target not at rest at {j}: {rest}"
        );
        for i in V::TRACKED {
            assert_eq!(target.dx[i], 0.0, "{name}: tracked state {i} shifted");
        }
        assert!(
            target.du.amax() > 1e-3,
            "{name}: the force asks for a shift"
        );
    }
    assert!(
        moved > 1e-3,
        "{}: the LQR checks moved the commands",
        V::NAME
    );
}

#[test]
fn the_load_vehicles_schedule_and_commands_match_an_independent_computation() {
    schedule_matches_an_independent_computation(
        &Params::default(),
        [10.0, 10.0, 2.0, 1.0, 1.0, 1.0, 0.5, 0.1],
        [0.0, 1.0],
        [1.0, 1.6],
    );
}

#[test]
fn the_plain_quadrotors_schedule_and_commands_match_an_independent_computation() {
    schedule_matches_an_independent_computation(
        &QuadrotorParams::default(),
        [10.0, 10.0, 1.0, 1.0, 1.0, 0.5],
        [0.0, 1.0],
        [1.5, 2.0],
    );
}
