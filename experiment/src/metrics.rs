//! What a flight is judged by, computed from the master's recorded columns: load-position
//! error, time at an input limit, slack-cable time, the least clearance of the flown states
//! (never of the reference), the error of what the tracker flew on (the estimate or the
//! readings) against the plant's state, and the MPC's solve times.
//!
//! The row convention of the module documentation of [`crate::demo`] holds: row `k`'s plant state
//! is the state at `t_k`, paired with row `k + 1`'s reference (computed at `t_k`).

use quadload_master::SimulationResult;
use quadload_physics::taut::STATE_NAMES;
use quadload_planner::scenario::Scenario;

use crate::closed_loop::{Role, QP_SOLVE_TIME};
use crate::error::ExperimentError;

/// How far from a limit a thrust still counts as "at the limit" (N).
pub const LIMIT_TOL: f64 = 1e-6;

/// Metrics of one closed-loop run.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Metrics {
    pub rms_load_error: f64,
    pub max_load_error: f64,
    /// RMS distance of the load position the tracker was given (the estimator's estimate,
    /// or the sensor's reading) from the plant's (m); `None` when it flew on the truth.
    #[serde(default)]
    pub rms_estimate_error: Option<f64>,
    pub time_at_limit: f64,
    /// Minimum signed distance body-obstacle along the flown trajectory (None: no obstacles).
    pub min_clearance: Option<f64>,
    pub min_clearance_time: Option<f64>,
    pub min_clearance_body: Option<String>,
    pub min_clearance_obstacle: Option<String>,
    /// The least clearance of each body over the flight (quadrotor, load, link; None: no
    /// obstacles).
    pub clearance_by_body: Option<[f64; 3]>,
    pub slack_time: f64,
    pub qp_solve_median: Option<f64>,
    pub qp_solve_max: Option<f64>,
    /// False when the run ended early (fmi2Discard).
    pub completed: bool,
    pub final_time: f64,
}

/// A recorded column, with the component prefix (`plant.y_L`).
pub fn column(r: &SimulationResult, name: &str) -> Result<Vec<f64>, ExperimentError> {
    r.column(name)
        .ok_or_else(|| ExperimentError::MissingColumn {
            column: name.to_string(),
        })
}

/// Load-position errors `(t, |p_L - p_L_ref|)` from columns as recorded (see the module
/// documentation: row `k`'s plant state with row `k + 1`'s reference, at time `t_k`).
pub fn load_errors(
    time: &[f64],
    y_l: &[f64],
    z_l: &[f64],
    y_ref: &[f64],
    z_ref: &[f64],
) -> Vec<(f64, f64)> {
    (0..time.len().saturating_sub(1))
        .map(|k| {
            (
                time[k],
                (y_l[k] - y_ref[k + 1]).hypot(z_l[k] - z_ref[k + 1]),
            )
        })
        .collect()
}

/// The columns of the tracked point's position the tracker was given, the estimator's or
/// else the sensor's (`estimator.y_L_est`, `sensor.y_L_meas`), if the loop has either.
fn given_position(r: &SimulationResult, y: &str, z: &str) -> Option<(Vec<f64>, Vec<f64>)> {
    [(Role::Estimator, "_est"), (Role::Sensor, "_meas")]
        .into_iter()
        .find_map(|(role, suffix)| {
            let yc = r.column(&role.column(&format!("{y}{suffix}")))?;
            let zc = r.column(&role.column(&format!("{z}{suffix}")))?;
            Some((yc, zc))
        })
}

/// Errors `(t_k, |p_given - p|)` of the position the tracker was given (the estimate or the
/// reading) against the plant's, for the point whose coordinates the plant outputs as `y`,
/// `z` (`y_L`, `z_L`; the plain quadrotor's `y`, `z`). Row `k + 1` holds what the sensor and
/// the estimator gave at `t_k` (they step before the tracker and the plant, so their outputs
/// recorded after the step are those of its start), paired with row `k`'s plant state.
/// `None` when the loop has neither (the tracker on the truth).
pub fn estimate_errors(
    r: &SimulationResult,
    y: &str,
    z: &str,
) -> Result<Option<Vec<(f64, f64)>>, ExperimentError> {
    let Some((y_given, z_given)) = given_position(r, y, z) else {
        return Ok(None);
    };
    let time = r.time();
    let y_true = column(r, &Role::Plant.column(y))?;
    let z_true = column(r, &Role::Plant.column(z))?;
    Ok(Some(
        (0..time.len().saturating_sub(1))
            .map(|k| {
                let e = (y_given[k + 1] - y_true[k]).hypot(z_given[k + 1] - z_true[k]);
                (time[k], e)
            })
            .collect(),
    ))
}

/// Root mean square of `e`.
pub fn rms(e: &[f64]) -> f64 {
    if e.is_empty() {
        return 0.0;
    }
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

fn median(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut sorted = v.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    Some(if n % 2 == 1 {
        sorted[n / 2]
    } else {
        0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
    })
}

/// The flown states (plant columns) of each row.
pub fn flown_states(r: &SimulationResult) -> Result<Vec<quadload_physics::State>, ExperimentError> {
    let columns: Vec<Vec<f64>> = STATE_NAMES
        .iter()
        .map(|name| column(r, &Role::Plant.column(name)))
        .collect::<Result<_, _>>()?;
    Ok((0..r.len())
        .map(|k| quadload_physics::State::from_fn(|i, _| columns[i][k]))
        .collect())
}

/// How long `flags` held over a run stepped at `step`: the steps whose row has the flag
/// (row k >= 1 holds the state at the step's end and the command applied over it; row 0 is
/// the initial state, whose command output no step applied), times `step`. Counted, not
/// summed from the times: the master's times drift in the last bits, and 20 steps of 0.01 s
/// are 0.2 s, not 0.20000000000000018 (a limit of 0.2 s must hold for them).
pub fn held_time(flags: impl Iterator<Item = bool>, step: f64) -> f64 {
    flags.skip(1).filter(|held| *held).count() as f64 * step
}

/// The metrics of one run, stepped at `step` (s).
pub fn metrics(
    scenario: &Scenario,
    r: &SimulationResult,
    (f_min, f_max): (f64, f64),
    step: f64,
) -> Result<Metrics, ExperimentError> {
    let time = r.time();
    let errors = load_errors(
        &time,
        &column(r, &Role::Plant.column("y_L"))?,
        &column(r, &Role::Plant.column("z_L"))?,
        &column(r, &Role::Tracker.column("y_L_ref"))?,
        &column(r, &Role::Tracker.column("z_L_ref"))?,
    );
    let e: Vec<f64> = errors.iter().map(|p| p.1).collect();
    let f1 = column(r, &Role::Tracker.column("F1"))?;
    let f2 = column(r, &Role::Tracker.column("F2"))?;
    let at = |f: f64| (f - f_min).abs() <= LIMIT_TOL || (f - f_max).abs() <= LIMIT_TOL;
    let time_at_limit = held_time(f1.iter().zip(&f2).map(|(a, b)| at(*a) || at(*b)), step);
    let slack = column(r, &Role::Plant.column("cable_slack"))?;
    let slack_time = held_time(slack.iter().map(|s| *s != 0.0), step);
    let mut best: Option<(f64, f64, String, String)> = None;
    let mut by_body: Option<[f64; 3]> = None;
    let world = scenario.world();
    for (k, x) in flown_states(r)?.iter().enumerate() {
        // Each body's closest obstacle, once per state (the signed distances are most of a
        // judged run's cost); the state's clearance is the least of them, as
        // `World::clearance` gives it.
        let bodies = world.body_clearances(x);
        for (b, c) in bodies.iter().enumerate() {
            if let Some(c) = c {
                let least = by_body.get_or_insert([f64::INFINITY; 3]);
                least[b] = least[b].min(c.distance);
            }
        }
        let closest = bodies
            .into_iter()
            .flatten()
            .min_by(|a, b| a.distance.total_cmp(&b.distance));
        if let Some(c) = closest {
            if best.as_ref().is_none_or(|b| c.distance < b.0) {
                // Row k holds the state at time[k].
                best = Some((
                    c.distance,
                    time[k],
                    c.body.name().to_string(),
                    scenario.obstacles[c.obstacle].name.clone(),
                ));
            }
        }
    }
    let qp = r.column(&Role::Tracker.column(QP_SOLVE_TIME));
    let estimate = estimate_errors(r, "y_L", "z_L")?;
    Ok(Metrics {
        rms_load_error: rms(&e),
        max_load_error: e.iter().copied().fold(0.0, f64::max),
        rms_estimate_error: estimate.map(|e| rms(&e.iter().map(|p| p.1).collect::<Vec<_>>())),
        time_at_limit,
        min_clearance: best.as_ref().map(|b| b.0),
        min_clearance_time: best.as_ref().map(|b| b.1),
        min_clearance_body: best.as_ref().map(|b| b.2.clone()),
        min_clearance_obstacle: best.as_ref().map(|b| b.3.clone()),
        clearance_by_body: by_body,
        slack_time,
        qp_solve_median: qp.as_deref().and_then(median),
        qp_solve_max: qp
            .as_deref()
            .filter(|v| !v.is_empty())
            .map(|v| v.iter().copied().fold(f64::MIN, f64::max)),
        completed: r.stop_reason == quadload_master::StopReason::Completed,
        final_time: time.last().copied().unwrap_or(0.0),
    })
}

#[cfg(test)]
mod tests {
    use super::held_time;

    #[test]
    fn held_time_counts_the_steps_that_end_in_a_flagged_row_at_the_run_s_step() {
        let flags = [true, true, false, true, true, false];
        // Row 0's flag counts for nothing; rows 1, 3, 4: three steps.
        assert_eq!(held_time(flags.into_iter(), 0.02), 0.06);
        let twenty = std::iter::once(false).chain(std::iter::repeat_n(true, 20));
        assert_eq!(held_time(twenty, 0.01), 0.2);
        assert_eq!(held_time([true].into_iter(), 0.01), 0.0);
        let none = held_time(std::iter::empty(), 0.01);
        assert!(none == 0.0 && none.is_sign_positive(), "{none}");
    }
}
