//! Reading and writing corridor files: the round trip is exact, bad input is a typed error
//! naming the file, the line and the field, and the lines around a time are those of the
//! bracketing knots.

use quadload_physics::bodies::BodyKind;
use quadload_physics::{Params, State};
use quadload_reference::corridor::{Corridor, CorridorError, Knot, Line};

fn sample() -> Corridor {
    let (s, c) = 0.3_f64.sin_cos();
    let line = |body, obstacle, normal: [f64; 2], offset, distance| Line {
        body,
        obstacle,
        normal,
        offset,
        distance,
    };
    Corridor {
        half_extents: [
            Some([0.25, 0.06, 0.25, 0.06]),
            Some([0.1, 0.1, 0.1, 0.1]),
            Some([0.01, 0.5, 0.01, 0.5]),
        ],
        knots: vec![
            Knot {
                time: 0.0,
                lines: vec![
                    line(BodyKind::Quadrotor, 1, [c, s], 1.0 / 3.0, 0.2),
                    line(BodyKind::Link, 0, [-s, c], -2.0f64.sqrt(), 0.1 + 1e-17),
                ],
            },
            Knot {
                time: 0.1,
                lines: Vec::new(),
            },
            Knot {
                time: 0.2,
                lines: vec![line(BodyKind::Quadrotor, 1, [1.0, 0.0], 0.7, 0.15)],
            },
        ],
    }
}

fn parse(text: &str) -> Result<Corridor, CorridorError> {
    Corridor::parse(text, "c.csv")
}

/// The sample's text with line `line` (1-based) replaced.
fn with_line(line: usize, text: &str) -> String {
    let csv = sample().to_csv();
    let mut lines: Vec<&str> = csv.lines().collect();
    lines[line - 1] = text;
    lines.join("\n")
}

#[test]
fn round_trip_is_exact() {
    let corridor = sample();
    let text = corridor.to_csv();
    assert_eq!(parse(&text).unwrap(), corridor);
    assert_eq!(parse(&text).unwrap().to_csv(), text);
    assert!(text.starts_with("body,g_y_pos,g_z_pos,g_y_neg,g_z_neg\nquadrotor,"));
    assert_eq!(corridor.line_count(), 3);
    // Through a file as well.
    let dir = std::env::temp_dir().join(format!("quadload-corridor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("corridor.csv");
    std::fs::write(&path, &text).unwrap();
    assert_eq!(Corridor::load(&path).unwrap(), corridor);
    std::fs::remove_dir_all(&dir).unwrap();
    let missing = Corridor::load(&dir.join("nope.csv")).unwrap_err();
    assert!(matches!(missing, CorridorError::Io { .. }), "{missing}");
}

#[test]
fn columns_are_found_by_name() {
    let text = "body,g_z_pos,g_y_pos,g_y_neg,g_z_neg,note\n\
                link,0.5,0.01,0.01,0.5,x\nload,0.1,0.1,0.1,0.1,y\nquadrotor,0.06,0.25,0.25,0.06,z\n\
                \n\
                time,knot\n0,0\n0.1,1\n\
                knot,time,body,obstacle,offset,distance,n_z,n_y\n\
                1,0.1,load,2,0.5,0.3,0,-1\n";
    let corridor = parse(text).unwrap();
    assert_eq!(
        corridor.half_extents(BodyKind::Link),
        Some([0.01, 0.5, 0.01, 0.5])
    );
    assert_eq!(
        corridor.half_extents(BodyKind::Quadrotor),
        Some([0.25, 0.06, 0.25, 0.06])
    );
    let lines: Vec<_> = corridor.at_knot(1, BodyKind::Load).collect();
    assert_eq!(lines.len(), 1);
    assert_eq!(lines[0].normal, [-1.0, 0.0]);
    assert_eq!(lines[0].obstacle, 2);
    assert_eq!(lines[0].offset, 0.5);
    assert_eq!(lines[0].distance, 0.3);
}

#[test]
fn lines_at_a_time_are_those_of_the_bracketing_knots() {
    let corridor = sample();
    let count = |t, body| corridor.lines_at(t, body).count();
    assert_eq!(corridor.bracketing_knots(-1.0), (0, 0));
    assert_eq!(corridor.bracketing_knots(0.0), (0, 1));
    assert_eq!(corridor.bracketing_knots(0.15), (1, 2));
    assert_eq!(corridor.bracketing_knots(0.2), (2, 2));
    assert_eq!(corridor.bracketing_knots(9.0), (2, 2));
    // Knots at 0, 0.1 and 0.2 s (see `sample`).
    for (t, nearest) in [
        (-1.0, 0),
        (0.04, 0),
        (0.05, 0),
        (0.06, 1),
        (0.14, 1),
        (0.16, 2),
        (9.0, 2),
    ] {
        assert_eq!(corridor.nearest_knot(t), nearest, "t = {t}");
    }
    assert_eq!(count(0.05, BodyKind::Quadrotor), 1);
    assert_eq!(count(0.05, BodyKind::Link), 1);
    assert_eq!(count(0.15, BodyKind::Quadrotor), 1);
    assert_eq!(count(0.15, BodyKind::Link), 0);
    assert_eq!(count(0.2, BodyKind::Quadrotor), 1);
    assert_eq!(count(0.15, BodyKind::Load), 0);
    assert_eq!(corridor.at_knot(0, BodyKind::Quadrotor).count(), 1);
    assert_eq!(corridor.at_knot(7, BodyKind::Quadrotor).count(), 0);
    // A line's margin: its offset minus the projection.
    let line = corridor.at_knot(2, BodyKind::Quadrotor).next().unwrap();
    assert_eq!(line.margin([0.5, 3.0]), 0.7 - 0.5);
}

#[test]
fn vertices_come_from_the_physics_bodies() {
    let corridor = sample();
    let params = Params::default();
    let x = State::from_column_slice(&[0.3, -1.0, 0.2, -0.1, 0.0, 0.0, 0.0, 0.0]);
    for body in BodyKind::ALL {
        assert_eq!(
            corridor.vertices(body, &params, &x),
            Some(quadload_physics::vehicle::world_vertices(
                body,
                &corridor.half_extents(body).unwrap(),
                &params,
                &x
            ))
        );
    }
}

#[test]
fn missing_column_names_the_section_and_column() {
    let text = sample().to_csv().replace(
        "time,knot,body,obstacle,n_y,n_z,offset,distance",
        "time,knot,body,obstacle,n_y,offset,distance",
    );
    let e = parse(&text).unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::MissingColumn {
                line: 9,
                section: "lines",
                column: "n_z",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().starts_with("c.csv: line 9: "), "{e}");
    let e = parse(&with_line(1, "body,g_y_pos,g_z_pos,g_y_neg")).unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::MissingColumn {
                line: 1,
                column: "g_z_neg",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn non_finite_numbers_are_refused() {
    for bad in ["inf", "NaN", "x", ""] {
        let e = parse(&with_line(10, &format!("0,0,quadrotor,1,1,0,{bad},0.2"))).unwrap_err();
        assert!(
            matches!(
                &e,
                CorridorError::BadField {
                    line: 10,
                    column: 7,
                    name: "offset",
                    ..
                }
            ),
            "{bad}: {e}"
        );
        assert!(
            e.to_string().contains("c.csv: line 10, column 7 (offset)"),
            "{e}"
        );
    }
    let e = parse(&with_line(2, "quadrotor,0.25,-0.06,0.25,0.06")).unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::BadField {
                line: 2,
                name: "g_z_pos",
                ..
            }
        ),
        "{e}"
    );
    let e = parse(&with_line(10, "0,0,quadrotor,1,1,0,0.3,0")).unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::BadField {
                line: 10,
                name: "distance",
                ..
            }
        ),
        "{e}"
    );
    let e = parse(&with_line(10, "0,0,quadrotor,-1,1,0,0.3,0.2")).unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::BadField {
                line: 10,
                name: "obstacle",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn non_unit_normals_are_refused() {
    let e = parse(&with_line(10, "0,0,quadrotor,1,0.6,0.81,0.3,0.2")).unwrap_err();
    assert!(matches!(e, CorridorError::NotUnit { line: 10, .. }), "{e}");
    assert!(e.to_string().contains("expected a unit vector"), "{e}");
    assert!(parse(&with_line(10, "0,0,quadrotor,1,0.6,0.8,0.3,0.2")).is_ok());
}

#[test]
fn unknown_bodies_are_refused() {
    let e = parse(&with_line(10, "0,0,rotor,1,1,0,0.3,0.2")).unwrap_err();
    assert!(
        matches!(&e, CorridorError::UnknownBody { line: 10, column: 3, text, .. } if text == "rotor"),
        "{e}"
    );
    let e = parse(&with_line(3, "rotor,0.1,0.1,0.1,0.1")).unwrap_err();
    assert!(
        matches!(e, CorridorError::UnknownBody { line: 3, .. }),
        "{e}"
    );
    let e = parse(&with_line(3, "quadrotor,0.1,0.1,0.1,0.1")).unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::DuplicateBody {
                line: 3,
                body: "quadrotor",
                ..
            }
        ),
        "{e}"
    );
    let csv = sample().to_csv();
    let text: Vec<&str> = csv.lines().filter(|l| !l.starts_with("link,")).collect();
    let e = parse(&text.join("\n")).unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::UnlistedBody {
                body: "link",
                line: 10,
                ..
            }
        ),
        "{e}"
    );
    let none: Vec<&str> = csv
        .lines()
        .filter(|l| {
            !["quadrotor,", "load,", "link,"]
                .iter()
                .any(|b| l.starts_with(b))
        })
        .collect();
    let e = parse(&none.join("\n")).unwrap_err();
    assert!(matches!(e, CorridorError::NoBodies { .. }), "{e}");
}

#[test]
fn a_vehicle_with_one_body_lists_only_it() {
    // The plain quadrotor's corridor: one body, as a point.
    let mut corridor = sample();
    corridor.half_extents = [Some([0.0; 4]), None, None];
    for knot in &mut corridor.knots {
        knot.lines.retain(|line| line.body == BodyKind::Quadrotor);
    }
    let text = corridor.to_csv();
    assert!(!text.contains("load,") && !text.contains("link,"), "{text}");
    let back = parse(&text).unwrap();
    assert_eq!(back, corridor);
    assert_eq!(back.bodies().collect::<Vec<_>>(), [BodyKind::Quadrotor]);
    let vehicle = quadload_physics::quadrotor::QuadrotorParams::default();
    let x = nalgebra::SVector::<f64, 6>::from_column_slice(&[0.4, -1.0, 0.3, 0.0, 0.0, 0.0]);
    assert_eq!(
        back.vertices(BodyKind::Quadrotor, &vehicle, &x),
        Some([[0.4, -1.0]; 4]),
        "a point body's vertices are its centre"
    );
    assert_eq!(back.vertices(BodyKind::Load, &vehicle, &x), None);
}

#[test]
fn times_must_increase() {
    // Knots section: lines 6..8 are knots 0, 1, 2.
    let e = parse(&with_line(7, "1,0")).unwrap_err();
    assert!(
        matches!(e, CorridorError::TimeNotIncreasing { line: 7, .. }),
        "{e}"
    );
    let e = parse(&with_line(7, "2,0.1")).unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::KnotOutOfOrder {
                line: 7,
                found: 2,
                expected: 1,
                ..
            }
        ),
        "{e}"
    );
    // Lines section: a row of knot 0 after one of knot 2.
    let mut text = sample().to_csv();
    text.push_str("0,0,load,0,1,0,0.3,0.2\n");
    let e = parse(&text).unwrap_err();
    assert!(
        matches!(e, CorridorError::TimeNotIncreasing { line: 13, .. }),
        "{e}"
    );
    // A line's time must be its knot's.
    let e = parse(&with_line(12, "0.1,2,quadrotor,1,1,0,0.7,0.15")).unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::TimeMismatch {
                line: 12,
                knot: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = parse(&with_line(12, "0.2,3,quadrotor,1,1,0,0.7,0.15")).unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::UnknownKnot {
                line: 12,
                knot: 3,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn structure_errors() {
    let e = parse("").unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::MissingSection {
                section: "bodies",
                ..
            }
        ),
        "{e}"
    );
    let csv = sample().to_csv();
    let bodies_only: Vec<&str> = csv.lines().take(4).collect();
    let e = parse(&bodies_only.join("\n")).unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::MissingSection {
                section: "knots",
                ..
            }
        ),
        "{e}"
    );
    let e = parse(&with_line(1, "quadrotor,1,1,1,1")).unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::ExpectedHeader {
                line: 1,
                section: "bodies",
                ..
            }
        ),
        "{e}"
    );
    let e = parse(&with_line(3, "load,0.1,0.1")).unwrap_err();
    assert!(
        matches!(
            e,
            CorridorError::ShortRow {
                line: 3,
                found: 3,
                expected: 5,
                ..
            }
        ),
        "{e}"
    );
    let no_knots: Vec<&str> = csv
        .lines()
        .enumerate()
        .filter(|(i, _)| !(5..8).contains(i))
        .map(|(_, l)| l)
        .collect();
    let e = parse(&no_knots.join("\n")).unwrap_err();
    assert!(matches!(e, CorridorError::NoKnots { .. }), "{e}");
}
