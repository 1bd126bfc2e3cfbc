//! What a configuration of the search keeps clear of: every body inside the world box and
//! `d_min` plus the search's margin from every obstacle, the obstacles asked by place
//! ([`ObstacleIndex`]) and a disc around the vehicle sparing the exact distances where no
//! obstacle's bounding box comes near; a straight segment between two configurations checked
//! densely.

use nalgebra::SVector;
use quadload_physics::bodies::BodyKind;

use super::{cost, Sc, POSITION_STEP};
use crate::geometry::signed_distance;
use crate::vehicle::{search_state, PlannedVehicle};
use crate::world::ObstacleIndex;

/// What a configuration keeps clear of: the obstacles by place, and the distance it keeps
/// from them (`d_min` and the search's margin).
pub(super) struct Clearing<'a, V, const NX: usize, const NU: usize, const NR: usize> {
    scenario: &'a Sc<V, NX, NU>,
    index: ObstacleIndex,
    margin: f64,
    /// The vehicle's count of nonlinear variables, which its trait needs.
    _nonlinear: [(); NR],
}

impl<'a, V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>
    Clearing<'a, V, NX, NU, NR>
{
    pub(super) fn new(scenario: &'a Sc<V, NX, NU>, extra: f64) -> Self {
        Self {
            scenario,
            index: ObstacleIndex::new(
                &scenario.obstacles,
                scenario.bounds.world_y,
                scenario.bounds.world_z,
            ),
            margin: scenario.problem.d_min
                + scenario
                    .margins
                    .least(scenario.bodies.iter().map(|(b, _)| *b))
                + extra,
            _nonlinear: [(); NR],
        }
    }

    pub(super) fn free(&self, q: [f64; 3], near: &mut Vec<usize>) -> bool {
        let scenario = self.scenario;
        let x: SVector<f64, NX> = search_state::<V, NX, NU, NR>(q);
        let world = scenario.world();
        let inside = |polygon: &crate::geometry::ConvexPolygon| {
            polygon
                .vertices()
                .iter()
                .all(|vertex| scenario.bounds.world_contains(*vertex))
        };
        // The link lies between the other bodies.
        let all_inside = V::BODIES
            .iter()
            .filter(|&&body| body != BodyKind::Link)
            .all(|&body| inside(&world.body_polygon(body, &x)));
        if !all_inside {
            return false;
        }
        // A disc holds the whole vehicle: where no obstacle's bounding box comes within the
        // margin of it, no exact distance is needed.
        let (center, radius) = scenario.params.search_disc(q, &scenario.bodies);
        self.index.near(
            [center[0] - radius, center[1] - radius],
            [center[0] + radius, center[1] + radius],
            self.margin,
            near,
        );
        near.retain(|&i| {
            let (lo, hi) = scenario.obstacles[i].polygon.bounding_box();
            let dy = (lo[0] - center[0]).max(center[0] - hi[0]).max(0.0);
            let dz = (lo[1] - center[1]).max(center[1] - hi[1]).max(0.0);
            (dy * dy + dz * dz).sqrt() - radius < self.margin
        });
        if near.is_empty() {
            return true;
        }
        world.body_polygons(&x).iter().all(|(_, polygon)| {
            near.iter()
                .all(|&i| signed_distance(polygon, &scenario.obstacles[i].polygon) >= self.margin)
        })
    }

    /// Is the straight segment between two configurations collision-free (checked densely)?
    pub(super) fn segment_free(&self, a: [f64; 3], b: [f64; 3]) -> bool {
        let steps = (cost(self.scenario, a, b) / (0.25 * POSITION_STEP))
            .ceil()
            .max(1.0) as usize;
        let mut near = Vec::new();
        (0..=steps).all(|i| {
            let t = i as f64 / steps as f64;
            self.free(
                [
                    a[0] + t * (b[0] - a[0]),
                    a[1] + t * (b[1] - a[1]),
                    a[2] + t * (b[2] - a[2]),
                ],
                &mut near,
            )
        })
    }
}
