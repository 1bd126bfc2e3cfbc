//! The vehicle's collision bodies: the quadrotor's box, the load's box and the link's thin
//! box, where each sits at a state and where its corners are in the world plane.
//!
//! One definition for everyone who asks where a body is: the planner's OBCA rows and
//! world-box rows, its verification and warm starts, and the controllers, which linearize
//! body vertices in the state to keep them on the free side of the planner's corridor.
//!
//! What must hold:
//! - a body is a box `{y : G y <= g}` in its own frame, with `G` the rows [`G_MATRIX`]
//!   `(1,0), (0,1), (-1,0), (0,-1)` and `g` its four half extents (`+y, +z, -y, -z`);
//! - the box is turned by `R(theta) = [[cos, -sin], [sin, cos]]` and centred on the link at
//!   `(y_L - f l sin phi_L, z_L + f l cos phi_L)`, `f` = [`BodyKind::placement`]'s fraction
//!   (load 0, link 1/2, quadrotor 1) and `theta` = `phi_Q` for the quadrotor, `phi_L` for
//!   the load and the link;
//! - world vertices are `centre + R(theta) corner`, corners counter-clockwise from
//!   `(-g_3, -g_4)` ([`corners`]); the generic and the `f64` functions evaluate the same
//!   arithmetic in the same order, so the planner's dual-number derivatives and the `f64`
//!   callers see the same vertices to the last bit.
//!
//! This module is the geometry alone and imports nothing of the crate: where a vehicle puts
//! its bodies is the vehicle's (`Vehicle::body_vertices`; the load vehicle's in
//! [`crate::taut`]), the world vertices of any vehicle's body and their Jacobian are
//! [`crate::vehicle::world_vertices`] and [`crate::vehicle::vertices_jacobian`].

use num_dual::DualNum;

/// The rows of `G` of every body box `{y : G y <= g}`, in the body frame.
pub const G_MATRIX: [[f64; 2]; 4] = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]];

/// Which body a collision box is attached to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BodyKind {
    /// Centred at the quadrotor, rotated by `phi_Q`.
    Quadrotor,
    /// Centred at the load, rotated by `phi_L`.
    Load,
    /// The link: centred halfway between load and quadrotor, rotated by `phi_L` (a box
    /// `diameter x l` along the segment load-quadrotor).
    Link,
}

impl BodyKind {
    /// The three bodies, in the order the planner and its files list them.
    pub const ALL: [BodyKind; 3] = [BodyKind::Quadrotor, BodyKind::Load, BodyKind::Link];

    /// Where the box centre sits along the link from the load, as a fraction of `l`
    /// (centre `(y_L - f l sin phi_L, z_L + f l cos phi_L)`), and whether the box turns with
    /// `phi_Q` (`true`) or with `phi_L`.
    pub fn placement(self) -> (f64, bool) {
        match self {
            BodyKind::Quadrotor => (1.0, true),
            BodyKind::Load => (0.0, false),
            BodyKind::Link => (0.5, false),
        }
    }

    /// `"quadrotor"`, `"load"` or `"link"` (the names in the planner's files).
    pub fn name(self) -> &'static str {
        match self {
            BodyKind::Quadrotor => "quadrotor",
            BodyKind::Load => "load",
            BodyKind::Link => "link",
        }
    }

    /// The body of a [`name`](Self::name).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|kind| kind.name() == name)
    }
}

/// The corners of the box `{y : G y <= g}` in its own frame, counter-clockwise from
/// `(-g_3, -g_4)`.
pub fn corners(g: &[f64; 4]) -> [[f64; 2]; 4] {
    [[-g[2], -g[3]], [g[0], -g[3]], [g[0], g[1]], [-g[2], g[1]]]
}

/// The world vertices of the box with half extents `g` centred at `centre` and turned by the
/// angle whose sine and cosine are `sin`, `cos`, over any number type, in the order of
/// [`corners`]: every vehicle's bodies are placed by this.
pub fn box_vertices<D: DualNum<Primitive = f64> + Copy>(
    centre: [D; 2],
    sin: D,
    cos: D,
    g: &[f64; 4],
) -> [[D; 2]; 4] {
    corners(g).map(|c| {
        [
            centre[0] + cos * c[0] - sin * c[1],
            centre[1] + sin * c[0] + cos * c[1],
        ]
    })
}
