//! The plain quadrotor's closed loops as `quadload` packages them (QuadrotorPlant with
//! QuadrotorLqr or QuadrotorMpc, the reference embedded in the controller FMU), flown by the
//! project's master (Gauss-Seidel, controller first) and judged on the plant's flown states
//! against the reference as `Reference::at` gives it, independently of the controllers'
//! own outputs.

use quadload_control::pilot::pilot_reference;
use quadload_experiment::closed_loop::{ClosedLoop, Controller, ReferenceTable, Variant};
use quadload_experiment::package::library_search_dirs;
use quadload_master::{Stepping, StopReason, System, SystemOptions};
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::Vehicle;

const GOAL: [f64; 2] = [1.5, 2.0];

#[test]
fn lqr_and_mpc_fly_the_plain_quadrotor_through_the_master_to_its_goal() {
    let vehicle = QuadrotorParams::default();
    let reference = pilot_reference(
        &vehicle,
        [0.0, 1.0],
        GOAL,
        3.0,
        [10.0, 10.0, 1.0, 1.0, 1.0, 0.5],
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let states = <QuadrotorParams as Vehicle<6, 2>>::STATE_NAMES;
    for controller in Controller::ALL {
        for variant in Variant::ALL {
            let table = ReferenceTable::from_reference(reference.clone(), &vehicle);
            let closed_loop = ClosedLoop {
                variant: Some(variant),
                ..ClosedLoop::new(controller, table)
            };
            let out = dir.path().join(format!("{controller}_{variant}"));
            let ssp = closed_loop
                .write_ssp(&out, &library_search_dirs(None))
                .unwrap();
            assert!(ssp.ends_with(format!(
                "{}.ssp",
                ["QuadrotorLqr", "QuadrotorMpc"][(controller == Controller::Mpc) as usize]
            )));
            let stop = reference.end_time() + 1.0;
            let result = System::open(&ssp)
                .unwrap()
                .simulate(
                    &SystemOptions {
                        start_time: Some(0.0),
                        stop_time: Some(stop),
                        step: Some(0.01),
                        stepping: Stepping::GaussSeidel,
                        debug_logging: false,
                        stream_to: None,
                    },
                    &mut |_, _| {},
                )
                .unwrap();
            let name = format!("{controller} ({variant})");
            assert_eq!(result.stop_reason, StopReason::Completed, "{name}");
            let column = |s: &str| result.column(&format!("plant.{s}")).unwrap();
            let flown: Vec<Vec<f64>> = states.iter().map(|s| column(s)).collect();
            let time = result.time();
            // Row k holds the plant's state at time[k]; the reference there is the plan's.
            let mut worst = 0.0_f64;
            for (k, t) in time.iter().enumerate() {
                let r = reference.at(&vehicle, *t).0;
                worst = worst.max((flown[0][k] - r[0]).hypot(flown[1][k] - r[1]));
            }
            let last = time.len() - 1;
            let final_error = (flown[0][last] - GOAL[0]).hypot(flown[1][last] - GOAL[1]);
            let final_speed = flown[3][last].hypot(flown[4][last]);
            assert!(worst < 0.02, "{name}: worst position error {worst} m");
            assert!(final_error < 2e-3, "{name}: {final_error} m from the goal");
            assert!(
                final_speed < 1e-2,
                "{name}: still moving at {final_speed} m/s"
            );
            let f1 = result.column("controller.F1").unwrap();
            assert!(f1.iter().all(|f| (0.0..=5.7).contains(f)), "{name}");
        }
    }
}
