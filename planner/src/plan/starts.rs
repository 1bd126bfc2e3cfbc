//! The warm starts of a plan: the scenario's waypoints, then the search's routes of distinct
//! homotopy classes, each with its signature and length, a route much longer than the
//! shortest marked skipped; a search that finds no route is explained in the world's terms.

use std::time::Instant;

use crate::plan::{nlp_spec, PlanError, PlanOptions};
use crate::scenario::Scenario;
use crate::search;
use crate::vehicle::{search_configuration, PlannedVehicle};
use crate::warm::{self, Waypoint};

/// A warm start: where it comes from and its path.
#[derive(Clone, Debug, PartialEq)]
pub struct Start {
    pub source: String,
    pub signature: String,
    pub length: f64,
    pub waypoints: Vec<Waypoint>,
    /// Why it is not solved (too long a route), if it is not.
    pub skip: Option<String>,
}

/// The warm starts of a scenario, in order: its waypoints if it has any, then the routes of
/// the search (a failed search is an error only without waypoints), at most
/// `options.starts`; a searched route longer than `start_length_ratio` times the shortest
/// one found before it is marked skipped.
pub fn starts<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
    scenario: &Scenario<V, NX, NU>,
    options: &PlanOptions,
) -> Result<Vec<Start>, PlanError> {
    starts_with(scenario, options, None, &mut |_, _| {})
}

/// As [`starts`], calling `on_start(index, start)` as soon as each start is known; past
/// `deadline` the search looks for no further route (none could be solved in time).
pub fn starts_with<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    options: &PlanOptions,
    deadline: Option<Instant>,
    on_start: &mut dyn FnMut(usize, &Start),
) -> Result<Vec<Start>, PlanError> {
    let wanted = options.starts.max(1);
    let mut starts = Vec::new();
    let mut known: Vec<Vec<[f64; 3]>> = Vec::new();
    if let Some(points) = &scenario.waypoints {
        let waypoints: Vec<Waypoint> = points
            .iter()
            .map(|point| Waypoint {
                y: point[0],
                z: point[1],
                phi_l: None,
            })
            .collect();
        let [py, pz] = V::POSITION;
        let mut path = vec![[scenario.start[py], scenario.start[pz]]];
        path.extend(points.iter().copied());
        path.push([scenario.goal[py], scenario.goal[pz]]);
        let length = path
            .windows(2)
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .sum();
        // The path as configurations, the cable angle as the warm start sets it.
        let spec = nlp_spec(scenario, false);
        let initial = warm::initial_trajectory(&spec, &waypoints);
        let configs: Vec<[f64; 3]> = initial
            .states
            .iter()
            .map(search_configuration::<V, NX, NU, NR>)
            .collect();
        let start = Start {
            source: "waypoints".into(),
            signature: search::signature(scenario, &configs),
            length,
            waypoints,
            skip: None,
        };
        on_start(0, &start);
        starts.push(start);
        known.push(configs);
    }
    if starts.len() < wanted {
        let offset = starts.len();
        let mut shortest = f64::INFINITY;
        let mut searched: Vec<Start> = Vec::new();
        let mut on_route = |route: &search::Route| {
            shortest = shortest.min(route.length);
            let ratio = route.length / shortest;
            let skip = (ratio > options.start_length_ratio).then(|| {
                format!(
                    "route {:.2} times as long as the shortest (limit {:.2})",
                    ratio, options.start_length_ratio
                )
            });
            let start = Start {
                source: "search".into(),
                signature: route.signature.clone(),
                length: route.length,
                waypoints: route.waypoints.clone(),
                skip,
            };
            on_start(offset + searched.len(), &start);
            searched.push(start);
            deadline.is_none_or(|d| Instant::now() < d)
        };
        let mut found = search::routes_with(scenario, wanted - offset, &known, &mut on_route);
        let mut finer_stopped = false;
        // No route on the grid though every body fits every opening alone: the passage may
        // be narrower than the grid resolves (offset triangles whose opening leaves a few
        // centimetres), so the search looks again on a finer grid.
        if matches!(found, Err(search::SearchError::NoPath(_)))
            && crate::explain::crossing(scenario).is_some_and(|c| !c.blocks())
        {
            let finer = search::routes_refined(
                scenario,
                wanted - offset,
                &known,
                search::FINER_GRID,
                deadline,
                &mut on_route,
            );
            if finer.is_ok() {
                found = finer;
            }
            finer_stopped = deadline.is_some_and(|d| Instant::now() >= d);
        }
        match found {
            Ok(_) => {}
            Err(e @ search::SearchError::NoPath(_)) if starts.is_empty() => {
                let mut why = crate::explain::no_route(scenario);
                if finer_stopped {
                    why.push_str(
                        " (the search on the finer grid was stopped by the planning budget)",
                    );
                }
                return Err(PlanError::NoRoute { search: e, why });
            }
            Err(e) if starts.is_empty() => return Err(e.into()),
            Err(_) => {}
        }
        starts.extend(searched);
    }
    Ok(starts)
}
