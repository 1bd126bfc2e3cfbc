//! Dormand-Prince 5(4): order of accuracy, error control and event location, on problems with
//! known solutions.

use nalgebra::Vector2;
use quadload_physics::integrator::{Dopri5, Event, Settings, Stop};

fn oscillator(_t: f64, y: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(y[1], -y[0])
}

fn fixed_step_error(h: f64) -> f64 {
    // Tolerances so loose that every step is accepted at h_max: a fixed-step DP5.
    let mut solver = Dopri5::<2>::new(Settings {
        rtol: 1e6,
        atol: 1e6,
        h_max: h,
        max_steps: 1_000_000,
    });
    let stop = solver
        .integrate(oscillator, 0.0, Vector2::new(1.0, 0.0), 2.0, None)
        .unwrap();
    let Stop::Reached(y) = stop else {
        panic!("no event expected")
    };
    assert_eq!(solver.stats.rejected, 0);
    (y - Vector2::new(2.0f64.cos(), -(2.0f64.sin()))).norm()
}

#[test]
fn global_error_is_fifth_order() {
    let e1 = fixed_step_error(0.1);
    let e2 = fixed_step_error(0.05);
    let e3 = fixed_step_error(0.025);
    let order12 = (e1 / e2).log2();
    let order23 = (e2 / e3).log2();
    assert!(
        (4.7..5.5).contains(&order12),
        "observed order {order12} (errors {e1:e}, {e2:e})"
    );
    assert!(
        (4.7..5.5).contains(&order23),
        "observed order {order23} (errors {e2:e}, {e3:e})"
    );
}

#[test]
fn adaptive_error_follows_the_tolerance() {
    for rtol in [1e-4, 1e-7, 1e-10] {
        let mut solver = Dopri5::<2>::new(Settings {
            rtol,
            atol: rtol,
            ..Settings::default()
        });
        let stop = solver
            .integrate(oscillator, 0.0, Vector2::new(1.0, 0.0), 10.0, None)
            .unwrap();
        let Stop::Reached(y) = stop else { panic!() };
        let err = (y - Vector2::new(10.0f64.cos(), -(10.0f64.sin()))).norm();
        assert!(err < 100.0 * rtol, "rtol {rtol:e}: error {err:e}");
        assert!(
            err > 1e-4 * rtol || rtol < 1e-9,
            "suspiciously exact at rtol {rtol:e}"
        );
    }
}

#[test]
fn consecutive_calls_reach_the_same_answer_as_one_call() {
    let settings = Settings {
        rtol: 1e-10,
        atol: 1e-10,
        ..Settings::default()
    };
    let mut one = Dopri5::<2>::new(settings);
    let Stop::Reached(y_one) = one
        .integrate(oscillator, 0.0, Vector2::new(1.0, 0.0), 3.0, None)
        .unwrap()
    else {
        panic!()
    };
    let mut many = Dopri5::<2>::new(settings);
    let mut y = Vector2::new(1.0, 0.0);
    for k in 0..300 {
        let t0 = k as f64 * 0.01;
        let Stop::Reached(next) = many.integrate(oscillator, t0, y, t0 + 0.01, None).unwrap()
        else {
            panic!()
        };
        y = next;
    }
    assert!((y - y_one).norm() < 1e-8);
}

#[test]
fn event_is_located_on_the_dense_output() {
    // cos t crosses zero at pi/2, inside a long step.
    let mut solver = Dopri5::<2>::new(Settings {
        rtol: 1e-10,
        atol: 1e-10,
        ..Settings::default()
    });
    let mut g = |_t: f64, y: &Vector2<f64>| y[0];
    let stop = solver
        .integrate(
            oscillator,
            0.0,
            Vector2::new(1.0, 0.0),
            5.0,
            Some(Event {
                g: &mut g,
                trigger: 0.0,
            }),
        )
        .unwrap();
    let Stop::Event { t, y } = stop else {
        panic!("event not found")
    };
    assert!(
        (t - std::f64::consts::FRAC_PI_2).abs() < 1e-8,
        "event at {t}"
    );
    assert!(y[0].abs() < 1e-8 && (y[1] + 1.0).abs() < 1e-8);
}

#[test]
fn non_finite_dynamics_and_bad_settings_are_errors() {
    let mut solver = Dopri5::<2>::new(Settings::default());
    let blow_up = |_t: f64, y: &Vector2<f64>| Vector2::new(y[0] * y[0], 0.0);
    assert!(solver
        .integrate(blow_up, 0.0, Vector2::new(1.0, 0.0), 2.0, None)
        .is_err());
    let mut bad = Dopri5::<2>::new(Settings {
        rtol: -1.0,
        ..Settings::default()
    });
    assert!(bad
        .integrate(oscillator, 0.0, Vector2::new(1.0, 0.0), 1.0, None)
        .is_err());
    assert!(solver
        .integrate(oscillator, 1.0, Vector2::new(1.0, 0.0), 1.0, None)
        .is_err());
}
