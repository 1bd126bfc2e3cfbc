//! The homotopy class of a route ([`super::Route::signature`]): the crossings, in path order,
//! of the vehicle's route points with the vertical ray up from each obstacle's top vertex.

use super::{cost, Sc, POSITION_STEP};
use crate::vehicle::PlannedVehicle;

/// Points along the polyline through `configs`, at most `step` (configuration metric) apart,
/// the vertices included.
pub(super) fn dense<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Sc<V, NX, NU>,
    configs: &[[f64; 3]],
    step: f64,
) -> Vec<[f64; 3]> {
    let mut points = vec![configs[0]];
    for w in configs.windows(2) {
        let (a, b) = (w[0], w[1]);
        let steps = (cost(scenario, a, b) / step).ceil().max(1.0) as usize;
        for i in 1..=steps {
            let t = i as f64 / steps as f64;
            points.push([
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ]);
        }
    }
    points
}

/// The homotopy signature of the path through `configs` (see [`Route::signature`]).
pub fn signature<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Sc<V, NX, NU>,
    configs: &[[f64; 3]],
) -> String {
    let points = dense(scenario, configs, 0.25 * POSITION_STEP);
    let placed: Vec<Vec<(char, [f64; 2])>> = points
        .iter()
        .map(|q| scenario.params.route_points(*q))
        .collect();
    let labels: Vec<char> = placed
        .first()
        .map(|p| p.iter().map(|(label, _)| *label).collect())
        .unwrap_or_default();
    // (position along the path, body, obstacle, direction)
    let mut events: Vec<(f64, usize, usize, bool)> = Vec::new();
    for (o, obstacle) in scenario.obstacles.iter().enumerate() {
        let top = obstacle.polygon.vertices().iter().copied().fold(
            [0.0, f64::NEG_INFINITY],
            |best, v| if v[1] > best[1] { v } else { best },
        );
        for body in 0..labels.len() {
            // Crossings of this body with this ray, each cancelled by an immediate return.
            let mut crossings: Vec<(f64, bool)> = Vec::new();
            for (i, pair) in placed.windows(2).enumerate() {
                let (a, b) = (pair[0][body].1, pair[1][body].1);
                let (sa, sb) = (a[0] >= top[0], b[0] >= top[0]);
                if sa == sb {
                    continue;
                }
                let t = (top[0] - a[0]) / (b[0] - a[0]);
                if a[1] + t * (b[1] - a[1]) <= top[1] {
                    continue;
                }
                let forward = sb;
                match crossings.last() {
                    Some(&(_, last)) if last != forward => {
                        crossings.pop();
                    }
                    _ => crossings.push((i as f64 + t, forward)),
                }
            }
            events.extend(crossings.into_iter().map(|(s, f)| (s, body, o, f)));
        }
    }
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    events
        .iter()
        .map(|&(_, body, o, forward)| {
            format!("{}{}{}", labels[body], o, if forward { '+' } else { '-' })
        })
        .collect::<Vec<_>>()
        .join(" ")
}
