//! The LQR tracker FMU's guard (issue 27, item 4) through the real shared library: a
//! measurement far beyond the linearization's reach starts the hover-and-hold fallback and
//! logs it through the host's logger once per episode (not once per sample), a flight on its
//! reference logs nothing, and the command stays within the rotor limits.

use quadload_model_description::ModelInfo;
use quadload_tests::raw::{self, RawFmu, OK};

const STATES: [&str; 8] = [
    "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
];
const MESSAGE: &str = "beyond the LQR's reach";

fn vr(m: &ModelInfo, name: &str) -> u32 {
    raw::value_reference(m, name)
}

fn episodes(instance: &str) -> usize {
    raw::log_of(instance)
        .iter()
        .filter(|l| l.message.contains(MESSAGE))
        .count()
}

#[test]
fn the_fallback_is_logged_once_per_episode_and_never_on_the_reference() {
    let fmu = RawFmu::packaged("LqrTracker");
    let m = fmu.description();
    let states: Vec<u32> = STATES.iter().map(|s| vr(&m, s)).collect();
    let (f1, f2, f_max) = (vr(&m, "F1"), vr(&m, "F2"), vr(&m, "F_max"));
    // A reference hovering at the origin for 10 s.
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("hover.csv");
    let rest = "0,0,0,0,0,0,0,0,2.8449,2.8449,0.78";
    std::fs::write(
        &reference,
        format!(
            "time,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q,F1,F2,T\n0,{rest}\n5,{rest}\n10,{rest}\n"
        ),
    )
    .unwrap();
    let i = fmu.instantiate("guard");
    assert_eq!(i.setup(None, 0.0, None), OK);
    assert_eq!(i.enter_init(), OK);
    let path = reference.display().to_string();
    assert_eq!(i.set_string(&[vr(&m, "reference")], &[&path]), OK);
    assert_eq!(i.exit_init(), OK, "{:?}", raw::log_of("guard"));
    let limit = i.get_real(&[f_max]).unwrap()[0];
    let at_rest = [0.0; 8];
    let far = [3.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let mut t = 0.0;
    let mut fly = |state: &[f64; 8], samples: usize| {
        for _ in 0..samples {
            assert_eq!(i.set_real(&states, state), OK);
            let u = i.get_real(&[f1, f2]).unwrap();
            assert!(
                u.iter().all(|f| f.is_finite() && (0.0..=limit).contains(f)),
                "{u:?}"
            );
            assert_eq!(i.do_step(t, 0.01), OK);
            t += 0.01;
        }
    };
    fly(&at_rest, 5);
    assert_eq!(episodes("guard"), 0, "on the reference");
    fly(&far, 20);
    assert_eq!(
        episodes("guard"),
        1,
        "one episode, twenty samples out of reach"
    );
    fly(&at_rest, 10);
    fly(&far, 5);
    assert_eq!(episodes("guard"), 2, "back within reach, then out again");
    let line = raw::log_of("guard")
        .into_iter()
        .find(|l| l.message.contains(MESSAGE))
        .unwrap();
    assert!(
        line.message.contains("m from the reference's"),
        "{}",
        line.message
    );
}
