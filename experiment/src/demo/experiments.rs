//! The demo's experiments as data: the paper's two stress tests and the nominal case.

use quadload_planner::scenario::Scenario;

/// The paper's stress tests, and the nominal case they are measured against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ExperimentKind {
    /// The plan's input limits.
    Nominal,
    /// `F_max` = 0.85 x the reference's peak rotor thrust, rounded to 0.01 N.
    Tight,
    /// The plant's load 10% heavier than the controllers' model.
    Heavy,
}

impl ExperimentKind {
    pub const ALL: [ExperimentKind; 3] = [
        ExperimentKind::Nominal,
        ExperimentKind::Tight,
        ExperimentKind::Heavy,
    ];

    /// The name in file names and the report (`nominal`, `tight`, `heavy`).
    pub fn name(self) -> &'static str {
        match self {
            ExperimentKind::Nominal => "nominal",
            ExperimentKind::Tight => "tight",
            ExperimentKind::Heavy => "heavy",
        }
    }
}

/// Share of the reference's peak rotor thrust left in the tight experiment.
pub const TIGHT_SHARE: f64 = 0.85;
/// The heavy experiment's plant load mass over the controllers' model's.
pub const HEAVY_FACTOR: f64 = 1.1;

/// What one experiment changes: the limits and the plant's load mass.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentSpec {
    pub kind: ExperimentKind,
    pub title: String,
    pub f_min: f64,
    pub f_max: f64,
    pub plant_m_l: f64,
    pub model_m_l: f64,
}

/// The experiments of a scenario whose reference peaks at `peak_thrust` (N).
pub fn experiments(scenario: &Scenario, peak_thrust: f64) -> Vec<ExperimentSpec> {
    let bounds = &scenario.bounds;
    let m_l = scenario.params.m_l;
    let f_tight = tight_limit(peak_thrust);
    ExperimentKind::ALL
        .iter()
        .map(|&kind| {
            let (title, f_max, plant_m_l) = match kind {
                ExperimentKind::Nominal => (
                    format!(
                        "the plan's input limits F in [{}, {}] N",
                        bounds.f_min, bounds.f_max
                    ),
                    bounds.f_max,
                    m_l,
                ),
                ExperimentKind::Tight => (
                    format!("tighter input limits: F_max = 0.85 x the reference's peak thrust {peak_thrust:.3} N = {f_tight:.2} N"),
                    f_tight,
                    m_l,
                ),
                ExperimentKind::Heavy => (
                    format!(
                        "heavier load: plant m_L = 1.1 x {m_l} = {:.3} kg, controllers' model {m_l} kg",
                        HEAVY_FACTOR * m_l
                    ),
                    bounds.f_max,
                    HEAVY_FACTOR * m_l,
                ),
            };
            ExperimentSpec {
                kind,
                title,
                f_min: bounds.f_min,
                f_max,
                plant_m_l,
                model_m_l: m_l,
            }
        })
        .collect()
}

/// The tight experiment's upper thrust limit: [`TIGHT_SHARE`] of the peak, to 0.01 N.
pub fn tight_limit(peak_thrust: f64) -> f64 {
    (TIGHT_SHARE * peak_thrust * 100.0).round() / 100.0
}
