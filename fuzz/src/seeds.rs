//! The FMU-state seeds: real `Model::serialize` payloads of the plant and of both trackers
//! at points of a flight (instantiated, initialized, mid-flight, past the reference's end;
//! the plant taut, slack and as a rigid rod; the trackers in their variants), written by
//! `quadload-fuzz write-state-seeds` into `corpus/*-state/`.
//!
//! What must hold: each seed is a state the model itself wrote, so it reads back and
//! serializes to the same bytes; the trackers' seeds name `fixtures/reference.csv` (and the
//! MPC's `fixtures/corridor.csv`) relative to this crate's folder, so they must be made and
//! read with that folder as the working directory.

use quadload_fmi_export::{Logger, Model};
use quadload_fmu_controller::{lqr_description, mpc_description, Lqr, MpcLaw, TrackerModel};
use quadload_plant::model_description::vr as plant_vr;
use quadload_plant::PlantModel;

use crate::targets::state::{environment, serialized};

/// The trackers' reference, relative to this crate's folder.
pub const FIXTURE_REFERENCE: &str = "fixtures/reference.csv";
/// The MPC's corridor, relative to this crate's folder.
pub const FIXTURE_CORRIDOR: &str = "fixtures/corridor.csv";

/// A named seed payload of one state target.
pub struct Seed {
    pub target: &'static str,
    pub name: String,
    pub bytes: Vec<u8>,
}

/// Every state seed, made now (the working directory must be this crate's folder).
pub fn state_seeds() -> Result<Vec<Seed>, String> {
    let mut seeds = plant_seeds()?;
    seeds.extend(tracker_seeds::<Lqr>(
        "lqr-state",
        &[("mode1", 1), ("mode2", 2)],
    )?);
    seeds.extend(tracker_seeds::<MpcLaw>(
        "mpc-state",
        &[("n20", 20), ("n5", 5)],
    )?);
    Ok(seeds)
}

fn plant_seeds() -> Result<Vec<Seed>, String> {
    let log = Logger::silent();
    let mut seeds = Vec::new();
    let mut add = |name: &str, model: &PlantModel| {
        seeds.push(Seed {
            target: "plant-state",
            name: name.to_string(),
            bytes: serialized(model),
        })
    };
    let fail =
        |what: &'static str| move |e: quadload_fmi_export::ModelError| format!("plant {what}: {e}");
    let fresh = PlantModel::instantiate(&environment(), &log).map_err(fail("instantiate"))?;
    add("instantiated", &fresh);

    for rigid_rod in [false, true] {
        let mut plant = fresh.clone();
        plant
            .set_boolean(plant_vr::RIGID_ROD, rigid_rod)
            .map_err(fail("rigid_rod"))?;
        plant.setup_experiment(None, 0.0).map_err(fail("setup"))?;
        plant
            .exit_initialization(&log)
            .map_err(fail("initialize"))?;
        let link = if rigid_rod { "rod" } else { "cable" };
        add(&format!("{link}-initialized"), &plant);
        // Up and sideways, then the rotors pull down: the cable goes slack, the rod pushes.
        let mut t = 0.0;
        for (f1, f2, steps, label) in [(3.2, 3.0, 30, "climbing"), (-1.0, -1.0, 30, "thrust-cut")] {
            plant.set_real(plant_vr::F1, f1).map_err(fail("F1"))?;
            plant.set_real(plant_vr::F2, f2).map_err(fail("F2"))?;
            for _ in 0..steps {
                plant
                    .do_step(t, 0.01, &log)
                    .map_err(|e| format!("plant step at {t}: {e:?}"))?;
                t += 0.01;
            }
            add(&format!("{link}-{label}"), &plant);
        }
    }
    Ok(seeds)
}

fn tracker_seeds<L: quadload_fmu_controller::Law<8, 2>>(
    target: &'static str,
    variants: &[(&str, i32)],
) -> Result<Vec<Seed>, String> {
    let log = Logger::silent();
    let mut seeds = Vec::new();
    let fail = |what: &'static str| {
        move |e: quadload_fmi_export::ModelError| format!("{target} {what}: {e}")
    };
    let fresh =
        TrackerModel::<L>::instantiate(&environment(), &log).map_err(fail("instantiate"))?;
    seeds.push(Seed {
        target,
        name: "instantiated".into(),
        bytes: serialized(&fresh),
    });
    let is_mpc = target == "mpc-state";
    for &(variant, setting) in variants {
        let mut tracker = fresh.clone();
        if is_mpc {
            tracker
                .set_string(mpc_description::vr::REFERENCE, FIXTURE_REFERENCE)
                .map_err(fail("reference"))?;
            tracker
                .set_string(mpc_description::vr::CORRIDOR, FIXTURE_CORRIDOR)
                .map_err(fail("corridor"))?;
            tracker
                .set_integer(mpc_description::vr::N, setting)
                .map_err(fail("N"))?;
        } else {
            tracker
                .set_string(lqr_description::vr::REFERENCE, FIXTURE_REFERENCE)
                .map_err(fail("reference"))?;
            tracker
                .set_integer(lqr_description::vr::LQR_MODE, setting)
                .map_err(fail("lqr_mode"))?;
        }
        let reference = crate::targets::fixture_reference();
        let t0 = reference.start_time();
        tracker.setup_experiment(None, t0).map_err(fail("setup"))?;
        tracker
            .exit_initialization(&log)
            .map_err(fail("initialize"))?;
        seeds.push(Seed {
            target,
            name: format!("{variant}-initialized"),
            bytes: serialized(&tracker),
        });
        // Measurements a little off the reference, one sample per step, to past its end.
        let params = quadload_physics::Params::default();
        let end = reference.end_time();
        let mut t = t0;
        let mut step = 0;
        while t < end + 0.1 {
            let (x, _) = reference.at(&params, t);
            for (i, value) in x.iter().enumerate() {
                // The measured states are the first eight Real variables of both trackers.
                tracker
                    .set_real(i as u32, value + 0.01 * (step as f64 * 0.7).sin())
                    .map_err(fail("measurement"))?;
            }
            let _ = tracker.get_real(lqr_description::vr::F1);
            tracker
                .do_step(t, 0.01, &log)
                .map_err(|e| format!("{target} step at {t}: {e:?}"))?;
            t = t0 + (step + 1) as f64 * 0.01;
            step += 1;
            if step == 5 || step == 20 {
                seeds.push(Seed {
                    target,
                    name: format!("{variant}-flying-{step}"),
                    bytes: serialized(&tracker),
                });
            }
        }
        seeds.push(Seed {
            target,
            name: format!("{variant}-past-end"),
            bytes: serialized(&tracker),
        });
    }
    Ok(seeds)
}
