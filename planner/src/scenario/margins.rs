//! Whether a scenario can keep given margins ([`crate::robust::PlanMargins`]): finite,
//! non-negative, the clearance margin at most [`MAX_CLEARANCE_MARGIN`] and kept by every body
//! at the start and the goal, the tension margin only for a cable and within the tension the
//! cable has at rest there (the plan starts and ends at rest, so it cannot keep more).

use quadload_physics::bodies::BodyKind;

use super::model::Scenario;
use crate::geometry::signed_distance;
use crate::robust::{PlanMargins, MAX_CLEARANCE_MARGIN};
use crate::vehicle::PlannedVehicle;

/// Which margin a [`MarginProblem`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarginField {
    /// The common clearance margin, or a body's own (`Some(body)`).
    Clearance(Option<BodyKind>),
    Tension,
}

/// A margin the scenario cannot keep: its value and what was expected (the caller names
/// the field or the option).
#[derive(Clone, Debug, PartialEq)]
pub struct MarginProblem {
    pub field: MarginField,
    pub value: f64,
    pub expected: String,
}

/// Checks `margins` against `scenario` (module documentation).
pub fn check_margins<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    margins: PlanMargins,
) -> Result<(), MarginProblem> {
    let clearance = |body: Option<BodyKind>, expected: String| MarginProblem {
        field: MarginField::Clearance(body),
        value: body.map_or(margins.clearance, |b| margins.of(b)),
        expected,
    };
    let tension = |expected: String| MarginProblem {
        field: MarginField::Tension,
        value: margins.tension,
        expected,
    };
    let own = |b: BodyKind| match b {
        BodyKind::Quadrotor => margins.quadrotor,
        BodyKind::Load => margins.load,
        BodyKind::Link => margins.link,
    };
    let given = std::iter::once((None, margins.clearance)).chain(
        BodyKind::ALL
            .iter()
            .filter_map(|&b| own(b).map(|m| (Some(b), m))),
    );
    for (body, value) in given {
        if !(value.is_finite() && (0.0..=MAX_CLEARANCE_MARGIN).contains(&value)) {
            return Err(clearance(
                body,
                format!("a clearance margin in [0, {MAX_CLEARANCE_MARGIN}] m"),
            ));
        }
        if let Some(b) = body {
            if !scenario.bodies.iter().any(|(kind, _)| *kind == b) {
                return Err(clearance(
                    body,
                    format!("no margin: the vehicle has no {} body", b.name()),
                ));
            }
        }
    }
    if !(margins.tension.is_finite() && margins.tension >= 0.0) {
        return Err(tension("a tension margin >= 0 N".into()));
    }
    let t_min = scenario.params.t_min(scenario.bounds.t_min);
    if t_min.is_none() && margins.tension > 0.0 {
        return Err(tension(
            "0: the vehicle has no cable (a rod, or no load)".into(),
        ));
    }
    let hover = scenario.params.hover_input();
    for (which, x) in [("start", &scenario.start), ("goal", &scenario.goal)] {
        if let Some(t_min) = t_min {
            let at_rest = scenario
                .params
                .cable_tension(&(*x).into(), &hover.into())
                .unwrap_or(f64::INFINITY);
            if t_min + margins.tension > at_rest {
                return Err(tension(format!(
                    "at most {:.4} N: at rest at the {which} the cable holds {at_rest:.4} N, \
                     and T_min = {t_min:.4} N plus the margin must not exceed it",
                    (at_rest - t_min).max(0.0)
                )));
            }
        }
        let world = scenario.world();
        for (body, polygon) in &world.body_polygons(x) {
            let least = scenario.problem.d_min + margins.of(*body);
            for obstacle in &scenario.obstacles {
                let distance = signed_distance(polygon, &obstacle.polygon);
                if distance < least {
                    let field = own(*body).map(|_| *body);
                    return Err(clearance(
                        field,
                        format!(
                            "at most {:.4} m: at the {which} the {} box is {distance:.4} m from \
                         {:?}, and d_min = {} m plus the margin must not exceed it",
                            (distance - scenario.problem.d_min).max(0.0),
                            body.name(),
                            obstacle.name,
                            scenario.problem.d_min
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}
