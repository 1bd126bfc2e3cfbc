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
//! Only the configuration `(y_L, z_L, phi_L, phi_Q)` (states 0..4) places a body; the
//! velocity columns of [`vertices_jacobian`] are zero.

use nalgebra::{SMatrix, SVector};
use num_dual::{Dual64, DualNum};

use crate::taut::{idx, State};
use crate::vehicle::Vehicle;
use crate::Params;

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

/// `(y_L, z_L, phi_L, phi_Q)` of a load vehicle's state: the part that places its bodies.
pub fn configuration(x: &State) -> [f64; 4] {
    [x[idx::Y_L], x[idx::Z_L], x[idx::PHI_L], x[idx::PHI_Q]]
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

/// The world vertices of the load vehicle's body `kind` with half extents `g` at
/// configuration `s = (y_L, z_L, phi_L, phi_Q)` for link length `l`, over any number type,
/// in the order of [`corners`].
pub fn world_vertices_generic<D: DualNum<Primitive = f64> + Copy>(
    kind: BodyKind,
    g: &[f64; 4],
    l: f64,
    s: &[D; 4],
) -> [[D; 2]; 4] {
    let (along, turns_with_quad) = kind.placement();
    let (sl, cl) = (s[2].sin(), s[2].cos());
    let centre = [s[0] - sl * (along * l), s[1] + cl * (along * l)];
    let (st, ct) = if turns_with_quad {
        (s[3].sin(), s[3].cos())
    } else {
        (sl, cl)
    };
    box_vertices(centre, st, ct, g)
}

/// Centre and rotation angle of body `kind` at state `x`.
pub fn body_pose(kind: BodyKind, params: &Params, x: &State) -> ([f64; 2], f64) {
    let (along, turns_with_quad) = kind.placement();
    let (s, c) = (x[idx::PHI_L].sin(), x[idx::PHI_L].cos());
    let centre = [
        x[idx::Y_L] - s * (along * params.l),
        x[idx::Z_L] + c * (along * params.l),
    ];
    let angle = if turns_with_quad {
        x[idx::PHI_Q]
    } else {
        x[idx::PHI_L]
    };
    (centre, angle)
}

/// The world vertices of any vehicle's body `kind` with half extents `g` at state `x`,
/// counter-clockwise (for positive half extents), in the order of [`corners`].
pub fn world_vertices<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
    kind: BodyKind,
    g: &[f64; 4],
    vehicle: &V,
    x: &SVector<f64, NX>,
) -> [[f64; 2]; 4] {
    vehicle.body_vertices(kind, g, &(*x).into())
}

/// The world vertices of any vehicle's body `kind` at `x` and their exact Jacobian with
/// respect to the states: row `2 i + j` is coordinate `j` (`0`: y, `1`: z) of vertex `i`, by
/// forward-mode dual numbers through [`Vehicle::body_vertices`], one direction per state
/// (the columns of states that do not place the body come out zero).
pub fn vertices_jacobian<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
    kind: BodyKind,
    g: &[f64; 4],
    vehicle: &V,
    x: &SVector<f64, NX>,
) -> ([[f64; 2]; 4], SMatrix<f64, 8, NX>) {
    let vertices = world_vertices(kind, g, vehicle, x);
    let mut jacobian = SMatrix::<f64, 8, NX>::zeros();
    for state in 0..NX {
        let seeded: [Dual64; NX] =
            std::array::from_fn(|b| Dual64::new(x[b], if state == b { 1.0 } else { 0.0 }));
        let v = vehicle.body_vertices(kind, g, &seeded);
        for (i, vertex) in v.iter().enumerate() {
            for (j, coordinate) in vertex.iter().enumerate() {
                jacobian[(2 * i + j, state)] = coordinate.eps;
            }
        }
    }
    (vertices, jacobian)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> State {
        State::from_column_slice(&[0.3, -1.2, 0.4, -0.25, 1.0, -0.5, 0.2, 0.1])
    }

    #[test]
    fn names_round_trip() {
        for kind in BodyKind::ALL {
            assert_eq!(BodyKind::from_name(kind.name()), Some(kind));
        }
        assert_eq!(BodyKind::from_name("rotor"), None);
    }

    #[test]
    fn vertices_are_the_pose_applied_to_the_corners() {
        let params = Params::default();
        let x = state();
        let g = [0.3, 0.05, 0.25, 0.07];
        for kind in BodyKind::ALL {
            let (centre, angle) = body_pose(kind, &params, &x);
            let (s, c) = angle.sin_cos();
            for (v, corner) in world_vertices(kind, &g, &params, &x)
                .iter()
                .zip(corners(&g))
            {
                let expected = [
                    centre[0] + c * corner[0] - s * corner[1],
                    centre[1] + s * corner[0] + c * corner[1],
                ];
                assert!((v[0] - expected[0]).abs() < 1e-15 && (v[1] - expected[1]).abs() < 1e-15);
            }
        }
        // The quadrotor's box is centred at the quadrotor, the load's at the load.
        let quad = crate::taut::quad_position(&params, &x);
        let (centre, angle) = body_pose(BodyKind::Quadrotor, &params, &x);
        assert!((centre[0] - quad[0]).abs() < 1e-15 && (centre[1] - quad[1]).abs() < 1e-15);
        assert_eq!(angle, x[idx::PHI_Q]);
        let (centre, angle) = body_pose(BodyKind::Load, &params, &x);
        assert_eq!(centre, [x[idx::Y_L], x[idx::Z_L]]);
        assert_eq!(angle, x[idx::PHI_L]);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let params = Params::default();
        let x = state();
        let g = [0.3, 0.05, 0.25, 0.07];
        let flat = |x: &State, kind| -> [f64; 8] {
            let v = world_vertices(kind, &g, &params, x);
            std::array::from_fn(|r| v[r / 2][r % 2])
        };
        for kind in BodyKind::ALL {
            let (vertices, jacobian) = vertices_jacobian(kind, &g, &params, &x);
            assert_eq!(vertices, world_vertices(kind, &g, &params, &x));
            for state in 0..8 {
                let h = 1e-6;
                let (mut plus, mut minus) = (x, x);
                plus[state] += h;
                minus[state] -= h;
                let (p, m) = (flat(&plus, kind), flat(&minus, kind));
                for r in 0..8 {
                    let fd = (p[r] - m[r]) / (2.0 * h);
                    assert!(
                        (jacobian[(r, state)] - fd).abs() < 1e-8,
                        "{kind:?} row {r} state {state}: {} vs {fd}",
                        jacobian[(r, state)]
                    );
                }
            }
        }
    }
}
