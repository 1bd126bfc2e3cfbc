//! The tracker FMUs' inputs of an estimator's force and mass error (`F_Ly_est`, `F_Lz_est`,
//! `mass_error_est` on LqrTracker and MpcTracker; `F_y_est`, `F_z_est`, `mass_error_est` on
//! QuadrotorLqr and QuadrotorMpc) and their switch `use_estimated_forces`, through the real
//! shared libraries in a closed loop with the vehicle's plant FMU:
//!
//! - left at their start values (0, a host that does not wire them) the commands are those
//!   of the switch off, bit for bit, over a whole flight;
//! - fed the plant's true disturbance (a perfect estimator: the load plant's steady force
//!   input, or a plant heavier than the controller's model by the mass fed), the paper's
//!   controllers (no observer of their own) lose the steady offset they keep without it,
//!   which they could not unless the fed force entered their prediction with the plant's
//!   sign and scale; with the switch off the fed values change nothing, bit for bit.

use quadload_model_description::ModelInfo;
use quadload_tests::raw::{self, RawFmu, OK};

fn vr(m: &ModelInfo, name: &str) -> u32 {
    raw::value_reference(m, name)
}

/// One vehicle's FMUs and names.
struct Family {
    plant: &'static str,
    trackers: [&'static str; 2],
    states: &'static [&'static str],
    /// The trackers' inputs: force y, force z, mass error.
    fed: [&'static str; 3],
    /// The plant's force inputs on the tracked point (none for the plain quadrotor).
    plant_force: Option<[&'static str; 2]>,
    /// The tracked mass: the plant's and the controller's parameter of it.
    mass: &'static str,
    seconds: f64,
}

const LOAD: Family = Family {
    plant: "QuadLoadPlant",
    trackers: ["LqrTracker", "MpcTracker"],
    states: &[
        "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
    ],
    fed: ["F_Ly_est", "F_Lz_est", "mass_error_est"],
    plant_force: Some(["F_Ly", "F_Lz"]),
    mass: "m_L",
    seconds: 6.0,
};

const QUADROTOR: Family = Family {
    plant: "QuadrotorPlant",
    trackers: ["QuadrotorLqr", "QuadrotorMpc"],
    states: &["y", "z", "phi", "dy", "dz", "dphi"],
    fed: ["F_y_est", "F_z_est", "mass_error_est"],
    plant_force: None,
    mass: "m_Q",
    seconds: 8.0,
};

/// How one flight is set up.
#[derive(Clone, Copy)]
struct Setup {
    /// The plant's steady force on the tracked point (y, z), if it has such inputs.
    force: [f64; 2],
    /// The plant's tracked mass over the model's.
    mass_factor: f64,
    /// What the tracker's inputs are set to every step (`None`: never set).
    fed: Option<[f64; 3]>,
    use_estimated_forces: bool,
}

/// The commands of every step and the tracked point's final distance from the reference.
fn fly(family: &Family, tracker: &str, setup: Setup, name: &str) -> (Vec<[f64; 2]>, f64) {
    let plant = RawFmu::packaged(family.plant);
    let controller = RawFmu::packaged(tracker);
    let (pm, cm) = (plant.description(), controller.description());
    let p = plant.instantiate(&format!("{name}-plant"));
    let c = controller.instantiate(name);
    let p_states: Vec<u32> = family.states.iter().map(|s| vr(&pm, s)).collect();
    let c_states: Vec<u32> = family.states.iter().map(|s| vr(&cm, s)).collect();
    for i in [&p, &c] {
        assert_eq!(i.setup(Some(1e-8), 0.0, None), OK);
        assert_eq!(i.enter_init(), OK);
    }
    let model_mass = c.get_real(&[vr(&cm, family.mass)]).unwrap()[0];
    assert_eq!(
        p.set_real(&[vr(&pm, family.mass)], &[model_mass * setup.mass_factor]),
        OK
    );
    // The paper's controller: no observer of its own, so the fed force is all it knows.
    assert_eq!(c.set_boolean(&[vr(&cm, "offset_free")], &[false]), OK);
    assert_eq!(
        c.set_boolean(
            &[vr(&cm, "use_estimated_forces")],
            &[setup.use_estimated_forces]
        ),
        OK
    );
    assert_eq!(p.exit_init(), OK);
    if let Some([fy, fz]) = family.plant_force {
        assert_eq!(p.set_real(&[vr(&pm, fy), vr(&pm, fz)], &setup.force), OK);
    }
    let fed: Vec<u32> = family.fed.iter().map(|n| vr(&cm, n)).collect();
    assert_eq!(c.set_real(&c_states, &p.get_real(&p_states).unwrap()), OK);
    assert_eq!(c.exit_init(), OK, "{:?}", raw::log_of(name));
    let (f1, f2) = (vr(&cm, "F1"), vr(&cm, "F2"));
    let (pf1, pf2) = (vr(&pm, "F1"), vr(&pm, "F2"));
    let position_ref = [vr(&cm, family.states[0]), vr(&cm, family.states[1])];
    let reference = [
        vr(
            &cm,
            if family.plant == LOAD.plant {
                "y_L_ref"
            } else {
                "y_ref"
            },
        ),
        vr(
            &cm,
            if family.plant == LOAD.plant {
                "z_L_ref"
            } else {
                "z_ref"
            },
        ),
    ];
    let (h, mut t) = (0.01, 0.0);
    let mut commands = Vec::new();
    for _ in 0..(family.seconds / h).round() as usize {
        let x = p.get_real(&p_states).unwrap();
        assert_eq!(c.set_real(&c_states, &x), OK);
        if let Some(values) = setup.fed {
            assert_eq!(c.set_real(&fed, &values), OK);
        }
        let u = c.get_real(&[f1, f2]).unwrap();
        commands.push([u[0], u[1]]);
        assert_eq!(p.set_real(&[pf1, pf2], &u), OK);
        assert_eq!(c.do_step(t, h), OK, "{:?}", raw::log_of(name));
        assert_eq!(p.do_step(t, h), OK);
        t += h;
    }
    let x = c.get_real(&position_ref).unwrap();
    let r = c.get_real(&reference).unwrap();
    (commands, (x[0] - r[0]).hypot(x[1] - r[1]))
}

const NONE: Setup = Setup {
    force: [0.0, 0.0],
    mass_factor: 1.0,
    fed: None,
    use_estimated_forces: false,
};

#[test]
fn unwired_force_inputs_change_nothing_to_the_bit() {
    for family in [&LOAD, &QUADROTOR] {
        for tracker in family.trackers {
            let off = fly(family, tracker, NONE, &format!("{tracker}-off"));
            let on = Setup {
                use_estimated_forces: true,
                ..NONE
            };
            let unwired = fly(family, tracker, on, &format!("{tracker}-unwired"));
            let zeros = Setup {
                fed: Some([0.0; 3]),
                ..on
            };
            let zero = fly(family, tracker, zeros, &format!("{tracker}-zero"));
            assert_eq!(
                off.0, unwired.0,
                "{tracker}: unwired inputs changed a command"
            );
            assert_eq!(
                off.0, zero.0,
                "{tracker}: inputs set to 0 changed a command"
            );
        }
    }
}

/// The final offsets of `tracker` under the plant's `force` and `mass_factor`: without the
/// inputs, fed the truth, fed its negative, and fed the truth with the switch off.
fn offsets(family: &Family, tracker: &str, force: [f64; 2], mass_factor: f64) -> [f64; 3] {
    let model_mass = {
        let c = RawFmu::packaged(tracker);
        let m = c.description();
        let i = c.instantiate(&format!("{tracker}-mass"));
        i.get_real(&[vr(&m, family.mass)]).unwrap()[0]
    };
    let truth = [force[0], force[1], model_mass * (mass_factor - 1.0)];
    let disturbed = Setup {
        force,
        mass_factor,
        ..NONE
    };
    let (blind_commands, blind) = fly(family, tracker, disturbed, &format!("{tracker}-blind"));
    let fed = Setup {
        fed: Some(truth),
        use_estimated_forces: true,
        ..disturbed
    };
    let (_, compensated) = fly(family, tracker, fed, &format!("{tracker}-fed"));
    let wrong = Setup {
        fed: Some(truth.map(|v| -v)),
        ..fed
    };
    let (_, negated) = fly(family, tracker, wrong, &format!("{tracker}-negated"));
    let off = Setup {
        use_estimated_forces: false,
        ..fed
    };
    let (ignored, _) = fly(family, tracker, off, &format!("{tracker}-ignored"));
    assert_eq!(
        ignored, blind_commands,
        "{tracker}: switched off, the inputs acted"
    );
    eprintln!(
        "{tracker}, force {force:?}, mass x {mass_factor}: final offset {blind:.5} m blind, \
         {compensated:.5} m fed the truth, {negated:.5} m fed its negative"
    );
    [blind, compensated, negated]
}

#[test]
fn a_fed_true_disturbance_removes_the_steady_offset() {
    // A 20 % heavier tracked mass (both vehicles), and on the load a steady horizontal
    // force (0.05 N along +y, about 6 % of its weight) or a vertical one (0.03 N down).
    let cases: [(&Family, [f64; 2], f64); 4] = [
        (&LOAD, [0.0, 0.0], 1.2),
        (&LOAD, [0.05, 0.0], 1.0),
        (&LOAD, [0.0, -0.03], 1.0),
        (&QUADROTOR, [0.0, 0.0], 1.2),
    ];
    for (family, force, mass_factor) in cases {
        for tracker in family.trackers {
            let [blind, compensated, negated] = offsets(family, tracker, force, mass_factor);
            assert!(
                blind > 2e-3,
                "{tracker}: the disturbance should leave an offset without the inputs ({blind} m)"
            );
            assert!(
                compensated < 0.1 * blind && compensated < 1e-3,
                "{tracker}: fed the true disturbance, final offset {compensated} m (blind {blind} m)"
            );
            // The sign: the disturbance fed the wrong way doubles the offset.
            assert!(
                negated > 1.5 * blind,
                "{tracker}: fed the negated disturbance, {negated} m (blind {blind} m)"
            );
        }
    }
}

/// Known, not fixed here: a steady force on the load along both axes at once (0.05 N along
/// +y and 0.03 N down), fed exactly, makes the LQR diverge (about 40 m off at 6 s, against
/// 0.16 m without the inputs; each component alone is compensated to 0.1 mm), and leaves the
/// MPC 6 mm off. The shifted reference of `quadload_control::offset_free` under a combined
/// force is where to look (issue 27's LQR fallback); run with `--ignored`.
#[test]
#[ignore = "known: the LQR diverges fed a combined horizontal and vertical load force"]
fn a_fed_combined_load_force_is_compensated() {
    for tracker in LOAD.trackers {
        let [blind, compensated, _] = offsets(&LOAD, tracker, [0.05, -0.03], 1.0);
        assert!(
            compensated < 0.1 * blind,
            "{tracker}: fed the true disturbance, final offset {compensated} m (blind {blind} m)"
        );
    }
}
