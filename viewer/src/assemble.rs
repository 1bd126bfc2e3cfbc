//! A [`Flight`] from a scenario, its reference (and corridor) and the table of a flown
//! flight, for any vehicle the planner knows ([`ViewedVehicle`]).
//!
//! What must hold:
//! - a body is placed by the physics' one rule (`quadload_physics::vehicle::world_vertices`
//!   with the scenario's boxes) at the recorded state, and its clearance is the planner's
//!   exact signed distance (`World::body_clearances`): the page draws and plots these
//!   numbers, never its own;
//! - while the recorded cable is slack, the quadrotor is not `l` from the load: the vehicle
//!   is placed with its link as long as the recorded load-to-quadrotor distance (`phi_L` is
//!   the angle of that line in both modes, so the quadrotor lands on its recorded centre and
//!   the link's box is the chord between the two), and measured so;
//! - the reference ghost at frame `k` is the reference at `time[k]` (`Reference::at`, the
//!   planner's own discretization between knots), and the tracking error is the distance
//!   of the tracked point from it;
//! - the closest approach is the frame and body of the least clearance over every frame;
//!   touch intervals are the frames with a clearance `<= 0`, slack intervals the frames the
//!   plant records as slack, each from its first to its last such frame.

use std::borrow::Cow;

use nalgebra::SVector;
use quadload_physics::bodies::BodyKind;
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::vehicle::world_vertices;
use quadload_physics::{Link, Params};
use quadload_planner::geometry::{closest_points, BoxBody};
use quadload_planner::scenario::Scenario;
use quadload_planner::vehicle::PlannedVehicle;
use quadload_planner::world::{Clearance, World as PlannerWorld};
use quadload_plant::model_description::{BooleanVariable as PlantBool, RealVariable as PlantReal};
use quadload_reference::corridor::Corridor;
use quadload_reference::Reference;

use crate::error::ViewerError;
use crate::flight::{
    BodyTrack, CableTrack, CorridorKnot, CorridorSegment, CorridorTrack, Event, EventKind, Fact,
    Flight, Limit, Obstacle, Panel, Path, PathKind, Point, Quad, Series, World,
};
use crate::table::FlownTable;

/// The largest clearance the clearance plot shows (m): what matters is near the obstacles
/// (the planner's corridor keeps lines within 1 m), not how far away the vehicle flies.
pub const CLEARANCE_SHOWN: f64 = 1.0;

/// Half the length of a drawn corridor segment (m): long enough to see which way the line
/// runs near the body, short enough not to cross the whole world.
pub const CORRIDOR_HALF_LENGTH: f64 = 0.35;

/// The plant outputs that record a vehicle's link.
#[derive(Clone, Copy, Debug)]
pub struct LinkColumns {
    /// The quadrotor's centre `(y, z)`.
    pub quadrotor: [&'static str; 2],
    /// The tension (N).
    pub tension: &'static str,
    /// The Boolean that is 1 while the cable is slack.
    pub slack: &'static str,
}

/// What the viewer needs of a vehicle beyond the planner's facts.
pub trait ViewedVehicle<const NX: usize, const NU: usize, const NR: usize>:
    PlannedVehicle<NX, NU, NR>
{
    /// The plant outputs of its link, for a vehicle with one.
    const LINK: Option<LinkColumns>;

    /// Whether the link can go slack (a cable, not a rod).
    fn can_slacken(&self) -> bool;

    /// The same vehicle with its link `length` long (the chord of a slack cable).
    fn with_link_length(&self, length: f64) -> Self;
}

impl ViewedVehicle<8, 2, 7> for Params {
    const LINK: Option<LinkColumns> = Some(LinkColumns {
        quadrotor: [PlantReal::Y_Q.name(), PlantReal::Z_Q.name()],
        tension: PlantReal::T.name(),
        slack: PlantBool::CABLE_SLACK.name(),
    });

    fn can_slacken(&self) -> bool {
        self.link == Link::Cable
    }

    fn with_link_length(&self, length: f64) -> Self {
        Params { l: length, ..*self }
    }
}

impl ViewedVehicle<6, 2, 5> for QuadrotorParams {
    const LINK: Option<LinkColumns> = None;

    fn can_slacken(&self) -> bool {
        false
    }

    fn with_link_length(&self, _length: f64) -> Self {
        *self
    }
}

/// A plot of recorded columns that the viewer does not know (an estimator's estimate and the
/// truth, a controller's internal signal): its title and the columns, each one series.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelRequest {
    pub title: String,
    pub columns: Vec<String>,
}

/// Everything a flight is made of.
pub struct FlightInputs<'a, V, const NX: usize, const NU: usize> {
    pub id: String,
    pub title: String,
    pub scenario: &'a Scenario<V, NX, NU>,
    pub reference: &'a Reference<NX, NU>,
    /// With the file it came from, for messages.
    pub corridor: Option<(&'a Corridor, &'a str)>,
    pub table: &'a FlownTable,
    /// The controller's rotor limits `(F_min, F_max)` the flight was flown with.
    pub thrust_limits: (f64, f64),
    pub extra_panels: &'a [PanelRequest],
    /// Lines for the summary (where the files came from, what was assumed).
    pub notes: Vec<Fact>,
}

/// Per frame, what the geometry gave.
struct FrameGeometry {
    vertices: Vec<Quad>,
    cable: Option<[Point; 2]>,
    /// Each body's closest obstacle (`None`: no obstacles).
    clearances: Vec<Option<Clearance>>,
}

/// The vehicle and its boxes as flown at a frame: with the recorded chord while slack.
fn as_flown<'v, V: ViewedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
    scenario: &'v Scenario<V, NX, NU>,
    chord: Option<f64>,
) -> (Cow<'v, V>, Cow<'v, [(BodyKind, BoxBody)]>) {
    match chord {
        None => (
            Cow::Borrowed(&scenario.params),
            Cow::Borrowed(scenario.bodies.as_slice()),
        ),
        Some(r) => (
            Cow::Owned(scenario.params.with_link_length(r)),
            Cow::Owned(
                scenario
                    .bodies
                    .iter()
                    .map(|&(kind, b)| match kind {
                        BodyKind::Link => (kind, BoxBody { height: r, ..b }),
                        _ => (kind, b),
                    })
                    .collect(),
            ),
        ),
    }
}

fn geometry<V: ViewedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
    scenario: &Scenario<V, NX, NU>,
    x: &SVector<f64, NX>,
    chord: Option<f64>,
    with_clearances: bool,
) -> FrameGeometry {
    let (vehicle, bodies) = as_flown(scenario, chord);
    let world = PlannerWorld {
        params: vehicle.as_ref(),
        bodies: bodies.as_ref(),
        obstacles: &scenario.obstacles,
    };
    FrameGeometry {
        vertices: bodies
            .iter()
            .map(|(kind, b)| world_vertices(*kind, &b.half_extents(), vehicle.as_ref(), x))
            .collect(),
        cable: vehicle.link_segment(x).map(|(a, b)| [a, b]),
        clearances: if with_clearances {
            world.body_clearances(x)
        } else {
            Vec::new()
        },
    }
}

/// Runs of `flags`: `(first, last)` frame of each.
pub fn runs(flags: &[bool]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (k, &f) in flags.iter().enumerate() {
        match (f, start) {
            (true, None) => start = Some(k),
            (false, Some(s)) => {
                out.push((s, k - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, flags.len() - 1));
    }
    out
}

/// A length for people: mm below a metre, m above.
fn length(d: f64) -> String {
    if d.abs() < 1.0 {
        format!("{:.1} mm", d * 1e3)
    } else {
        format!("{d:.3} m")
    }
}

fn seconds(t: f64) -> String {
    format!("{t:.2} s")
}

/// The flight the inputs describe.
pub fn assemble<V, const NX: usize, const NU: usize, const NR: usize>(
    inputs: FlightInputs<'_, V, NX, NU>,
) -> Result<Flight, ViewerError>
where
    V: ViewedVehicle<NX, NU, NR>,
{
    let FlightInputs {
        id,
        title,
        scenario,
        reference,
        corridor,
        table,
        thrust_limits,
        extra_panels,
        notes,
    } = inputs;
    let vehicle = &scenario.params;
    let time = table.time().to_vec();
    let n = time.len();
    let state_columns = V::STATE_NAMES
        .iter()
        .map(|name| table.require_state(name, V::NAME))
        .collect::<Result<Vec<_>, _>>()?;
    let states: Vec<SVector<f64, NX>> = (0..n)
        .map(|k| SVector::from_fn(|i, _| state_columns[i][k]))
        .collect();

    // The link as recorded: slack flags and the quadrotor's centre, when the table has them.
    let link = V::LINK.filter(|_| scenario.bodies.iter().any(|(b, _)| *b == BodyKind::Link));
    let slack: Vec<bool> = match link.and_then(|l| table.state_column(l.slack)) {
        Some(column) if vehicle.can_slacken() => column.iter().map(|s| *s != 0.0).collect(),
        _ => vec![false; n],
    };
    let quadrotor_centre = link.and_then(|l| {
        Some((
            table.state_column(l.quadrotor[0])?,
            table.state_column(l.quadrotor[1])?,
        ))
    });
    let chord = |k: usize| -> Option<f64> {
        let (qy, qz) = quadrotor_centre?;
        let (load, _) = vehicle.link_segment(&states[k])?;
        slack[k].then(|| (qy[k] - load[0]).hypot(qz[k] - load[1]))
    };

    let has_obstacles = !scenario.obstacles.is_empty();
    let flown: Vec<FrameGeometry> = (0..n)
        .map(|k| geometry(scenario, &states[k], chord(k), has_obstacles))
        .collect();
    let reference_states: Vec<SVector<f64, NX>> =
        time.iter().map(|&t| reference.at(vehicle, t).0).collect();
    let ghosts: Vec<FrameGeometry> = reference_states
        .iter()
        .map(|x| geometry(scenario, x, None, false))
        .collect();

    let bodies: Vec<BodyTrack> = scenario
        .bodies
        .iter()
        .enumerate()
        .map(|(b, (kind, _))| BodyTrack {
            name: kind.name().to_string(),
            flown: flown.iter().map(|g| g.vertices[b]).collect(),
            reference: Some(ghosts.iter().map(|g| g.vertices[b]).collect()),
        })
        .collect();
    let cable = link.map(|_| CableTrack {
        flown: flown
            .iter()
            .map(|g| g.cable.unwrap_or([[f64::NAN; 2]; 2]))
            .collect(),
        slack: slack.clone(),
        reference: Some(
            ghosts
                .iter()
                .map(|g| g.cable.unwrap_or([[f64::NAN; 2]; 2]))
                .collect(),
        ),
    });

    let tracked: Vec<Point> = states.iter().map(|x| vehicle.tracked_position(x)).collect();
    let tracked_reference: Vec<Point> = reference_states
        .iter()
        .map(|x| vehicle.tracked_position(x))
        .collect();
    let errors: Vec<f64> = tracked
        .iter()
        .zip(&tracked_reference)
        .map(|(p, r)| (p[0] - r[0]).hypot(p[1] - r[1]))
        .collect();
    let tracked_name = if link.is_some() { "load" } else { "centre" };
    let paths = vec![
        Path {
            label: format!("reference ({tracked_name})"),
            kind: PathKind::Reference,
            points: tracked_reference,
        },
        Path {
            label: format!("flown ({tracked_name})"),
            kind: PathKind::Flown,
            points: tracked,
        },
    ];

    let mut panels = vec![Panel {
        id: "tracking".into(),
        title: format!("tracking error ({tracked_name} position)"),
        unit: "m".into(),
        series: vec![Series {
            label: "|p - p_ref|".into(),
            values: errors.clone(),
        }],
        limits: Vec::new(),
        range: None,
    }];
    let mut events = Vec::new();
    let mut facts = vec![
        Fact::new("vehicle", V::NAME),
        Fact::new(
            "frames",
            format!(
                "{n}, {} to {} s",
                time[0],
                format_args!("{:.3}", time[n - 1])
            ),
        ),
        Fact::new(
            "tracking error",
            format!(
                "RMS {}, max {}",
                length((errors.iter().map(|e| e * e).sum::<f64>() / n as f64).sqrt()),
                length(errors.iter().copied().fold(0.0, f64::max))
            ),
        ),
    ];

    if has_obstacles {
        let per_body: Vec<Vec<f64>> = (0..scenario.bodies.len())
            .map(|b| {
                flown
                    .iter()
                    .map(|g| g.clearances[b].map_or(f64::NAN, |c| c.distance))
                    .collect()
            })
            .collect();
        let finite = per_body.iter().flatten().copied().filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((0.0f64, scenario.problem.d_min), |(lo, hi), v| {
            (lo.min(v), hi.max(v.min(CLEARANCE_SHOWN)))
        });
        let pad = 0.05 * (hi - lo).max(1e-6);
        panels.push(Panel {
            id: "clearance".into(),
            range: Some([lo - pad, hi + pad]),
            title: "clearance per body (exact distance to the nearest obstacle)".into(),
            unit: "m".into(),
            series: scenario
                .bodies
                .iter()
                .zip(&per_body)
                .map(|((kind, _), values)| Series {
                    label: kind.name().into(),
                    values: values.clone(),
                })
                .collect(),
            limits: vec![
                Limit {
                    label: "contact".into(),
                    value: 0.0,
                },
                Limit {
                    label: "d_min (plan)".into(),
                    value: scenario.problem.d_min,
                },
            ],
        });
        let least: Vec<Clearance> = flown
            .iter()
            .map(|g| {
                g.clearances
                    .iter()
                    .flatten()
                    .copied()
                    .min_by(|a, b| a.distance.total_cmp(&b.distance))
                    .expect("a world with obstacles gives every body a clearance")
            })
            .collect();
        let (k, closest) = least
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.distance.total_cmp(&b.1.distance))
            .map(|(k, c)| (k, *c))
            .expect("a table has at least one row");
        let obstacle = &scenario.obstacles[closest.obstacle];
        let points = {
            let (v, bodies) = as_flown(scenario, chord(k));
            let world = PlannerWorld {
                params: v.as_ref(),
                bodies: bodies.as_ref(),
                obstacles: &scenario.obstacles,
            };
            closest_points(
                &world.body_polygon(closest.body, &states[k]),
                &obstacle.polygon,
            )
            .map(|(a, b)| [a, b])
        };
        events.push(Event {
            kind: EventKind::ClosestApproach,
            label: if closest.distance > 0.0 {
                format!(
                    "closest approach: {} {} from \u{201c}{}\u{201d} at {}",
                    closest.body.name(),
                    length(closest.distance),
                    obstacle.name,
                    seconds(time[k])
                )
            } else {
                format!(
                    "deepest contact: {} {} inside \u{201c}{}\u{201d} at {}",
                    closest.body.name(),
                    length(-closest.distance),
                    obstacle.name,
                    seconds(time[k])
                )
            },
            start: time[k],
            end: time[k],
            points,
        });
        for (a, b) in runs(&least.iter().map(|c| c.distance <= 0.0).collect::<Vec<_>>()) {
            let deepest = (a..=b)
                .min_by(|i, j| least[*i].distance.total_cmp(&least[*j].distance))
                .unwrap_or(a);
            let c = least[deepest];
            events.push(Event {
                kind: EventKind::Touch,
                label: format!(
                    "touch: {} in \u{201c}{}\u{201d} {} to {} (depth {})",
                    c.body.name(),
                    scenario.obstacles[c.obstacle].name,
                    seconds(time[a]),
                    seconds(time[b]),
                    length(-c.distance)
                ),
                start: time[a],
                end: time[b],
                points: None,
            });
        }
        let by_body: Vec<String> = scenario
            .bodies
            .iter()
            .zip(&per_body)
            .map(|((kind, _), v)| {
                format!(
                    "{} {}",
                    kind.name(),
                    length(v.iter().copied().fold(f64::INFINITY, f64::min))
                )
            })
            .collect();
        facts.push(Fact::new("least clearance", by_body.join(", ")));
    } else {
        facts.push(Fact::new("least clearance", "no obstacles"));
    }

    if let Some(l) = link {
        if let Some(tension) = table.state_column(l.tension) {
            let mut limits = vec![Limit {
                label: "slack".into(),
                value: 0.0,
            }];
            if let Some(t_min) = vehicle.t_min(scenario.bounds.t_min) {
                limits.push(Limit {
                    label: "T_min (plan)".into(),
                    value: t_min,
                });
            }
            panels.push(Panel {
                id: "tension".into(),
                title: "cable tension".into(),
                unit: "N".into(),
                series: vec![Series {
                    label: "T".into(),
                    values: tension.to_vec(),
                }],
                limits,
                range: None,
            });
        }
        let slack_runs = runs(&slack);
        for &(a, b) in &slack_runs {
            events.push(Event {
                kind: EventKind::Slack,
                label: format!("slack cable {} to {}", seconds(time[a]), seconds(time[b])),
                start: time[a],
                end: time[b],
                points: None,
            });
        }
        if vehicle.can_slacken() {
            facts.push(Fact::new(
                "slack intervals",
                format!(
                    "{} ({} frames)",
                    slack_runs.len(),
                    slack.iter().filter(|s| **s).count()
                ),
            ));
        }
    }

    let thrusts: Vec<Series> = V::INPUT_NAMES
        .iter()
        .filter_map(|name| {
            let (_, values) = table.first_of(&[
                &format!("controller.{name}"),
                &format!("plant.{name}"),
                name,
            ])?;
            Some(Series {
                label: name.to_string(),
                values: values.to_vec(),
            })
        })
        .collect();
    if !thrusts.is_empty() {
        let (f_min, f_max) = thrust_limits;
        panels.push(Panel {
            id: "thrusts".into(),
            title: "rotor thrusts (commanded) against the limits".into(),
            unit: "N".into(),
            series: thrusts,
            limits: vec![
                Limit {
                    label: "F_min".into(),
                    value: f_min,
                },
                Limit {
                    label: "F_max".into(),
                    value: f_max,
                },
            ],
            range: None,
        });
        facts.push(Fact::new("rotor limits", format!("{f_min} to {f_max} N")));
    }
    for (i, request) in extra_panels.iter().enumerate() {
        let series = request
            .columns
            .iter()
            .map(|name| {
                let values = table
                    .column(name)
                    .ok_or_else(|| ViewerError::MissingColumn {
                        file: table.file.clone(),
                        column: name.clone(),
                        why: format!("asked for by the panel \u{201c}{}\u{201d}", request.title),
                    })?;
                Ok(Series {
                    label: name.clone(),
                    values: values.to_vec(),
                })
            })
            .collect::<Result<Vec<_>, ViewerError>>()?;
        panels.push(Panel {
            id: format!("extra-{i}"),
            title: request.title.clone(),
            unit: String::new(),
            series,
            limits: Vec::new(),
            range: None,
        });
    }

    let corridor = match corridor {
        Some((c, file)) => Some(corridor_track(scenario, reference, c, file)?),
        None => None,
    };
    events.sort_by(|a, b| a.start.total_cmp(&b.start));
    facts.extend(notes);
    let flight = Flight {
        id,
        title,
        vehicle: V::NAME.to_string(),
        world: World {
            y: scenario.bounds.world_y,
            z: scenario.bounds.world_z,
            obstacles: scenario
                .obstacles
                .iter()
                .map(|o| Obstacle {
                    name: o.name.clone(),
                    vertices: o.polygon.vertices().to_vec(),
                })
                .collect(),
        },
        time,
        bodies,
        cable,
        paths,
        corridor,
        panels,
        events,
        facts,
    };
    flight.check()?;
    Ok(flight)
}

/// The corridor's lines as segments, centred where the reference body's centre at the knot
/// projects onto each line.
fn corridor_track<V, const NX: usize, const NU: usize, const NR: usize>(
    scenario: &Scenario<V, NX, NU>,
    reference: &Reference<NX, NU>,
    corridor: &Corridor,
    file: &str,
) -> Result<CorridorTrack, ViewerError>
where
    V: ViewedVehicle<NX, NU, NR>,
{
    let bad = |field: String, expected: String| ViewerError::BadField {
        path: file.into(),
        field,
        expected,
    };
    for (kind, b) in &scenario.bodies {
        let g = b.half_extents();
        match corridor.half_extents(*kind) {
            Some(h) if h.iter().zip(&g).all(|(a, b)| (a - b).abs() <= 1e-9) => {}
            other => {
                return Err(bad(
                    format!("body {} half extents {other:?}", kind.name()),
                    format!("{g:?}, the scenario's (a corridor of another scenario?)"),
                ))
            }
        }
    }
    let knots = corridor
        .knots
        .iter()
        .map(|knot| {
            let x = reference.at(&scenario.params, knot.time).0;
            let segments = knot
                .lines
                .iter()
                .map(|line| {
                    if line.obstacle >= scenario.obstacles.len() {
                        return Err(bad(
                            format!("line at {} s: obstacle {}", knot.time, line.obstacle),
                            format!(
                                "an index below {}, the scenario's obstacles",
                                scenario.obstacles.len()
                            ),
                        ));
                    }
                    let (c, _) = scenario.params.body_pose(line.body, &x);
                    let n = line.normal;
                    let s = line.offset - (n[0] * c[0] + n[1] * c[1]);
                    let foot = [c[0] + s * n[0], c[1] + s * n[1]];
                    let t = [-n[1] * CORRIDOR_HALF_LENGTH, n[0] * CORRIDOR_HALF_LENGTH];
                    Ok(CorridorSegment {
                        body: line.body.name().to_string(),
                        obstacle: line.obstacle,
                        ends: [
                            [foot[0] - t[0], foot[1] - t[1]],
                            [foot[0] + t[0], foot[1] + t[1]],
                        ],
                        distance: line.distance,
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok(CorridorKnot {
                time: knot.time,
                segments,
            })
        })
        .collect::<Result<Vec<_>, ViewerError>>()?;
    Ok(CorridorTrack { knots })
}

#[cfg(test)]
mod tests {
    use super::runs;

    #[test]
    fn runs_are_the_first_and_last_frame_of_each_stretch() {
        assert_eq!(runs(&[]), vec![]);
        assert_eq!(runs(&[false, false]), vec![]);
        assert_eq!(
            runs(&[true, true, false, true, false, false, true]),
            vec![(0, 1), (3, 3), (6, 6)]
        );
        assert_eq!(runs(&[false, true, true]), vec![(1, 2)]);
    }
}
