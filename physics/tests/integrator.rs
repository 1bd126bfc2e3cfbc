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

#[test]
fn a_run_time_sized_state_takes_the_same_steps_bit_for_bit() {
    use nalgebra::DVector;
    use quadload_physics::integrator::{Dopri5Dyn, EventOf, StopOf};
    let settings = Settings::with_tolerance(1e-9);
    let mut fixed = Dopri5::<2>::new(settings);
    let mut g2 = |_t: f64, y: &Vector2<f64>| y[0] + 0.5;
    let stop = fixed
        .integrate(
            oscillator,
            0.0,
            Vector2::new(1.0, 0.0),
            5.0,
            Some(Event {
                g: &mut g2,
                trigger: 0.0,
            }),
        )
        .unwrap();
    let mut dynamic = Dopri5Dyn::new(settings);
    let mut gd = |_t: f64, y: &DVector<f64>| y[0] + 0.5;
    let stop_dyn = dynamic
        .integrate(
            |_t, y: &DVector<f64>| DVector::from_vec(vec![y[1], -y[0]]),
            0.0,
            DVector::from_vec(vec![1.0, 0.0]),
            5.0,
            Some(EventOf {
                g: &mut gd,
                trigger: 0.0,
            }),
        )
        .unwrap();
    let (Stop::Event { t, y }, StopOf::Event { t: td, y: yd }) = (stop, stop_dyn) else {
        panic!("both must stop at y0 = -0.5")
    };
    // cos t = -1/2 first at t = 2 pi / 3.
    assert!((t - 2.0 * std::f64::consts::PI / 3.0).abs() < 1e-8, "{t}");
    assert_eq!(t.to_bits(), td.to_bits());
    assert_eq!(y.as_slice(), yd.as_slice());
    assert_eq!(fixed.stats, dynamic.stats);
}

#[test]
fn the_step_observer_sees_every_inner_step_and_can_stop_after_one() {
    let mut solver = Dopri5::<2>::new(Settings::with_tolerance(1e-8));
    let mut seen = Vec::new();
    let stop = solver
        .integrate_observed(
            oscillator,
            0.0,
            Vector2::new(1.0, 0.0),
            3.0,
            None,
            &mut |t, _| {
                seen.push(t);
                false
            },
        )
        .unwrap();
    assert!(matches!(stop, Stop::Reached(_)));
    // Every accepted step but the last one (which ends at t1) is observed, in order.
    assert_eq!(seen.len() as u64, solver.stats.accepted - 1);
    assert!(seen.windows(2).all(|w| w[0] < w[1]) && seen[seen.len() - 1] < 3.0);
    // Stopping after the third step returns that step's end, on the solution.
    let mut solver = Dopri5::<2>::new(Settings::with_tolerance(1e-8));
    let mut count = 0;
    let stop = solver
        .integrate_observed(
            oscillator,
            0.0,
            Vector2::new(1.0, 0.0),
            3.0,
            None,
            &mut |_, _| {
                count += 1;
                count == 3
            },
        )
        .unwrap();
    let Stop::Event { t, y } = stop else {
        panic!("the observer stopped the run")
    };
    assert_eq!(t, seen[2]);
    assert!((y - Vector2::new(t.cos(), -t.sin())).norm() < 1e-7);
}

#[test]
fn a_step_that_starts_on_the_boundary_stops_where_g_falls_after_leaving_it() {
    // y = 2 t - t^2 starts at zero, is positive until 2 and negative after: a phase that began
    // on its boundary and left it ends at 2, also when one step covers both (the step forced
    // to the whole interval; DP5 and its dense output are exact for a quadratic).
    let parabola = |_t: f64, y: &Vector2<f64>| Vector2::new(y[1], -2.0);
    let start = Vector2::new(0.0, 2.0);
    let mut solver = Dopri5::<2>::new(Settings::with_tolerance(1e-9));
    solver.set_next_step_size(Some(4.0));
    let mut g = |_t: f64, y: &Vector2<f64>| y[0];
    let event = Event {
        g: &mut g,
        trigger: 0.0,
    };
    let stop = solver
        .integrate(parabola, 0.0, start, 4.0, Some(event))
        .unwrap();
    let Stop::Event { t, .. } = stop else {
        panic!("no event")
    };
    assert!((t - 2.0).abs() < 1e-12, "event at {t}");
    // -y never comes back above zero inside the step to 1.5: the start is the event.
    solver.set_next_step_size(Some(1.5));
    let mut g = |_t: f64, y: &Vector2<f64>| -y[0];
    let event = Event {
        g: &mut g,
        trigger: 0.0,
    };
    let stop = solver
        .integrate(parabola, 0.0, start, 1.5, Some(event))
        .unwrap();
    assert_eq!(stop, Stop::Event { t: 0.0, y: start });
}
