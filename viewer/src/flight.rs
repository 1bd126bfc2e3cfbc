//! A flight as data, whatever made it: the scenario's world, the vehicle's bodies as placed
//! polygons at every frame (flown, and the reference as a ghost), the cable, the paths, the
//! planner's corridor, the plotted series and the marked events.
//!
//! The page draws exactly this and computes nothing of the physics or the geometry: every
//! vertex, every clearance and every event time is filled in here, in Rust, by whoever
//! builds the flight ([`crate::assemble`] from a flight's files; the demo report and the
//! sweep later from their own runs). What must hold ([`Flight::check`], refused by the page
//! writer otherwise):
//! - `time` is non-empty, finite and non-decreasing; frame `k` of every track is at
//!   `time[k]`, so every per-frame list (body vertices, cable, every series) has one entry
//!   per frame;
//! - the plots are data: a [`Panel`] is a title, a unit, any number of [`Series`] and
//!   [`Limit`] lines; a new quantity (an estimator's estimate against the truth) is one more
//!   panel and appears on the page without a change to its script;
//! - an event is an interval `[start, end]` of flight time (a single instant has `start ==
//!   end`) within the flight's span, with the kind that colours it and the label a person
//!   reads.

use serde::Serialize;
use thiserror::Error;

/// A point `[y, z]` of the vertical plane (m).
pub type Point = [f64; 2];
/// A placed box's four world vertices, counter-clockwise (`quadload_physics::bodies`).
pub type Quad = [Point; 4];

/// One flight, ready to be drawn.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Flight {
    /// Unique within a page: letters, digits, `-`, `_` (the page's links, `#flight-ID`).
    pub id: String,
    /// What a person reads first (scenario, experiment, controller).
    pub title: String,
    /// `Vehicle::NAME` of the vehicle flown.
    pub vehicle: String,
    pub world: World,
    /// Frame times (s).
    pub time: Vec<f64>,
    /// The vehicle's bodies, in its order.
    pub bodies: Vec<BodyTrack>,
    /// The link between the load and the quadrotor, for a vehicle that has one.
    pub cable: Option<CableTrack>,
    /// Lines drawn under everything (the planned and the flown path of the tracked point).
    pub paths: Vec<Path>,
    /// The planner's separating lines, knot by knot.
    pub corridor: Option<CorridorTrack>,
    /// The plots, in page order.
    pub panels: Vec<Panel>,
    /// Marked intervals and instants, in time order.
    pub events: Vec<Event>,
    /// A short summary table (label, value).
    pub facts: Vec<Fact>,
}

/// The scenario's world: its box and its convex obstacles.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct World {
    /// `[y_min, y_max]` of the world box (m).
    pub y: [f64; 2],
    /// `[z_min, z_max]`.
    pub z: [f64; 2],
    pub obstacles: Vec<Obstacle>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Obstacle {
    pub name: String,
    /// Counter-clockwise.
    pub vertices: Vec<Point>,
}

/// One body: its placed box at every frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BodyTrack {
    /// `quadrotor`, `load`, `link` (the planner's names; the page colours by them).
    pub name: String,
    /// As flown, one quad per frame.
    pub flown: Vec<Quad>,
    /// Where the reference puts the body at each frame's time (the ghost).
    pub reference: Option<Vec<Quad>>,
}

/// The link as a segment from the load's centre to the quadrotor's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CableTrack {
    /// As flown, one segment per frame.
    pub flown: Vec<[Point; 2]>,
    /// Whether the cable is slack at each frame (drawn so, and the segment is the chord).
    pub slack: Vec<bool>,
    /// The reference's link at each frame's time.
    pub reference: Option<Vec<[Point; 2]>>,
}

/// What a [`Path`] shows, which chooses how it is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PathKind {
    Reference,
    Flown,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Path {
    pub label: String,
    pub kind: PathKind,
    pub points: Vec<Point>,
}

/// The corridor of a plan (`corridor.csv`), as segments to draw at each knot.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CorridorTrack {
    /// In time order; the page shows the knot nearest to the current time.
    pub knots: Vec<CorridorKnot>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CorridorKnot {
    pub time: f64,
    pub segments: Vec<CorridorSegment>,
}

/// A piece of one separating line between a body and an obstacle at a knot, centred where
/// the body's centre projects onto it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CorridorSegment {
    pub body: String,
    /// 0-based index into [`World::obstacles`].
    pub obstacle: usize,
    pub ends: [Point; 2],
    /// The body's distance to the obstacle at the knot (m).
    pub distance: f64,
}

/// One plot: series over the flight's time with horizontal limit lines.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Panel {
    /// Unique within the flight (letters, digits, `-`, `_`).
    pub id: String,
    pub title: String,
    pub unit: String,
    pub series: Vec<Series>,
    pub limits: Vec<Limit>,
    /// The value range shown, when not the data's own (values outside are clipped).
    pub range: Option<[f64; 2]>,
}

/// One line of a plot, one value per frame (NaN: no value, a gap).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Series {
    pub label: String,
    pub values: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Limit {
    pub label: String,
    pub value: f64,
}

/// What an [`Event`] marks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// The least clearance of the flight (an instant).
    ClosestApproach,
    /// A body at or inside an obstacle.
    Touch,
    /// The cable slack.
    Slack,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Event {
    pub kind: EventKind,
    pub label: String,
    /// Flight time (s); `start == end` for an instant.
    pub start: f64,
    pub end: f64,
    /// Two points drawn joined in the world while the event holds (the closest approach: the
    /// closest points of the body and the obstacle).
    pub points: Option<[Point; 2]>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fact {
    pub label: String,
    pub value: String,
}

impl Fact {
    pub fn new(label: impl Into<String>, value: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            value: value.into(),
        }
    }
}

/// Why a [`Flight`] cannot be drawn: what the builder got wrong (the page writer refuses it).
#[derive(Clone, Debug, PartialEq, Error)]
pub enum FlightError {
    #[error("flight {flight}: {what}")]
    Inconsistent { flight: String, what: String },
}

/// `true` for a non-empty name of letters, digits, `-` and `_` (safe in ids and links).
pub fn is_identifier(s: &str) -> bool {
    !s.is_empty()
        && s.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
}

impl Flight {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.time.len()
    }

    /// Checks what the module documentation says must hold.
    pub fn check(&self) -> Result<(), FlightError> {
        let bad = |what: String| FlightError::Inconsistent {
            flight: self.id.clone(),
            what,
        };
        if !is_identifier(&self.id) {
            return Err(bad(format!(
                "id {:?}: expected letters, digits, - or _",
                self.id
            )));
        }
        let n = self.frames();
        if n == 0 {
            return Err(bad("no frames".into()));
        }
        if let Some(k) = (0..n).find(|&k| !self.time[k].is_finite()) {
            return Err(bad(format!("time[{k}] = {} is not finite", self.time[k])));
        }
        if let Some(k) = (1..n).find(|&k| self.time[k] < self.time[k - 1]) {
            return Err(bad(format!(
                "time[{k}] = {} is before time[{}] = {}",
                self.time[k],
                k - 1,
                self.time[k - 1]
            )));
        }
        let frames = |what: &str, len: usize| {
            if len == n {
                Ok(())
            } else {
                Err(bad(format!("{what}: {len} entries for {n} frames")))
            }
        };
        for body in &self.bodies {
            frames(&format!("body {}", body.name), body.flown.len())?;
            if let Some(r) = &body.reference {
                frames(&format!("body {} (reference)", body.name), r.len())?;
            }
        }
        if let Some(cable) = &self.cable {
            frames("cable", cable.flown.len())?;
            frames("cable slack flags", cable.slack.len())?;
            if let Some(r) = &cable.reference {
                frames("cable (reference)", r.len())?;
            }
        }
        let mut ids = std::collections::HashSet::new();
        for panel in &self.panels {
            if !is_identifier(&panel.id) || !ids.insert(panel.id.as_str()) {
                return Err(bad(format!(
                    "panel id {:?}: expected a unique identifier",
                    panel.id
                )));
            }
            if let Some([lo, hi]) = panel.range {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(bad(format!(
                        "panel {}: range [{lo}, {hi}] is not an interval",
                        panel.id
                    )));
                }
            }
            for s in &panel.series {
                frames(
                    &format!("panel {} series {}", panel.id, s.label),
                    s.values.len(),
                )?;
            }
        }
        let (t0, t1) = (self.time[0], self.time[n - 1]);
        for e in &self.events {
            if !(t0 <= e.start && e.start <= e.end && e.end <= t1) {
                return Err(bad(format!(
                    "event {:?}: [{}, {}] is not an interval within [{t0}, {t1}]",
                    e.label, e.start, e.end
                )));
            }
        }
        if let Some(corridor) = &self.corridor {
            for knot in &corridor.knots {
                if let Some(s) = knot
                    .segments
                    .iter()
                    .find(|s| s.obstacle >= self.world.obstacles.len())
                {
                    return Err(bad(format!(
                        "corridor at {} s: obstacle {} of {}",
                        knot.time,
                        s.obstacle,
                        self.world.obstacles.len()
                    )));
                }
            }
        }
        Ok(())
    }
}
