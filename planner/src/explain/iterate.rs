//! What the solver's last iterate misses, in the world's terms: the deepest overlap or the
//! closest approach at its knots by exact geometry, the worst dynamics, tension and pitch rows
//! of the NLP, and the world's narrowest crossing when it is tight.

use super::crossing;
use crate::nlp::{ObcaNlp, RowLabel};
use crate::scenario::Scenario;
use crate::vehicle::PlannedVehicle;
use crate::world::ObstacleIndex;

/// What the solver's last iterate `z` of `nlp` misses, the worst of each kind, in the
/// world's terms (exact geometry at the iterate's knots; the NLP's own rows for the
/// dynamics, the tension and the pitch), and, with `crossing_too`, the world's narrowest
/// crossing when it is tight (pairwise over the obstacles between start and goal: 0.3 s on a
/// map of 2000, too long once the planning budget has run out).
pub fn last_iterate<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    nlp: &ObcaNlp<V, NX, NU, NR>,
    z: &[f64],
    crossing_too: bool,
) -> String {
    use quadload_ipopt::Problem;
    let m = nlp.num_constraints();
    let (mut xl, mut xu, mut gl, mut gu) = (
        vec![0.0; nlp.num_variables()],
        vec![0.0; nlp.num_variables()],
        vec![0.0; m],
        vec![0.0; m],
    );
    nlp.bounds(&mut xl, &mut xu, &mut gl, &mut gu);
    let mut g = vec![0.0; m];
    nlp.constraints(z, &mut g);
    let h = z[crate::nlp::Layout::H];
    let mut worst_dynamics: Option<(f64, usize, usize)> = None;
    let mut worst_tension: Option<(f64, usize, f64)> = None;
    let mut worst_pitch: Option<(f64, usize)> = None;
    for row in 0..m {
        let miss = (gl[row] - g[row]).max(g[row] - gu[row]);
        if miss.is_nan() || miss <= 1e-6 {
            continue;
        }
        match nlp.row_label(row) {
            RowLabel::Dynamics { interval, state } if worst_dynamics.is_none_or(|w| miss > w.0) => {
                worst_dynamics = Some((miss, interval, state));
            }
            RowLabel::Tension { interval } if worst_tension.is_none_or(|w| miss > w.0) => {
                worst_tension = Some((miss, interval, g[row]));
            }
            RowLabel::Pitch { interval } if worst_pitch.is_none_or(|w| miss > w.0) => {
                worst_pitch = Some((miss, interval));
            }
            _ => {}
        }
    }
    let mut parts = Vec::new();
    let world = scenario.world();
    let index = ObstacleIndex::new(
        &scenario.obstacles,
        scenario.bounds.world_y,
        scenario.bounds.world_z,
    );
    let mut deepest: Option<(f64, usize, &'static str, usize)> = None;
    for k in 0..=nlp.layout.n {
        let x = nlp.layout.state::<NX>(z, k);
        for c in world.body_clearances_in(&x, &index).into_iter().flatten() {
            if c.distance < scenario.problem.d_min && deepest.is_none_or(|d| c.distance < d.0) {
                deepest = Some((c.distance, k, c.body.name(), c.obstacle));
            }
        }
    }
    if let Some((distance, k, body, obstacle)) = deepest {
        parts.push(if distance < 0.0 {
            format!(
                "the {body} overlaps \"{}\" by {:.3} m at t = {:.2} s",
                scenario.obstacles[obstacle].name,
                -distance,
                h * k as f64
            )
        } else {
            format!(
                "the {body} is {:.3} m from \"{}\" at t = {:.2} s (d_min = {} m)",
                distance,
                scenario.obstacles[obstacle].name,
                h * k as f64,
                scenario.problem.d_min
            )
        });
    }
    if let Some((miss, k, state)) = worst_dynamics {
        parts.push(format!(
            "its motion breaks the dynamics by {miss:.3} in {} over t = {:.2}..{:.2} s (the thrust limits F_min..F_max = {}..{} N may not reach that motion)",
            V::STATE_NAMES.get(state).copied().unwrap_or("a state"),
            h * k as f64,
            h * (k + 1) as f64,
            scenario.bounds.f_min,
            scenario.bounds.f_max
        ));
    }
    if let Some((_, k, tension)) = worst_tension {
        parts.push(format!(
            "the cable tension would be {tension:.4} N at t = {:.2} s, under T_min",
            h * k as f64
        ));
    }
    if let Some((miss, k)) = worst_pitch {
        parts.push(format!(
            "the pitch would pass phi_Q_max by {miss:.3} rad at t = {:.2} s",
            h * k as f64
        ));
    }
    if parts.is_empty() {
        parts.push("it meets every constraint to 1e-6, but is not optimal".to_string());
    }
    let mut text = format!("at the solver's last iterate {}", parts.join("; "));
    if let Some(c) = crossing_too.then(|| crossing(scenario)).flatten() {
        if c.widest.room() < 0.2 || c.widest.need.hanging > c.widest.width {
            text.push_str(&format!(
                "; the narrowest crossing: {}",
                c.widest.describe()
            ));
        }
    }
    text
}
