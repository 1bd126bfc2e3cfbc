//! Convex polygons, H-representations, boxes and exact distances, checked against
//! hand-computed values, an independent winding-number test and brute-force sampling.

use std::f64::consts::{FRAC_PI_4, PI, SQRT_2};

use quadload_planner::geometry::{
    distance, point_distance, segment_distance, signed_distance, BoxBody, ConvexPolygon,
    GeometryError, Point,
};

/// A small deterministic generator (xorshift64*), so the tests need no extra dependency.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let r = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (r >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

fn poly(v: &[Point]) -> ConvexPolygon {
    ConvexPolygon::from_vertices(v).expect("valid polygon")
}

fn square(y0: f64, z0: f64, side: f64) -> ConvexPolygon {
    poly(&[
        [y0, z0],
        [y0 + side, z0],
        [y0 + side, z0 + side],
        [y0, z0 + side],
    ])
}

/// A random convex polygon: points at sorted random angles on an ellipse, rotated and moved
/// to a random centre in `[-spread, spread]^2`.
fn random_polygon(rng: &mut Rng, spread: f64, size: f64) -> ConvexPolygon {
    let center = [rng.range(-spread, spread), rng.range(-spread, spread)];
    let n = 3 + (rng.uniform() * 6.0) as usize;
    let mut angles: Vec<f64> = (0..n).map(|_| rng.range(0.0, 2.0 * PI)).collect();
    angles.sort_by(f64::total_cmp);
    let (ra, rb, rot) = (
        rng.range(0.3, 1.0) * size,
        rng.range(0.3, 1.0) * size,
        rng.range(0.0, PI),
    );
    let (s, c) = rot.sin_cos();
    let pts: Vec<Point> = angles
        .iter()
        .map(|t| {
            let (y, z) = (ra * t.cos(), rb * t.sin());
            [center[0] + c * y - s * z, center[1] + s * y + c * z]
        })
        .collect();
    // Random angles may bunch up into a sliver; retry the rare degenerate draws.
    match ConvexPolygon::from_vertices(&pts) {
        Ok(p) if p.area() > 1e-3 * size * size => p,
        _ => random_polygon(rng, spread, size),
    }
}

/// Winding number of the closed vertex loop around `p` (independent of the H-representation).
fn winding_number(vertices: &[Point], p: Point) -> i32 {
    let n = vertices.len();
    let mut w = 0;
    for i in 0..n {
        let (a, b) = (vertices[i], vertices[(i + 1) % n]);
        let side = (b[0] - a[0]) * (p[1] - a[1]) - (p[0] - a[0]) * (b[1] - a[1]);
        if a[1] <= p[1] {
            if b[1] > p[1] && side > 0.0 {
                w += 1;
            }
        } else if b[1] <= p[1] && side < 0.0 {
            w -= 1;
        }
    }
    w
}

fn boundary_samples(p: &ConvexPolygon, per_edge: usize) -> Vec<Point> {
    let mut out = Vec::new();
    for (a, b) in p.edges() {
        for k in 0..per_edge {
            let t = k as f64 / per_edge as f64;
            out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    out
}

fn max_edge(p: &ConvexPolygon) -> f64 {
    p.edges()
        .map(|(a, b)| (b[0] - a[0]).hypot(b[1] - a[1]))
        .fold(0.0, f64::max)
}

fn signed_area(v: &[Point]) -> f64 {
    let n = v.len();
    0.5 * (0..n)
        .map(|i| v[i][0] * v[(i + 1) % n][1] - v[(i + 1) % n][0] * v[i][1])
        .sum::<f64>()
}

// ---------------------------------------------------------------- construction and errors

#[test]
fn counter_clockwise_input_is_kept() {
    let p = square(0.0, 0.0, 2.0);
    assert_eq!(p.len(), 4);
    assert_eq!(p.vertices()[0], [0.0, 0.0]);
    assert!((p.area() - 4.0).abs() < 1e-12);
    assert!((signed_area(p.vertices()) - 4.0).abs() < 1e-12);
    let c = p.centroid();
    assert!((c[0] - 1.0).abs() < 1e-12 && (c[1] - 1.0).abs() < 1e-12);
}

#[test]
fn clockwise_input_is_reordered() {
    let cw = [[0.0, 0.0], [0.0, 1.0], [2.0, 1.0], [2.0, 0.0]];
    let p = poly(&cw);
    assert!(signed_area(p.vertices()) > 0.0, "stored counter-clockwise");
    assert!((p.area() - 2.0).abs() < 1e-12);
    for v in cw {
        assert!(p.vertices().contains(&v));
    }
}

#[test]
fn repeated_closing_vertex_is_dropped() {
    let p = poly(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]);
    assert_eq!(p.len(), 3);
    // Consecutive repeats and points in the middle of an edge are dropped as well.
    let p = poly(&[
        [0.0, 0.0],
        [0.5, 0.0],
        [1.0, 0.0],
        [1.0, 0.0],
        [1.0, 1.0],
        [0.0, 1.0],
    ]);
    assert_eq!(p.len(), 4);
}

#[test]
fn too_few_vertices_is_refused() {
    for v in [
        vec![],
        vec![[0.0, 0.0]],
        vec![[0.0, 0.0], [1.0, 0.0]],
        vec![[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]],
        vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 0.0]],
    ] {
        let e = ConvexPolygon::from_vertices(&v).unwrap_err();
        assert!(matches!(e, GeometryError::TooFewVertices { .. }), "{e:?}");
        assert!(
            e.to_string()
                .contains("not closed: a polygon needs at least 3 distinct vertices"),
            "{e}"
        );
    }
}

#[test]
fn collinear_vertices_are_refused() {
    for v in [
        vec![[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]],
        vec![[0.0, 0.0], [1.0, 0.0], [3.0, 0.0], [2.0, 0.0]],
    ] {
        let e = ConvexPolygon::from_vertices(&v).unwrap_err();
        assert_eq!(e, GeometryError::ZeroArea);
        assert!(e.to_string().contains("zero area"));
    }
}

#[test]
fn non_finite_coordinates_are_refused() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = ConvexPolygon::from_vertices(&[[0.0, 0.0], [1.0, 0.0], [1.0, bad], [0.0, 1.0]])
            .unwrap_err();
        assert!(
            matches!(e, GeometryError::NonFinite { index: 2, .. }),
            "{e:?}"
        );
        assert!(e.to_string().contains("vertex 2"), "{e}");
    }
}

#[test]
fn non_convex_names_the_reflex_vertex() {
    // An arrow head: vertex 3 (0.5, 0.4) is pushed inside.
    let ccw = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.5, 0.4], [0.0, 1.0]];
    let e = ConvexPolygon::from_vertices(&ccw).unwrap_err();
    assert_eq!(e, GeometryError::NotConvex { index: 3 });
    assert_eq!(
        e.to_string(),
        "vertices are not convex (turn changes direction at vertex 3)"
    );
    // The same shape clockwise: the reflex vertex is now at index 1.
    let cw = [[0.0, 1.0], [0.5, 0.4], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
    assert_eq!(
        ConvexPolygon::from_vertices(&cw).unwrap_err(),
        GeometryError::NotConvex { index: 1 }
    );
    // A spike that doubles back along an edge.
    let spike = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [2.0, 0.5], [0.0, 1.0]];
    assert!(matches!(
        ConvexPolygon::from_vertices(&spike).unwrap_err(),
        GeometryError::NotConvex { .. } | GeometryError::SelfIntersecting { .. }
    ));
}

#[test]
fn self_intersecting_is_refused() {
    let bowtie = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
    let e = ConvexPolygon::from_vertices(&bowtie).unwrap_err();
    assert!(matches!(e, GeometryError::SelfIntersecting { .. }), "{e:?}");
    assert!(e.to_string().contains("self-intersecting"), "{e}");
    // A pentagram turns the same way at every vertex but winds twice.
    let star: Vec<Point> = (0..5)
        .map(|k| {
            let t = PI / 2.0 + 4.0 * PI * k as f64 / 5.0;
            [t.cos(), t.sin()]
        })
        .collect();
    assert!(matches!(
        ConvexPolygon::from_vertices(&star).unwrap_err(),
        GeometryError::SelfIntersecting { .. }
    ));
}

// ---------------------------------------------------------------- H-representation

#[test]
fn h_representation_has_unit_outward_normals_and_tight_vertices() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for _ in 0..50 {
        let p = random_polygon(&mut rng, 5.0, 2.0);
        let h = p.h_representation();
        let n = p.len();
        assert_eq!(h.len(), n);
        assert_eq!(h.b.len(), n);
        let c = p.centroid();
        for i in 0..n {
            let a = h.a[i];
            assert!((a[0].hypot(a[1]) - 1.0).abs() < 1e-12, "unit normal");
            // Outward: the centroid is strictly inside every row.
            assert!(a[0] * c[0] + a[1] * c[1] < h.b[i]);
        }
        for (k, v) in p.vertices().iter().enumerate() {
            for (i, (a, b)) in h.a.iter().zip(&h.b).enumerate() {
                let r = a[0] * v[0] + a[1] * v[1] - b;
                if i == k || i == (k + n - 1) % n {
                    assert!(r.abs() < 1e-12, "vertex {k} on edge {i}: {r}");
                } else {
                    assert!(r < 1e-12, "vertex {k} inside row {i}: {r}");
                }
            }
        }
    }
}

#[test]
fn h_representation_agrees_with_winding_number() {
    let mut rng = Rng(12345);
    let mut inside = 0;
    let mut outside = 0;
    for _ in 0..40 {
        let p = random_polygon(&mut rng, 3.0, 1.5);
        let h = p.h_representation();
        let (lo, hi) = p.bounding_box();
        for _ in 0..500 {
            let q = [
                rng.range(lo[0] - 0.5, hi[0] + 0.5),
                rng.range(lo[1] - 0.5, hi[1] + 0.5),
            ];
            let viol = h.max_violation(q);
            if viol.abs() < 1e-9 {
                continue; // on the boundary: either answer is right
            }
            let by_h = viol < 0.0;
            let by_winding = winding_number(p.vertices(), q) != 0;
            assert_eq!(by_h, by_winding, "point {q:?} polygon {:?}", p.vertices());
            assert_eq!(by_h, p.contains(q, 0.0));
            assert_eq!(by_h, point_distance(q, &p) == 0.0);
            if by_h {
                inside += 1;
            } else {
                outside += 1;
            }
        }
    }
    assert!(inside > 1000 && outside > 1000, "{inside} {outside}");
}

// ---------------------------------------------------------------- boxes

#[test]
fn box_h_representation_and_placement() {
    let b = BoxBody {
        width: 0.5,
        height: 0.12,
    };
    let (g_mat, g) = b.g_h_representation();
    assert_eq!(g_mat, [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]);
    assert_eq!(g, [0.25, 0.06, 0.25, 0.06]);
    assert!((b.half_diagonal() - 0.5 * (0.25f64 + 0.0144).sqrt()).abs() < 1e-15);

    let placed = b.placed([0.0, 0.0], 0.0);
    assert!((placed.area() - 0.06).abs() < 1e-12);

    // A quarter turn swaps width and height.
    let p = b.placed([1.0, 2.0], PI / 2.0);
    let (lo, hi) = p.bounding_box();
    assert!((lo[0] - 0.94).abs() < 1e-12 && (hi[0] - 1.06).abs() < 1e-12);
    assert!((lo[1] - 1.75).abs() < 1e-12 && (hi[1] - 2.25).abs() < 1e-12);

    // Random points: R B + t (the placed polygon) is {y : G R'(y - t) <= g}.
    let mut rng = Rng(77);
    for _ in 0..20 {
        let (t, angle) = (
            [rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)],
            rng.range(-PI, PI),
        );
        let p = b.placed(t, angle);
        assert!(signed_area(p.vertices()) > 0.0);
        let (s, c) = angle.sin_cos();
        for _ in 0..200 {
            let q = [t[0] + rng.range(-0.4, 0.4), t[1] + rng.range(-0.4, 0.4)];
            let d = [q[0] - t[0], q[1] - t[1]];
            let body = [c * d[0] + s * d[1], -s * d[0] + c * d[1]]; // R' (q - t)
            let viol = (0..4)
                .map(|i| g_mat[i][0] * body[0] + g_mat[i][1] * body[1] - g[i])
                .fold(f64::NEG_INFINITY, f64::max);
            if viol.abs() < 1e-9 {
                continue;
            }
            assert_eq!(viol < 0.0, p.contains(q, 0.0));
        }
    }
}

// ---------------------------------------------------------------- hand-computed distances

#[test]
fn axis_aligned_squares_at_known_gaps() {
    let a = square(0.0, 0.0, 1.0);
    for gap in [0.05, 0.3, 2.0] {
        let right = square(1.0 + gap, 0.0, 1.0);
        assert!((distance(&a, &right) - gap).abs() < 1e-12);
        let above = square(0.25, 1.0 + gap, 1.0);
        assert!((distance(&a, &above) - gap).abs() < 1e-12);
        // Diagonal neighbour: corner to corner.
        let diag = square(1.0 + gap, 1.0 + gap, 1.0);
        assert!((distance(&a, &diag) - gap * SQRT_2).abs() < 1e-12);
        assert!((signed_distance(&a, &right) - gap).abs() < 1e-12);
    }
}

#[test]
fn rotated_square_corner_approaching_an_edge() {
    let floor = poly(&[[-2.0, -1.0], [2.0, -1.0], [2.0, 0.0], [-2.0, 0.0]]);
    let b = BoxBody {
        width: 0.4,
        height: 0.4,
    };
    for c in [1.0, 0.5, 0.3, 0.29] {
        let diamond = b.placed([0.3, c], FRAC_PI_4);
        let want = c - b.half_diagonal();
        assert!((distance(&floor, &diamond) - want).abs() < 1e-12, "c = {c}");
        assert!((signed_distance(&diamond, &floor) - want).abs() < 1e-12);
    }
    // The corner dips 0.05 into the floor: depth along the floor's normal.
    let diamond = b.placed([0.3, b.half_diagonal() - 0.05], FRAC_PI_4);
    assert_eq!(distance(&floor, &diamond), 0.0);
    assert!((signed_distance(&floor, &diamond) + 0.05).abs() < 1e-12);
}

#[test]
fn triangle_and_box() {
    let tri = poly(&[[0.0, 0.0], [2.0, 0.0], [1.0, 1.0]]);
    // Box above the apex.
    let above = ConvexPolygon::rectangle([0.5, 1.5], [1.3, 1.8]).unwrap();
    assert!((distance(&tri, &above) - 0.3).abs() < 1e-12);
    // Box beyond the slanted edge y + z = 2: its corner (2, 1) is 1/sqrt 2 away.
    let beside = ConvexPolygon::rectangle([2.0, 3.0], [1.0, 2.0]).unwrap();
    assert!((distance(&tri, &beside) - 1.0 / SQRT_2).abs() < 1e-12);
    assert!((distance(&beside, &tri) - 1.0 / SQRT_2).abs() < 1e-12);
}

#[test]
fn touching_is_zero() {
    let a = square(0.0, 0.0, 1.0);
    let side = square(1.0, 0.3, 1.0);
    let corner = square(1.0, 1.0, 1.0);
    for b in [&side, &corner] {
        assert_eq!(distance(&a, b), 0.0);
        assert_eq!(signed_distance(&a, b), 0.0);
    }
    let tri = poly(&[[0.5, 1.0], [1.0, 2.0], [0.0, 2.0]]); // apex on the top edge
    assert_eq!(distance(&a, &tri), 0.0);
}

#[test]
fn overlapping_signed_distance_is_minus_the_depth() {
    let a = square(0.0, 0.0, 1.0);
    let b = ConvexPolygon::rectangle([0.8, 1.8], [0.1, 1.1]).unwrap();
    assert_eq!(distance(&a, &b), 0.0);
    assert!((signed_distance(&a, &b) + 0.2).abs() < 1e-12);
    // A triangle apex poking 0.1 into the top edge (given clockwise).
    let tri = poly(&[[0.2, 1.5], [0.8, 1.5], [0.5, 0.9]]);
    assert!((signed_distance(&a, &tri) + 0.1).abs() < 1e-12);
    assert!((signed_distance(&tri, &a) + 0.1).abs() < 1e-12);
    // One inside the other: the depth is the shortest way out.
    let inner = ConvexPolygon::rectangle([0.3, 0.5], [0.1, 0.2]).unwrap();
    assert!((signed_distance(&a, &inner) + 0.2).abs() < 1e-12);
}

#[test]
fn segment_distances() {
    let a = square(0.0, 0.0, 1.0);
    // Parallel above the top edge.
    assert!((segment_distance([-1.0, 1.5], [2.0, 1.5], &a) - 0.5).abs() < 1e-12);
    // Crossing: 0.
    assert_eq!(segment_distance([-1.0, 0.5], [2.0, 0.5], &a), 0.0);
    // Inside entirely: 0.
    assert_eq!(segment_distance([0.2, 0.2], [0.3, 0.4], &a), 0.0);
    // Endpoint closest to a vertex.
    assert!((segment_distance([2.0, 2.0], [3.0, 3.0], &a) - SQRT_2).abs() < 1e-12);
    // Polygon vertex closest to the segment interior: segment y + z = 3, corner (1, 1).
    assert!((segment_distance([3.0, 0.0], [0.0, 3.0], &a) - 1.0 / SQRT_2).abs() < 1e-12);
    // Degenerate segment = point.
    assert!((segment_distance([1.5, 0.5], [1.5, 0.5], &a) - 0.5).abs() < 1e-12);
    assert!((point_distance([1.5, 0.5], &a) - 0.5).abs() < 1e-12);
    // Touching a corner.
    assert!(segment_distance([1.0, 1.0], [2.0, 3.0], &a).abs() < 1e-15);
}

// ---------------------------------------------------------------- properties

#[test]
fn symmetric_and_translation_invariant() {
    let mut rng = Rng(2024);
    for _ in 0..200 {
        let a = random_polygon(&mut rng, 0.0, 1.0);
        let b = random_polygon(&mut rng, 3.0, 1.0);
        let d = distance(&a, &b);
        let s = signed_distance(&a, &b);
        assert!((d - distance(&b, &a)).abs() < 1e-12);
        assert!((s - signed_distance(&b, &a)).abs() < 1e-12);
        assert!((d - s.max(0.0)).abs() < 1e-12);
        let t = [rng.range(-100.0, 100.0), rng.range(-100.0, 100.0)];
        let (at, bt) = (a.translated(t), b.translated(t));
        assert!((distance(&at, &bt) - d).abs() < 1e-9);
        assert!((signed_distance(&at, &bt) - s).abs() < 1e-9);
        // A rigid motion of both leaves the distance unchanged as well.
        let angle = rng.range(-PI, PI);
        let (ar, br) = (a.transformed(angle, t), b.transformed(angle, t));
        assert!((distance(&ar, &br) - d).abs() < 1e-9);
    }
}

#[test]
fn distance_against_dense_boundary_sampling() {
    let mut rng = Rng(31337);
    let per_edge = 200;
    let (mut apart, mut overlapping) = (0, 0);
    for _ in 0..80 {
        let a = random_polygon(&mut rng, 0.0, 1.0);
        let b = random_polygon(&mut rng, 1.8, 1.0);
        let d = distance(&a, &b);
        let sa = boundary_samples(&a, per_edge);
        let sb = boundary_samples(&b, per_edge);
        let sampled = sa
            .iter()
            .flat_map(|p| sb.iter().map(move |q| (p[0] - q[0]).hypot(p[1] - q[1])))
            .fold(f64::INFINITY, f64::min);
        let resolution = (max_edge(&a) + max_edge(&b)) / per_edge as f64;
        if d > 0.0 {
            apart += 1;
            assert!(sampled >= d - 1e-9, "sampled {sampled} < computed {d}");
            assert!(sampled <= d + resolution, "sampled {sampled} vs {d}");
        } else {
            overlapping += 1;
            // Independent evidence of contact: the boundaries come together, or one polygon
            // holds a vertex of the other.
            let nested = a
                .vertices()
                .iter()
                .any(|&v| winding_number(b.vertices(), v) != 0)
                || b.vertices()
                    .iter()
                    .any(|&v| winding_number(a.vertices(), v) != 0);
            assert!(
                nested || sampled <= resolution,
                "d = 0 but sampled {sampled}"
            );
        }
    }
    assert!(apart > 10 && overlapping > 10, "{apart} {overlapping}");
}

#[test]
fn penetration_depth_against_dense_directions() {
    // For overlapping convex sets the depth is the minimum over all directions of the
    // overlap of their projections; sampling directions densely bounds it from above.
    let mut rng = Rng(4242);
    let mut checked = 0;
    for _ in 0..200 {
        let a = random_polygon(&mut rng, 0.0, 1.0);
        let b = random_polygon(&mut rng, 1.0, 1.0);
        let s = signed_distance(&a, &b);
        if s >= 0.0 {
            continue;
        }
        checked += 1;
        let directions = 20_000;
        let mut best = f64::INFINITY;
        for k in 0..directions {
            let t = 2.0 * PI * k as f64 / directions as f64;
            let n = [t.cos(), t.sin()];
            let proj = |p: &ConvexPolygon| {
                p.vertices()
                    .iter()
                    .map(|v| n[0] * v[0] + n[1] * v[1])
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                        (l.min(x), h.max(x))
                    })
            };
            let ((al, ah), (bl, bh)) = (proj(&a), proj(&b));
            best = best.min((ah - bl).min(bh - al));
        }
        let diam = max_edge(&a) + max_edge(&b) + 4.0;
        assert!(best >= -s - 1e-9, "sampled depth {best} < {}", -s);
        assert!(
            best <= -s + diam * 2.0 * PI / directions as f64,
            "{best} vs {}",
            -s
        );
    }
    assert!(checked > 20, "{checked}");
}

#[test]
fn segment_distance_against_sampling() {
    let mut rng = Rng(99);
    for _ in 0..100 {
        let p = random_polygon(&mut rng, 0.0, 1.0);
        let p0 = [rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)];
        let p1 = [rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)];
        let d = segment_distance(p0, p1, &p);
        let samples = 4000;
        let along: Vec<Point> = (0..=samples)
            .map(|k| {
                let t = k as f64 / samples as f64;
                [p0[0] + t * (p1[0] - p0[0]), p0[1] + t * (p1[1] - p0[1])]
            })
            .collect();
        let sampled = along
            .iter()
            .map(|&q| point_distance(q, &p))
            .fold(f64::INFINITY, f64::min);
        let step = (p1[0] - p0[0]).hypot(p1[1] - p0[1]) / samples as f64;
        assert!(sampled >= d - 1e-9, "{sampled} < {d}");
        assert!(sampled <= d + step, "{sampled} vs {d}");
    }
}
