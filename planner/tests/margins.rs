//! Margins in the plan (issue 27): the scenario's `[margins]` and `[envelope]` tables read
//! and refused by field, a plan under per-body margins checked independently (every body's
//! exact distance along the integrated trajectory, the tension), and zero margins the plain
//! problem bit for bit.

use quadload_physics::bodies::BodyKind;
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::robust::{Envelope, Pendulum};
use quadload_planner::scenario::{check_margins, MarginField, Scenario};
use quadload_planner::verify::{between_knots_clearance, dense_check};

fn window_text() -> String {
    let path = format!("{}/../scenarios/window.toml", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(path).unwrap()
}

fn with(table: &str) -> Result<Scenario, String> {
    Scenario::from_str(&format!("{}\n{table}\n", window_text()), "w.toml")
        .map_err(|e| e.to_string())
}

#[test]
fn the_tables_are_read_and_every_refusal_names_its_field() {
    let s = with("[margins]\nclearance = 0.02\nload = 0.1\ntension = 0.05").unwrap();
    assert_eq!(s.margins.of(BodyKind::Load), 0.1);
    assert_eq!(s.margins.of(BodyKind::Quadrotor), 0.02);
    assert_eq!(s.margins.of(BodyKind::Link), 0.02);
    assert_eq!(s.margins.tension, 0.05);
    assert_eq!(with("").unwrap().margins, Default::default());

    let e = with("[envelope]\ngust = 0.2\nnoise = 1").unwrap();
    let parts = Envelope::parse("gust=0.2,noise=1")
        .unwrap()
        .margins(Pendulum {
            l: 1.0,
            m_l: 0.08,
            g: 9.81,
        });
    assert_eq!(e.margins, parts.margins);
    assert_eq!(e.envelope.unwrap().gust, 0.2);

    for (table, needle) in [
        (
            "[margins]\nclearance = -0.1",
            "margins.clearance = -0.1: expected a finite number >= 0",
        ),
        (
            "[margins]\nload = 0.9",
            "margins.load = 0.9: expected a clearance margin in [0, 0.5] m",
        ),
        (
            "[margins]\ntension = 0.9",
            "margins.tension = 0.9: expected at most 0.7456 N",
        ),
        (
            "[margins]\nclearnce = 0.1",
            "unknown field margins.clearnce",
        ),
        (
            "[margins]\nclearance = 0.1\n[envelope]\ngust = 0.1",
            "envelope: give [margins] or [envelope], not both",
        ),
        (
            "[envelope]\nduration = 0",
            "envelope.duration = 0: expected a finite number > 0",
        ),
        ("[envelope]\ngust = 2.0", "envelope = (its rule's margin"),
    ] {
        let error = with(table).unwrap_err();
        assert!(error.contains(needle), "{table}: {error}");
    }
}

#[test]
fn a_margin_the_start_cannot_keep_is_refused_with_what_it_could() {
    let s = with("").unwrap();
    // The start's load box is 2.8 m from the wall, so 0.5 m fits; with the start moved to
    // 0.4 m from it, a load margin of 0.4 m does not.
    assert!(check_margins(
        &s,
        quadload_planner::robust::PlanMargins {
            clearance: 0.5,
            ..Default::default()
        }
    )
    .is_ok());
    let near = Scenario::from_str(
        &window_text().replacen("y_L = 0.0\nz_L = 0.0", "y_L = 2.4\nz_L = 0.0", 1),
        "near.toml",
    )
    .unwrap();
    let problem = check_margins(
        &near,
        quadload_planner::robust::PlanMargins {
            load: Some(0.4),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert_eq!(problem.field, MarginField::Clearance(Some(BodyKind::Load)));
    assert!(
        problem.expected.contains("at the start the load box is"),
        "{problem:?}"
    );
}

#[test]
fn a_plan_under_per_body_margins_keeps_each_one_along_the_flown_trajectory() {
    let margined =
        with("[margins]\nquadrotor = 0.03\nload = 0.1\nlink = 0.06\ntension = 0.05").unwrap();
    let result = plan(&margined, &PlanOptions::default()).unwrap();
    let summary = &result.summary;
    assert_eq!(summary.rejection(margined.params.link), None);
    assert_eq!(summary.margins, margined.margins);
    // The independent check, body by body (its own integration of the planned inputs).
    let check = dense_check(&margined, &result.trajectory);
    let d_min = margined.problem.d_min;
    for (b, body) in check.bodies.iter().enumerate() {
        let margin = margined.margins.of(*body);
        let at = check
            .knots
            .iter()
            .filter_map(|k| k.clearance[b])
            .map(|c| c.distance);
        let between = check
            .intervals
            .iter()
            .filter_map(|i| i.clearance[b])
            .map(|c| c.distance);
        let least_at = at.fold(f64::INFINITY, f64::min);
        let least_between = between.fold(f64::INFINITY, f64::min);
        assert!(
            least_at >= d_min + margin - 1e-6,
            "{body:?} at knots {least_at}"
        );
        assert!(
            least_between >= between_knots_clearance(d_min) + margin - 1e-6,
            "{body:?} between knots {least_between}"
        );
    }
    let t_min = 0.05 * 0.08 * 9.81 + 0.05;
    let tension = check
        .intervals
        .iter()
        .map(|i| i.min_tension.0)
        .fold(f64::INFINITY, f64::min);
    assert!(
        tension >= t_min * (1.0 - 1e-6),
        "tension {tension} < {t_min}"
    );

    // The margins cost time: the plain plan is faster, and zero margins are the plain plan.
    let plain = plan(&with("").unwrap(), &PlanOptions::default()).unwrap();
    let zero = plan(
        &with("[margins]\nclearance = 0\ntension = 0").unwrap(),
        &PlanOptions::default(),
    )
    .unwrap();
    assert_eq!(zero.trajectory.states, plain.trajectory.states);
    assert_eq!(zero.trajectory.inputs, plain.trajectory.inputs);
    let (t0, t1) = (plain.summary.final_time, summary.final_time);
    assert!(t1 > t0, "margined {t1} s against plain {t0} s");
}
