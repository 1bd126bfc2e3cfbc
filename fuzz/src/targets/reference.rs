//! `reference` and `corridor`: the readers of the planner's `reference.csv` and
//! `corridor.csv` (`quadload_reference`), then what the controller FMUs do with them at
//! initialization: the reference evaluated between and beyond its knots, the tracker's
//! per-sample schedule built along it; the corridor queried at times and turned into the
//! MPC's obstacle rows along the fixture reference.
//!
//! What must hold: refusals name the file; an accepted table is what its documentation
//! says (at least two knots, strictly increasing finite times, finite states; unit normals,
//! positive distances, knots in order) and reads back the same, bit for bit, from the text
//! its writer makes.

use std::path::Path;
use std::sync::OnceLock;

use quadload_control::schedule::{Schedule, TrackerSettings};
use quadload_physics::bodies::BodyKind;
use quadload_physics::{Params, State};
use quadload_reference::corridor::{Corridor, UNIT_TOLERANCE};
use quadload_reference::Reference;

use super::{text, Format, Outcome, Target, TIME_LIMIT_SECONDS};

const ORIGIN: &str = "fuzz.csv";

const REFERENCE_HEADERS: &[&str] = &[
    "time",
    "y_L",
    "z_L",
    "phi_L",
    "phi_Q",
    "dy_L",
    "dz_L",
    "dphi_L",
    "dphi_Q",
    "F1",
    "F2",
    "T",
    "time,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q,F1,F2,T\n",
    ",",
    "\n",
    "\r\n",
    " ",
    ",,",
    "\t",
];

pub const REFERENCE: Target = Target {
    name: "reference",
    about: "reference.csv reader, then the reference at times between and beyond its knots, its CSV and CombiTimeTable round trip, the trackers' schedule along it",
    format: Format::Text,
    dictionary: REFERENCE_HEADERS,
    time_limit_seconds: TIME_LIMIT_SECONDS,
    run: run_reference,
};

pub const CORRIDOR: Target = Target {
    name: "corridor",
    about: "corridor.csv reader, then bracketing and nearest knots, lines at times, body vertices, the CSV round trip, the MPC's obstacle rows along the fixture reference",
    format: Format::Text,
    dictionary: &[
        "body,g_y_pos,g_z_pos,g_y_neg,g_z_neg\n", "knot,time\n",
        "time,knot,body,obstacle,n_y,n_z,offset,distance\n", "body", "g_y_pos", "g_z_pos",
        "g_y_neg", "g_z_neg", "knot", "time", "obstacle", "n_y", "n_z", "offset", "distance",
        "quadrotor", "load", "link", "1.0,0.0", "0.6,0.8", ",", "\n", " ",
    ],
    time_limit_seconds: TIME_LIMIT_SECONDS,
    run: run_corridor,
};

/// The fixture reference the corridor seeds belong to (`fixtures/reference.csv`).
pub(crate) fn fixture_reference() -> &'static Reference {
    static FIXTURE: OnceLock<Reference> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        Reference::load(&Path::new(crate::CRATE_DIR).join("fixtures/reference.csv"))
            .expect("the fixture reference reads")
    })
}

fn run_reference(bytes: &[u8]) -> Outcome {
    let text = text(bytes);
    let reference = match Reference::parse(&text, ORIGIN) {
        Ok(reference) => reference,
        Err(error) => {
            let message = error.to_string();
            assert!(message.starts_with(ORIGIN), "names the file: {message}");
            return Outcome::refused(message);
        }
    };
    let n = reference.times.len();
    assert!(n >= 2, "a reference of {n} knots accepted");
    assert_eq!(reference.states.len(), n, "one state per knot");
    assert_eq!(reference.inputs.len(), n, "one input per knot");
    assert!(
        reference.times.windows(2).all(|w| w[0] < w[1]),
        "times must increase"
    );
    assert!(
        reference
            .states
            .iter()
            .all(|x| x.iter().all(|v| v.is_finite()))
            && reference
                .inputs
                .iter()
                .all(|u| u.iter().all(|v| v.is_finite()))
            && reference.times.iter().all(|t| t.is_finite()),
        "non-finite numbers accepted"
    );

    let params = Params::default();
    let written = reference.to_csv(&params);
    let back = Reference::parse(&written, ORIGIN).expect("the writer's table reads back");
    assert!(
        same_bits(&back, &reference),
        "reference.csv must round-trip to the last bit"
    );
    let _ = reference.to_combi_time_table(&params);

    let (start, end) = (reference.start_time(), reference.end_time());
    for fraction in [-0.5, 0.0, 1e-9, 0.25, 0.5, 0.999_999, 1.0, 1.5] {
        let t = start + fraction * (end - start);
        if t.is_finite() {
            let _ = reference.at(&params, t);
        }
    }
    for k in 0..n.min(8) {
        let (x, u) = reference.at(&params, reference.times[k]);
        if k + 1 < n {
            assert_eq!(u, reference.inputs[k], "the input held from knot {k}");
            if x.iter().all(|v| v.is_finite()) {
                assert_eq!(x, reference.states[k], "the state at knot {k}");
            }
        }
    }

    // What the controller FMUs do with the table at initialization.
    let _ = Schedule::new(&reference, TrackerSettings::default());
    Outcome::Accepted
}

/// Equal to the last bit (f64 `==` would take 0.0 for -0.0).
fn same_bits(a: &Reference, b: &Reference) -> bool {
    let bits = |r: &Reference| -> Vec<u64> {
        r.times
            .iter()
            .copied()
            .chain(r.states.iter().flat_map(|x| x.iter().copied()))
            .chain(r.inputs.iter().flat_map(|u| u.iter().copied()))
            .map(f64::to_bits)
            .collect()
    };
    bits(a) == bits(b)
}

fn run_corridor(bytes: &[u8]) -> Outcome {
    let text = text(bytes);
    let corridor = match Corridor::parse(&text, ORIGIN) {
        Ok(corridor) => corridor,
        Err(error) => {
            let message = error.to_string();
            assert!(message.starts_with(ORIGIN), "names the file: {message}");
            return Outcome::refused(message);
        }
    };
    assert!(
        !corridor.knots.is_empty(),
        "a corridor without knots accepted"
    );
    assert!(
        corridor.knots.windows(2).all(|w| w[0].time < w[1].time),
        "knot times must increase"
    );
    for knot in &corridor.knots {
        for line in &knot.lines {
            let length = line.normal[0].hypot(line.normal[1]);
            assert!(
                (length - 1.0).abs() <= UNIT_TOLERANCE,
                "a normal of length {length} accepted"
            );
            assert!(line.distance > 0.0, "distance {} accepted", line.distance);
            assert!(line.offset.is_finite(), "offset {} accepted", line.offset);
        }
    }
    for g in corridor.half_extents.iter().flatten().flatten() {
        assert!(g.is_finite() && *g >= 0.0, "half extent {g} accepted");
    }

    let written = corridor.to_csv();
    let back = Corridor::parse(&written, ORIGIN).expect("the writer's corridor reads back");
    assert_eq!(back, corridor, "corridor.csv must round-trip");

    let first = corridor.knots[0].time;
    let last = corridor.knots[corridor.knots.len() - 1].time;
    let params = Params::default();
    for t in [first - 1.0, first, 0.5 * (first + last), last, last + 1.0] {
        if !t.is_finite() {
            continue;
        }
        let (a, b) = corridor.bracketing_knots(t);
        assert!(a <= b && b < corridor.knots.len(), "knots ({a}, {b})");
        let nearest = corridor.nearest_knot(t);
        assert!(nearest == a || nearest == b, "nearest knot {nearest}");
        for body in BodyKind::ALL {
            let _ = corridor.lines_at(t, body).count();
            let _ = corridor.vertices(body, &params, &State::zeros());
        }
    }
    // What the MPC does with a corridor at initialization.
    let settings = TrackerSettings {
        obstacle_constraints: true,
        ..TrackerSettings::default()
    };
    let _ = Schedule::with_corridor(fixture_reference(), settings, Some(&corridor));
    Outcome::Accepted
}
