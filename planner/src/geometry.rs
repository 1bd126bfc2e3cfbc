//! Planar geometry for obstacle avoidance: convex polygons, their H-representations, the
//! rectangular bodies of the quadrotor and the load, and exact distances.
//!
//! Points are `[y, z]` pairs in the world plane. The planner encodes collision avoidance
//! through the OBCA dual reformulation (`shared/physics.md`), which needs obstacles as
//! `{y : A y <= b}` ([`ConvexPolygon::h_representation`]) and bodies as `{y : G y <= g}`
//! ([`BoxBody::g_h_representation`]). The exact distances here ([`distance`],
//! [`signed_distance`], [`segment_distance`], [`point_distance`]) are computed directly from
//! the vertices, independently of that reformulation, so that planned trajectories can be
//! verified against them.

use thiserror::Error;

/// A point `[y, z]` of the plane.
pub type Point = [f64; 2];

/// Relative tolerance on turns: a turn whose sine is below this is "straight".
const TURN_EPS: f64 = 1e-9;

/// Why a list of vertices is not a valid convex polygon. Vertex indices are 0-based
/// positions in the list as given.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum GeometryError {
    /// Fewer than three distinct vertices (consecutive repeats and a closing vertex equal to
    /// the first are not counted).
    #[error("not closed: a polygon needs at least 3 distinct vertices (got {distinct})")]
    TooFewVertices {
        /// Number of distinct vertices found.
        distinct: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {index} = ({y}, {z}) is not finite")]
    NonFinite { index: usize, y: f64, z: f64 },
    /// All vertices lie on one line.
    #[error("zero area: the vertices are collinear")]
    ZeroArea,
    /// Two edges that do not share a vertex meet (edge `i` runs from vertex `i` to `i + 1`).
    #[error("vertices are self-intersecting (edge {first} meets edge {second})")]
    SelfIntersecting { first: usize, second: usize },
    /// The boundary turns the other way (or doubles back) at this vertex.
    #[error("vertices are not convex (turn changes direction at vertex {index})")]
    NotConvex { index: usize },
}

/// The set `{y : a_i . y <= b_i for every i}`, one row per polygon edge, with unit outward
/// normals `a_i`. Row `i` belongs to edge `i`, which runs from vertex `i` to vertex `i + 1`
/// of the (counter-clockwise) polygon.
#[derive(Clone, Debug, PartialEq)]
pub struct HalfSpaces {
    /// Unit outward normals.
    pub a: Vec<[f64; 2]>,
    /// Offsets: `b_i = a_i . v` for any vertex `v` on edge `i`.
    pub b: Vec<f64>,
}

impl HalfSpaces {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.a.len()
    }

    /// `true` when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.a.is_empty()
    }

    /// `max_i (a_i . p - b_i)`: negative inside, zero on the boundary, positive outside.
    pub fn max_violation(&self, p: Point) -> f64 {
        self.a
            .iter()
            .zip(&self.b)
            .map(|(a, b)| dot(*a, p) - b)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// `true` when `a_i . p <= b_i + tol` for every row.
    pub fn contains(&self, p: Point, tol: f64) -> bool {
        self.max_violation(p) <= tol
    }
}

/// A convex polygon with its vertices in counter-clockwise order.
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexPolygon {
    vertices: Vec<Point>,
}

impl ConvexPolygon {
    /// Builds a convex polygon from its vertices, in either orientation.
    ///
    /// A closing vertex equal to the first one and consecutive repeats are dropped, and so
    /// are vertices in the middle of a straight edge. Clockwise input is reversed, so
    /// [`vertices`](Self::vertices) is always counter-clockwise (its first vertex may then
    /// differ from the first one given).
    ///
    /// Errors: non-finite coordinates, fewer than 3 distinct vertices, zero area (all
    /// collinear), self-intersection, non-convexity (naming the 0-based input index of the
    /// vertex where the turn changes direction).
    pub fn from_vertices(vertices: &[Point]) -> Result<Self, GeometryError> {
        for (index, v) in vertices.iter().enumerate() {
            if !(v[0].is_finite() && v[1].is_finite()) {
                return Err(GeometryError::NonFinite {
                    index,
                    y: v[0],
                    z: v[1],
                });
            }
        }
        // Distinct consecutive vertices, with their input indices.
        let mut pts: Vec<(usize, Point)> = Vec::with_capacity(vertices.len());
        for (i, &v) in vertices.iter().enumerate() {
            match pts.last() {
                Some(&(_, last)) if last == v => {}
                _ => pts.push((i, v)),
            }
        }
        while pts.len() > 1 && pts[0].1 == pts[pts.len() - 1].1 {
            pts.pop();
        }
        if pts.len() < 3 {
            return Err(GeometryError::TooFewVertices {
                distinct: pts.len(),
            });
        }
        let corners: Vec<Point> = pts.iter().map(|p| p.1).collect();
        if all_collinear(&corners) {
            return Err(GeometryError::ZeroArea);
        }
        let n = pts.len();
        // Simple polygon: edges that share no vertex must not meet.
        for i in 0..n {
            for j in (i + 2)..n {
                if i == 0 && j == n - 1 {
                    continue; // adjacent through the closing edge
                }
                let (a0, a1) = (pts[i].1, pts[(i + 1) % n].1);
                let (b0, b1) = (pts[j].1, pts[(j + 1) % n].1);
                if segments_meet(a0, a1, b0, b1) {
                    return Err(GeometryError::SelfIntersecting {
                        first: pts[i].0,
                        second: pts[j].0,
                    });
                }
            }
        }
        let orientation = signed_area(&corners).signum();
        // Turns at every vertex must agree with the orientation; straight vertices are dropped.
        let mut kept: Vec<Point> = Vec::with_capacity(n);
        for k in 0..n {
            let prev = pts[(k + n - 1) % n].1;
            let (index, cur) = pts[k];
            let next = pts[(k + 1) % n].1;
            let e1 = sub(cur, prev);
            let e2 = sub(next, cur);
            let scale = norm(e1) * norm(e2);
            let turn = cross(e1, e2);
            if turn.abs() <= TURN_EPS * scale {
                if dot(e1, e2) < 0.0 {
                    return Err(GeometryError::NotConvex { index });
                }
                continue; // straight through: not a corner
            }
            if turn.signum() != orientation {
                return Err(GeometryError::NotConvex { index });
            }
            kept.push(cur);
        }
        if kept.len() < 3 {
            return Err(GeometryError::ZeroArea);
        }
        if orientation < 0.0 {
            kept.reverse();
        }
        Ok(Self { vertices: kept })
    }

    /// An axis-aligned rectangle `[y0, y1] x [z0, z1]`.
    pub fn rectangle(y: [f64; 2], z: [f64; 2]) -> Result<Self, GeometryError> {
        Self::from_vertices(&[[y[0], z[0]], [y[1], z[0]], [y[1], z[1]], [y[0], z[1]]])
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[Point] {
        &self.vertices
    }

    /// Number of vertices (= number of edges).
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// Always `false`: a valid polygon has at least 3 vertices.
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// Edge `i`, from vertex `i` to vertex `i + 1` (cyclically).
    pub fn edge(&self, i: usize) -> (Point, Point) {
        let n = self.vertices.len();
        (self.vertices[i % n], self.vertices[(i + 1) % n])
    }

    /// All edges, in order.
    pub fn edges(&self) -> impl Iterator<Item = (Point, Point)> + '_ {
        (0..self.len()).map(|i| self.edge(i))
    }

    /// Area (positive).
    pub fn area(&self) -> f64 {
        signed_area(&self.vertices)
    }

    /// Centroid of the enclosed area.
    pub fn centroid(&self) -> Point {
        let (mut cy, mut cz, mut a2) = (0.0, 0.0, 0.0);
        for (p, q) in self.edges() {
            let c = cross(p, q);
            a2 += c;
            cy += (p[0] + q[0]) * c;
            cz += (p[1] + q[1]) * c;
        }
        [cy / (3.0 * a2), cz / (3.0 * a2)]
    }

    /// Axis-aligned bounding box `([y_min, z_min], [y_max, z_max])`.
    pub fn bounding_box(&self) -> (Point, Point) {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for v in &self.vertices {
            for d in 0..2 {
                lo[d] = lo[d].min(v[d]);
                hi[d] = hi[d].max(v[d]);
            }
        }
        (lo, hi)
    }

    /// The same polygon moved by `offset`.
    pub fn translated(&self, offset: Point) -> Self {
        Self {
            vertices: self.vertices.iter().map(|v| add(*v, offset)).collect(),
        }
    }

    /// The polygon rotated by `angle` about the origin, then moved by `offset`:
    /// `v -> R(angle) v + offset` with `R = [[cos, -sin], [sin, cos]]`.
    pub fn transformed(&self, angle: f64, offset: Point) -> Self {
        Self {
            vertices: self
                .vertices
                .iter()
                .map(|v| add(rotate(*v, angle), offset))
                .collect(),
        }
    }

    /// One row per edge, unit outward normals: the polygon is `{y : a_i . y <= b_i}`.
    pub fn h_representation(&self) -> HalfSpaces {
        let mut a = Vec::with_capacity(self.len());
        let mut b = Vec::with_capacity(self.len());
        for (p, q) in self.edges() {
            let n = outward_normal(p, q);
            a.push(n);
            b.push(0.5 * (dot(n, p) + dot(n, q)));
        }
        HalfSpaces { a, b }
    }

    /// `true` when `p` is inside or on the boundary (within `tol`).
    pub fn contains(&self, p: Point, tol: f64) -> bool {
        self.edges()
            .all(|(a, b)| dot(outward_normal(a, b), sub(p, a)) <= tol)
    }
}

/// A rectangular body `width x height` centred at the origin of its own frame (the
/// quadrotor's or the load's bounding box).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxBody {
    /// Extent along the body's own y axis (m).
    pub width: f64,
    /// Extent along the body's own z axis (m).
    pub height: f64,
}

impl BoxBody {
    /// `B = {y : G y <= g}` in the body frame: rows `(1,0), (0,1), (-1,0), (0,-1)`,
    /// `g = (w/2, h/2, w/2, h/2)`.
    pub fn g_h_representation(&self) -> ([[f64; 2]; 4], [f64; 4]) {
        let (hw, hh) = (0.5 * self.width, 0.5 * self.height);
        (
            [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]],
            [hw, hh, hw, hh],
        )
    }

    /// Half the diagonal: the radius of the smallest circle around the box.
    pub fn half_diagonal(&self) -> f64 {
        0.5 * self.width.hypot(self.height)
    }

    /// The four corners of `R(angle) B + center`, counter-clockwise, starting at the
    /// body-frame corner `(-w/2, -h/2)`.
    pub fn corners(&self, center: Point, angle: f64) -> [Point; 4] {
        let (hw, hh) = (0.5 * self.width, 0.5 * self.height);
        [[-hw, -hh], [hw, -hh], [hw, hh], [-hw, hh]].map(|c| add(rotate(c, angle), center))
    }

    /// The half extents `g` of the box as `{y : G y <= g}` (the second part of
    /// [`g_h_representation`](Self::g_h_representation)).
    pub fn half_extents(&self) -> [f64; 4] {
        self.g_h_representation().1
    }

    /// The box rotated by `angle` (`R = [[cos, -sin], [sin, cos]]`) and moved to `center`.
    pub fn placed(&self, center: Point, angle: f64) -> ConvexPolygon {
        // A rotated rectangle is convex and counter-clockwise by construction.
        ConvexPolygon {
            vertices: self.corners(center, angle).to_vec(),
        }
    }
}

impl ConvexPolygon {
    /// The polygon of a placed box's four corners, counter-clockwise (as
    /// [`quadload_physics::vehicle::world_vertices`] gives them for positive half extents);
    /// not checked.
    pub(crate) fn from_box_corners(corners: [Point; 4]) -> Self {
        Self {
            vertices: corners.to_vec(),
        }
    }
}

/// Euclidean distance between two convex polygons: 0 when they touch or overlap.
pub fn distance(a: &ConvexPolygon, b: &ConvexPolygon) -> f64 {
    if sat_overlap(a.vertices(), b.vertices(), &axes(&[a, b])) >= 0.0 {
        return 0.0;
    }
    vertex_edge_distance(a, b)
}

/// Signed distance between two convex polygons: the distance when they are apart, minus the
/// penetration depth (the shortest translation that separates them, by the separating axis
/// theorem) when they overlap; 0 when they just touch.
pub fn signed_distance(a: &ConvexPolygon, b: &ConvexPolygon) -> f64 {
    let overlap = sat_overlap(a.vertices(), b.vertices(), &axes(&[a, b]));
    if overlap >= 0.0 {
        -overlap
    } else {
        vertex_edge_distance(a, b)
    }
}

/// Distance from the segment `p0 p1` (the cable) to a convex polygon: 0 when they meet.
pub fn segment_distance(p0: Point, p1: Point, poly: &ConvexPolygon) -> f64 {
    let mut ax = axes(&[poly]);
    let d = sub(p1, p0);
    if norm(d) > 0.0 {
        ax.push(unit([-d[1], d[0]]));
    }
    if sat_overlap(&[p0, p1], poly.vertices(), &ax) >= 0.0 {
        return 0.0;
    }
    let from_ends = poly
        .edges()
        .map(|(a, b)| point_segment_distance(p0, a, b).min(point_segment_distance(p1, a, b)))
        .fold(f64::INFINITY, f64::min);
    let from_vertices = poly
        .vertices()
        .iter()
        .map(|&v| point_segment_distance(v, p0, p1))
        .fold(f64::INFINITY, f64::min);
    from_ends.min(from_vertices)
}

/// Distance from a point to a convex polygon: 0 inside or on the boundary.
pub fn point_distance(p: Point, poly: &ConvexPolygon) -> f64 {
    if poly.contains(p, 0.0) {
        return 0.0;
    }
    poly.edges()
        .map(|(a, b)| point_segment_distance(p, a, b))
        .fold(f64::INFINITY, f64::min)
}

/// Distance from `p` to the segment `a b`.
pub fn point_segment_distance(p: Point, a: Point, b: Point) -> f64 {
    norm(sub(p, closest_on_segment(p, a, b)))
}

/// The point of the segment `a b` closest to `p`.
pub fn closest_on_segment(p: Point, a: Point, b: Point) -> Point {
    let d = sub(b, a);
    let len2 = dot(d, d);
    let t = if len2 > 0.0 {
        (dot(sub(p, a), d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    add(a, scale(d, t))
}

/// The closest points `(p, q)`, `p` on `a` and `q` on `b`, of two disjoint convex polygons;
/// `None` when they touch or overlap. `|q - p|` is [`distance`] to the last bit: the same
/// vertex-edge candidates, the same arithmetic, the first least one kept.
pub fn closest_points(a: &ConvexPolygon, b: &ConvexPolygon) -> Option<(Point, Point)> {
    if sat_overlap(a.vertices(), b.vertices(), &axes(&[a, b])) >= 0.0 {
        return None;
    }
    let mut best: Option<(f64, Point, Point)> = None;
    let mut consider = |p: Point, q: Point| {
        let d = norm(sub(p, q));
        if best.is_none_or(|(least, _, _)| d < least) {
            best = Some((d, p, q));
        }
    };
    for &v in a.vertices() {
        for (e0, e1) in b.edges() {
            consider(v, closest_on_segment(v, e0, e1));
        }
    }
    for &v in b.vertices() {
        for (e0, e1) in a.edges() {
            consider(closest_on_segment(v, e0, e1), v);
        }
    }
    best.map(|(_, p, q)| (p, q))
}

/// Minimum over vertices of each polygon of the distance to the other's edges. Exact for
/// disjoint convex polygons (the closest pair always involves a vertex).
fn vertex_edge_distance(a: &ConvexPolygon, b: &ConvexPolygon) -> f64 {
    let one_way = |p: &ConvexPolygon, q: &ConvexPolygon| {
        p.vertices()
            .iter()
            .flat_map(|&v| {
                q.edges()
                    .map(move |(e0, e1)| point_segment_distance(v, e0, e1))
            })
            .fold(f64::INFINITY, f64::min)
    };
    one_way(a, b).min(one_way(b, a))
}

/// Edge normals of the polygons (the candidate separating axes); an edge of no length (a
/// point body's polygon is four equal vertices) has none.
fn axes(polys: &[&ConvexPolygon]) -> Vec<Point> {
    polys
        .iter()
        .flat_map(|p| {
            p.edges()
                .filter(|(a, b)| a != b)
                .map(|(a, b)| outward_normal(a, b))
        })
        .collect()
}

/// Minimum over the axes of the overlap of the projections (the shortest translation along
/// the axis that separates them, which also covers containment): negative when some axis
/// separates the two point sets.
fn sat_overlap(a: &[Point], b: &[Point], axes: &[Point]) -> f64 {
    let project = |pts: &[Point], n: Point| {
        pts.iter()
            .map(|&p| dot(n, p))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            })
    };
    axes.iter()
        .map(|&n| {
            let (a_lo, a_hi) = project(a, n);
            let (b_lo, b_hi) = project(b, n);
            // How far one must move along +n or -n to separate them.
            (a_hi - b_lo).min(b_hi - a_lo)
        })
        .fold(f64::INFINITY, f64::min)
}

fn all_collinear(v: &[Point]) -> bool {
    // Line through the two farthest-apart points; everything within a relative tolerance.
    let mut best = (0, 0, 0.0);
    for i in 0..v.len() {
        for j in (i + 1)..v.len() {
            let d = norm(sub(v[j], v[i]));
            if d > best.2 {
                best = (i, j, d);
            }
        }
    }
    let (i, j, len) = best;
    if len == 0.0 {
        return true;
    }
    let dir = sub(v[j], v[i]);
    v.iter()
        .all(|&p| cross(dir, sub(p, v[i])).abs() <= TURN_EPS * len * len)
}

/// Do the closed segments `a0 a1` and `b0 b1` have a point in common?
fn segments_meet(a0: Point, a1: Point, b0: Point, b1: Point) -> bool {
    let o1 = cross(sub(a1, a0), sub(b0, a0));
    let o2 = cross(sub(a1, a0), sub(b1, a0));
    let o3 = cross(sub(b1, b0), sub(a0, b0));
    let o4 = cross(sub(b1, b0), sub(a1, b0));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    let on = |p: Point, q0: Point, q1: Point, orientation: f64| {
        orientation == 0.0
            && p[0] >= q0[0].min(q1[0])
            && p[0] <= q0[0].max(q1[0])
            && p[1] >= q0[1].min(q1[1])
            && p[1] <= q0[1].max(q1[1])
    };
    on(b0, a0, a1, o1) || on(b1, a0, a1, o2) || on(a0, b0, b1, o3) || on(a1, b0, b1, o4)
}

fn signed_area(v: &[Point]) -> f64 {
    let n = v.len();
    0.5 * (0..n).map(|i| cross(v[i], v[(i + 1) % n])).sum::<f64>()
}

/// Unit outward normal of the counter-clockwise edge `p -> q`.
fn outward_normal(p: Point, q: Point) -> Point {
    let d = sub(q, p);
    unit([d[1], -d[0]])
}

/// `R(angle) v` with `R = [[cos, -sin], [sin, cos]]`.
pub fn rotate(v: Point, angle: f64) -> Point {
    let (s, c) = angle.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

fn add(a: Point, b: Point) -> Point {
    [a[0] + b[0], a[1] + b[1]]
}
fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1]]
}
fn scale(a: Point, s: f64) -> Point {
    [a[0] * s, a[1] * s]
}
fn dot(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
fn cross(a: Point, b: Point) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
fn norm(a: Point) -> f64 {
    a[0].hypot(a[1])
}
fn unit(a: Point) -> Point {
    scale(a, 1.0 / norm(a))
}
