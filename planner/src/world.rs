//! Where the bodies and the obstacles are: a vehicle's bodies (for the load vehicle the
//! quadrotor's, the load's and the link's boxes, for the plain quadrotor its box or point)
//! placed at a state, the closest body-obstacle pair and how far a body sticks out of the
//! world box.
//!
//! A [`World`] borrows the pieces of a scenario that these questions need (vehicle
//! parameters, the bodies, the obstacles), so the scenario reader, the warm-start search,
//! the verification and the figures all ask the same questions the same way. Bodies are
//! placed by the vehicle's [`Vehicle::body_vertices`]; distances are the exact ones of
//! [`crate::geometry`], independent of the OBCA reformulation.

mod index;

use nalgebra::SVector;
use quadload_physics::vehicle::Vehicle;
use quadload_physics::{Params, State};

use crate::geometry::{segment_distance, signed_distance, BoxBody, ConvexPolygon, Point};
use crate::vehicle::PlannedVehicle;
pub use index::ObstacleIndex;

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

/// The vehicle's bodies and the obstacles, borrowed from a scenario (`Scenario::world`).
#[derive(Clone, Copy, Debug)]
pub struct World<'a, V = Params, const NX: usize = 8, const NU: usize = 2> {
    /// Vehicle parameters (they place the bodies).
    pub params: &'a V,
    /// The vehicle's bodies in its order ([`Vehicle::BODIES`]), each with its box in its own
    /// frame (a point is a box of no extent).
    pub bodies: &'a [(Body, BoxBody)],
    /// Convex obstacles.
    pub obstacles: &'a [Obstacle],
}

impl<V: Vehicle<NX, NU>, const NX: usize, const NU: usize> World<'_, V, NX, NU> {
    /// The box of `body` at state `x`, placed by the vehicle (a body the vehicle does not
    /// have is a point).
    pub fn body_polygon(&self, body: Body, x: &SVector<f64, NX>) -> ConvexPolygon {
        let g = self.body_box(body).map_or([0.0; 4], BoxBody::half_extents);
        ConvexPolygon::from_box_corners(quadload_physics::vehicle::world_vertices(
            body,
            &g,
            self.params,
            x,
        ))
    }

    /// The box of `body` in its own frame, if the vehicle has that body.
    pub fn body_box(&self, body: Body) -> Option<&BoxBody> {
        self.bodies.iter().find(|(b, _)| *b == body).map(|(_, b)| b)
    }

    /// The quadrotor's box at state `x`.
    pub fn quad_polygon(&self, x: &SVector<f64, NX>) -> ConvexPolygon {
        self.body_polygon(Body::Quadrotor, x)
    }

    /// Every body at state `x`, in the vehicle's order.
    pub fn body_polygons(&self, x: &SVector<f64, NX>) -> Vec<(Body, ConvexPolygon)> {
        self.bodies
            .iter()
            .map(|(body, _)| (*body, self.body_polygon(*body, x)))
            .collect()
    }

    /// How far the bodies stick out of the world box `y in world_y, z in world_z` at `x`:
    /// the largest distance of a box vertex outside it (m; `<= 0` when every vertex is
    /// inside), and the body.
    pub fn world_excess(
        &self,
        x: &SVector<f64, NX>,
        world_y: [f64; 2],
        world_z: [f64; 2],
    ) -> (f64, Body) {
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

    /// For each body (in the vehicle's order), its closest obstacle at `x` by exact signed
    /// distance; `None` without obstacles.
    pub fn body_clearances(&self, x: &SVector<f64, NX>) -> Vec<Option<Clearance>> {
        self.body_polygons(x)
            .into_iter()
            .map(|(body, polygon)| {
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
            .collect()
    }

    /// [`World::body_clearances`], asking only the obstacles `index` (of this world's
    /// obstacles) places near each body: the same answer, exact, for a fraction of the cost
    /// in a world of many obstacles.
    pub fn body_clearances_in(
        &self,
        x: &SVector<f64, NX>,
        index: &ObstacleIndex,
    ) -> Vec<Option<Clearance>> {
        let mut near = Vec::new();
        self.body_polygons(x)
            .into_iter()
            .map(|(body, polygon)| {
                closest_in(&polygon, self.obstacles, index, &mut near).map(
                    |(distance, obstacle)| Clearance {
                        distance,
                        body,
                        obstacle,
                    },
                )
            })
            .collect()
    }

    /// The closest body-obstacle pair at `x` by exact signed distance; `None` without
    /// obstacles.
    pub fn clearance(&self, x: &SVector<f64, NX>) -> Option<Clearance> {
        self.body_clearances(x)
            .into_iter()
            .flatten()
            .min_by(|a, b| a.distance.total_cmp(&b.distance))
    }

    /// The first obstacle (index) that the vehicle's link segment
    /// ([`PlannedVehicle::link_segment`]) at `x` touches or passes through.
    pub fn link_blocked_by<const NR: usize>(&self, x: &SVector<f64, NX>) -> Option<usize>
    where
        V: PlannedVehicle<NX, NU, NR>,
    {
        let (a, b) = self.params.link_segment(x)?;
        self.obstacles
            .iter()
            .position(|obstacle| segment_distance(a, b, &obstacle.polygon) <= 0.0)
    }
}

/// The obstacle closest to `polygon` (exact signed distance) and that distance, asking
/// `index` for the obstacles within a growing reach: an obstacle outside the reach is
/// farther than it, so the first reach that holds a candidate at most that far away holds the
/// closest one.
pub fn closest_in(
    polygon: &ConvexPolygon,
    obstacles: &[Obstacle],
    index: &ObstacleIndex,
    near: &mut Vec<usize>,
) -> Option<(f64, usize)> {
    if obstacles.is_empty() {
        return None;
    }
    let (lo, hi) = polygon.bounding_box();
    let mut reach = 0.5;
    loop {
        index.near(lo, hi, reach, near);
        let mut best: Option<(f64, usize)> = None;
        for &i in near.iter() {
            let distance = signed_distance(polygon, &obstacles[i].polygon);
            if best.is_none_or(|(d, _)| distance < d) {
                best = Some((distance, i));
            }
        }
        match best {
            Some((d, _)) if d <= reach || near.len() == obstacles.len() => return best,
            _ if !reach.is_finite() || reach > 1e300 => {
                // Nothing in range of any finite reach (coordinates beyond f64's range):
                // every obstacle.
                return obstacles
                    .iter()
                    .enumerate()
                    .map(|(i, o)| (signed_distance(polygon, &o.polygon), i))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
            }
            _ => reach *= 8.0,
        }
    }
}

impl World<'_> {
    /// The load's box at state `x`: centred at `(y_L, z_L)`, rotated by `phi_L`.
    pub fn load_polygon(&self, x: &State) -> ConvexPolygon {
        self.body_polygon(Body::Load, x)
    }

    /// The link's box at state `x`: centred halfway between load and quadrotor, rotated by
    /// `phi_L`, so that it covers the segment [`World::link_segment`].
    pub fn link_polygon(&self, x: &State) -> ConvexPolygon {
        self.body_polygon(Body::Link, x)
    }

    /// The link (cable or rod) as a segment from the load to the quadrotor.
    pub fn link_segment(&self, x: &State) -> (Point, Point) {
        let quad = quadload_physics::taut::quad_position(self.params, x);
        ([x[0], x[1]], [quad[0], quad[1]])
    }
}
