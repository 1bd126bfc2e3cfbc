//! Where the bodies and the obstacles are: the quadrotor's, the load's and the link's boxes
//! placed at a state, the link segment, the closest body-obstacle pair and how far a body
//! sticks out of the world box.
//!
//! A [`World`] borrows the pieces of a scenario that these questions need (vehicle
//! parameters, the two boxes, the obstacles), so the scenario reader, the warm-start search,
//! the verification and the figures all ask the same questions the same way. Distances are
//! the exact ones of [`crate::geometry`], independent of the OBCA reformulation.

use quadload_physics::bodies;
use quadload_physics::taut::{self, idx};
use quadload_physics::{Params, State};

use crate::geometry::{segment_distance, signed_distance, BoxBody, ConvexPolygon, Point};

/// A named convex obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// `name`, or `obstacle <i>` when omitted.
    pub name: String,
    /// The polygon (vertices counter-clockwise).
    pub polygon: ConvexPolygon,
}

/// Which body of the vehicle: the physics crate's [`quadload_physics::bodies::BodyKind`],
/// the one definition of where each body sits.
pub use quadload_physics::bodies::BodyKind as Body;

/// The closest body-obstacle pair at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clearance {
    /// Signed distance (negative: penetration depth) (m).
    pub distance: f64,
    /// The body.
    pub body: Body,
    /// Index into the obstacles of the [`World`].
    pub obstacle: usize,
}

/// The vehicle's bodies and the obstacles, borrowed from a scenario
/// (`Scenario::world`).
#[derive(Clone, Copy, Debug)]
pub struct World<'a> {
    /// Vehicle parameters (they place the quadrotor relative to the load).
    pub params: &'a Params,
    /// Box centred at the quadrotor `(y_Q, z_Q)`, rotated by `phi_Q`.
    pub quad_body: &'a BoxBody,
    /// Box centred at the load `(y_L, z_L)`, rotated by `phi_L`.
    pub load_body: &'a BoxBody,
    /// The link's box (`width` the diameter, `height` the length `l`), centred halfway
    /// between load and quadrotor, rotated by `phi_L`.
    pub link_body: &'a BoxBody,
    /// Convex obstacles.
    pub obstacles: &'a [Obstacle],
}

impl World<'_> {
    /// The box of `body` at state `x`, placed by [`quadload_physics::bodies`].
    pub fn body_polygon(&self, body: Body, x: &State) -> ConvexPolygon {
        let g = self.body_box(body).half_extents();
        ConvexPolygon::from_box_corners(bodies::world_vertices(body, &g, self.params, x))
    }

    /// The box of `body` in its own frame.
    pub fn body_box(&self, body: Body) -> &BoxBody {
        match body {
            Body::Quadrotor => self.quad_body,
            Body::Load => self.load_body,
            Body::Link => self.link_body,
        }
    }

    /// The quadrotor's box at state `x`: centred at `(y_Q, z_Q)`, rotated by `phi_Q`.
    pub fn quad_polygon(&self, x: &State) -> ConvexPolygon {
        self.body_polygon(Body::Quadrotor, x)
    }

    /// The load's box at state `x`: centred at `(y_L, z_L)`, rotated by `phi_L`.
    pub fn load_polygon(&self, x: &State) -> ConvexPolygon {
        self.body_polygon(Body::Load, x)
    }

    /// The link's box at state `x`: centred halfway between load and quadrotor, rotated by
    /// `phi_L`, so that it covers the segment [`World::link_segment`].
    pub fn link_polygon(&self, x: &State) -> ConvexPolygon {
        self.body_polygon(Body::Link, x)
    }

    /// The three bodies at state `x`: quadrotor, load, link.
    pub fn body_polygons(&self, x: &State) -> [(Body, ConvexPolygon); 3] {
        [
            (Body::Quadrotor, self.quad_polygon(x)),
            (Body::Load, self.load_polygon(x)),
            (Body::Link, self.link_polygon(x)),
        ]
    }

    /// How far the bodies stick out of the world box `y in world_y, z in world_z` at `x`:
    /// the largest distance of a box vertex outside it (m; `<= 0` when every vertex is
    /// inside), and the body.
    pub fn world_excess(&self, x: &State, world_y: [f64; 2], world_z: [f64; 2]) -> (f64, Body) {
        let mut worst = (f64::NEG_INFINITY, Body::Quadrotor);
        for (body, polygon) in &self.body_polygons(x) {
            for v in polygon.vertices() {
                let excess = (world_y[0] - v[0])
                    .max(v[0] - world_y[1])
                    .max(world_z[0] - v[1])
                    .max(v[1] - world_z[1]);
                if excess > worst.0 {
                    worst = (excess, *body);
                }
            }
        }
        worst
    }

    /// The link (cable or rod) as a segment from the load to the quadrotor.
    pub fn link_segment(&self, x: &State) -> (Point, Point) {
        let quad = taut::quad_position(self.params, x);
        ([x[idx::Y_L], x[idx::Z_L]], [quad[0], quad[1]])
    }

    /// For each body (quadrotor, load, link), its closest obstacle at `x` by exact signed
    /// distance; `None` without obstacles.
    pub fn body_clearances(&self, x: &State) -> [Option<Clearance>; 3] {
        self.body_polygons(x).map(|(body, polygon)| {
            let mut closest: Option<Clearance> = None;
            for (obstacle, candidate) in self.obstacles.iter().enumerate() {
                let distance = signed_distance(&polygon, &candidate.polygon);
                if closest.is_none_or(|c| distance < c.distance) {
                    closest = Some(Clearance {
                        distance,
                        body,
                        obstacle,
                    });
                }
            }
            closest
        })
    }

    /// The closest body-obstacle pair at `x` by exact signed distance; `None` without
    /// obstacles.
    pub fn clearance(&self, x: &State) -> Option<Clearance> {
        self.body_clearances(x)
            .into_iter()
            .flatten()
            .min_by(|a, b| a.distance.total_cmp(&b.distance))
    }

    /// The first obstacle (index) that the link segment at `x` touches or passes through.
    pub fn link_blocked_by(&self, x: &State) -> Option<usize> {
        let (load, quad) = self.link_segment(x);
        self.obstacles
            .iter()
            .position(|obstacle| segment_distance(load, quad, &obstacle.polygon) <= 0.0)
    }
}
