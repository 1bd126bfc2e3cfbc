//! The viewer's flights against the physics' and the planner's own numbers: flights made
//! here from a reference (the window plan's excerpt in `fuzz/fixtures`, a plain quadrotor's
//! straight line), perturbed by seeded offsets, with slack stretches where the quadrotor is
//! pulled in along the link, and bodies pushed into obstacles.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::SVector;
use quadload_physics::bodies::BodyKind;
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::vehicle::world_vertices;
use quadload_physics::{taut, Params, Vehicle};
use quadload_planner::geometry::BoxBody;
use quadload_planner::scenario::{AnyScenario, Scenario};
use quadload_planner::world::World;
use quadload_reference::corridor::Corridor;
use quadload_reference::Reference;
use quadload_viewer::assemble::{assemble, FlightInputs, PanelRequest};
use quadload_viewer::flight::{EventKind, Flight};
use quadload_viewer::table::FlownTable;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A small deterministic generator (SplitMix64), so each seed is one reproducible flight.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        (z ^ (z >> 31)) as f64 / u64::MAX as f64
    }
    fn symmetric(&mut self, a: f64) -> f64 {
        a * (2.0 * self.next() - 1.0)
    }
}

/// One recorded row of the load vehicle: its state and, while slack, the distance from the
/// load to the quadrotor.
struct Row {
    t: f64,
    x: SVector<f64, 8>,
    chord: Option<f64>,
}

/// The master's CSV of the rows: plant state, quadrotor centre, tension, slack, commands.
fn load_table(p: &Params, rows: &[Row]) -> FlownTable {
    let mut s = String::from("time");
    for name in taut::STATE_NAMES {
        write!(s, ",plant.{name}").unwrap();
    }
    s.push_str(",plant.y_Q,plant.z_Q,plant.T,plant.cable_slack,controller.F1,controller.F2,controller.extra\n");
    for (k, row) in rows.iter().enumerate() {
        write!(s, "{}", row.t).unwrap();
        for v in row.x.iter() {
            write!(s, ",{v}").unwrap();
        }
        let r = row.chord.unwrap_or(p.l);
        let q = taut::quad_position(&Params { l: r, ..*p }, &row.x);
        let slack = u8::from(row.chord.is_some());
        writeln!(
            s,
            ",{},{},{},{slack},{},{},{}",
            q[0],
            q[1],
            0.5 + 0.01 * k as f64,
            2.0 + 0.001 * k as f64,
            3.0,
            k as f64 * 0.5
        )
        .unwrap();
    }
    FlownTable::parse(&s, "synthetic.csv").unwrap()
}

fn window() -> Scenario {
    Scenario::load(repo().join("scenarios/window.toml")).unwrap()
}

fn fixture_reference() -> Reference {
    Reference::load(&repo().join("fuzz/fixtures/reference.csv")).unwrap()
}

fn fixture_corridor() -> Corridor {
    Corridor::load(&repo().join("fuzz/fixtures/corridor.csv")).unwrap()
}

/// Rows every 10 ms along the reference, perturbed by `seed` (0: exactly the reference),
/// slack on `slack` (frame range) with the quadrotor pulled in by up to 30 cm.
fn flight_rows(
    scenario: &Scenario,
    reference: &Reference,
    seed: u64,
    slack: std::ops::Range<usize>,
) -> Vec<Row> {
    let mut rng = Rng(seed);
    let (t0, t1) = (reference.start_time(), reference.end_time());
    let n = ((t1 - t0) / 0.01) as usize + 1;
    (0..n)
        .map(|k| {
            let t = t0 + 0.01 * k as f64;
            let mut x = reference.at(&scenario.params, t).0;
            if seed != 0 {
                x[0] += rng.symmetric(0.05);
                x[1] += rng.symmetric(0.05);
                x[2] += rng.symmetric(0.2);
                x[3] += rng.symmetric(0.3);
            }
            let chord = slack
                .contains(&k)
                .then(|| scenario.params.l - 0.3 * rng.next());
            Row { t, x, chord }
        })
        .collect()
}

fn assembled(scenario: &Scenario, reference: &Reference, table: &FlownTable) -> Flight {
    let corridor = fixture_corridor();
    assemble(FlightInputs {
        id: "synthetic".into(),
        title: "synthetic".into(),
        scenario,
        reference,
        corridor: Some((&corridor, "corridor.csv")),
        table,
        thrust_limits: (0.0, 5.7),
        extra_panels: &[PanelRequest {
            title: "extra".into(),
            columns: vec!["controller.extra".into()],
        }],
        notes: Vec::new(),
    })
    .unwrap()
}

fn panel<'a>(f: &'a Flight, id: &str) -> &'a quadload_viewer::flight::Panel {
    f.panels.iter().find(|p| p.id == id).unwrap()
}

#[test]
fn a_flight_that_flies_the_reference_exactly_has_its_ghost_under_it_and_no_error() {
    let scenario = window();
    let reference = fixture_reference();
    let rows = flight_rows(&scenario, &reference, 0, 0..0);
    let f = assembled(&scenario, &reference, &load_table(&scenario.params, &rows));
    assert_eq!(f.frames(), rows.len());
    for body in &f.bodies {
        let ghost = body.reference.as_ref().unwrap();
        for (k, quad) in body.flown.iter().enumerate() {
            for (a, b) in quad.iter().zip(&ghost[k]) {
                assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
            }
        }
    }
    let errors = &panel(&f, "tracking").series[0].values;
    assert!(errors.iter().all(|e| *e < 1e-12), "{errors:?}");
    assert!(f
        .events
        .iter()
        .all(|e| e.kind == EventKind::ClosestApproach));
    assert_eq!(
        f.cable
            .as_ref()
            .unwrap()
            .slack
            .iter()
            .filter(|s| **s)
            .count(),
        0
    );
}

#[test]
fn vertices_and_clearances_are_the_physics_and_the_planner_s_own_on_every_seed() {
    let scenario = window();
    let reference = fixture_reference();
    for seed in [1, 7, 28, 1_000_003] {
        let rows = flight_rows(&scenario, &reference, seed, 5..12);
        let f = assembled(&scenario, &reference, &load_table(&scenario.params, &rows));
        let clearance = &panel(&f, "clearance").series;
        for (k, row) in rows.iter().enumerate() {
            let (params, bodies): (Params, Vec<(BodyKind, BoxBody)>) = match row.chord {
                None => (scenario.params, scenario.bodies.clone()),
                Some(r) => (
                    Params {
                        l: r,
                        ..scenario.params
                    },
                    scenario
                        .bodies
                        .iter()
                        .map(|&(kind, b)| match kind {
                            BodyKind::Link => (kind, BoxBody { height: r, ..b }),
                            _ => (kind, b),
                        })
                        .collect(),
                ),
            };
            let world = World {
                params: &params,
                bodies: &bodies,
                obstacles: &scenario.obstacles,
            };
            let expected = world.body_clearances(&row.x);
            for (b, (kind, body)) in bodies.iter().enumerate() {
                // Exact while taut; while slack the viewer's chord is the recorded distance,
                // the generator's to rounding.
                let tol = if row.chord.is_some() { 1e-12 } else { 0.0 };
                let v = world_vertices(*kind, &body.half_extents(), &params, &row.x);
                for (a, b) in f.bodies[b].flown[k].iter().zip(&v) {
                    assert!(
                        (a[0] - b[0]).abs() <= tol && (a[1] - b[1]).abs() <= tol,
                        "seed {seed} frame {k} {kind:?}: {a:?} vs {b:?}"
                    );
                }
                let d = expected[b].unwrap().distance;
                assert!(
                    (clearance[b].values[k] - d).abs() <= tol,
                    "seed {seed} frame {k}: {} vs {d}",
                    clearance[b].values[k]
                );
            }
            // While slack, the quadrotor's box is centred on its recorded centre and the
            // link's box spans the load and the quadrotor.
            let centre = |quad: &[[f64; 2]; 4]| {
                [
                    quad.iter().map(|p| p[0]).sum::<f64>() / 4.0,
                    quad.iter().map(|p| p[1]).sum::<f64>() / 4.0,
                ]
            };
            let q = taut::quad_position(&params, &row.x);
            let quad = centre(&f.bodies[0].flown[k]);
            assert!((quad[0] - q[0]).abs() < 1e-12 && (quad[1] - q[1]).abs() < 1e-12);
            let link = &f.bodies[2].flown[k];
            let length = {
                let mid = |a: [f64; 2], b: [f64; 2]| [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
                let (a, b) = (mid(link[0], link[1]), mid(link[2], link[3]));
                (a[0] - b[0]).hypot(a[1] - b[1])
            };
            assert!((length - params.l).abs() < 1e-9, "{length} vs {}", params.l);
            let cable = f.cable.as_ref().unwrap().flown[k];
            assert_eq!(cable[0], [row.x[0], row.x[1]]);
            assert!((cable[1][0] - q[0]).abs() < 1e-12 && (cable[1][1] - q[1]).abs() < 1e-12);
        }
        // One slack interval, from its first to its last frame.
        let slack: Vec<_> = f
            .events
            .iter()
            .filter(|e| e.kind == EventKind::Slack)
            .collect();
        assert_eq!(slack.len(), 1);
        assert_eq!((slack[0].start, slack[0].end), (rows[5].t, rows[11].t));
        // The closest approach is the least clearance over every body and frame.
        let least = clearance
            .iter()
            .flat_map(|s| s.values.iter().enumerate())
            .min_by(|a, b| a.1.total_cmp(b.1))
            .unwrap();
        let closest = f
            .events
            .iter()
            .find(|e| e.kind == EventKind::ClosestApproach)
            .unwrap();
        assert_eq!(closest.start, rows[least.0].t, "seed {seed}");
        // Clear: the two closest points, as far apart as the clearance; in contact: none.
        match closest.points {
            Some([a, b]) => assert!(((a[0] - b[0]).hypot(a[1] - b[1]) - least.1).abs() < 1e-9),
            None => assert!(
                *least.1 <= 0.0,
                "seed {seed}: no closest points at {}",
                least.1
            ),
        }
        // The extra panel is the column as recorded.
        let extra = &panel(&f, "extra-0").series[0];
        assert_eq!(extra.label, "controller.extra");
        assert!(extra
            .values
            .iter()
            .enumerate()
            .all(|(k, v)| *v == k as f64 * 0.5));
        f.check().unwrap();
    }
}

#[test]
fn a_body_pushed_into_an_obstacle_is_a_touch_interval_and_the_deepest_contact() {
    let scenario = window();
    let reference = fixture_reference();
    // The reference itself keeps every body clear: only the pushed frames touch.
    let mut rows = flight_rows(&scenario, &reference, 0, 0..0);
    // The wall below the window spans y in [2.9, 3.1]: put the load inside it for 4 frames.
    let wall = &scenario.obstacles[0].polygon;
    let inside = wall.vertices().iter().fold([0.0, 0.0], |c, v| {
        [
            c[0] + v[0] / wall.len() as f64,
            c[1] + v[1] / wall.len() as f64,
        ]
    });
    for row in &mut rows[10..14] {
        row.x[0] = inside[0];
        row.x[1] = inside[1];
    }
    let f = assembled(&scenario, &reference, &load_table(&scenario.params, &rows));
    let touches: Vec<_> = f
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Touch)
        .collect();
    assert_eq!(touches.len(), 1, "{:?}", f.events);
    assert_eq!((touches[0].start, touches[0].end), (rows[10].t, rows[13].t));
    let closest = f
        .events
        .iter()
        .find(|e| e.kind == EventKind::ClosestApproach)
        .unwrap();
    assert!(
        closest.label.starts_with("deepest contact: load"),
        "{}",
        closest.label
    );
    assert!((rows[10].t..=rows[13].t).contains(&closest.start));
}

#[test]
fn the_corridor_segments_lie_on_their_lines_near_the_reference_body() {
    let scenario = window();
    let reference = fixture_reference();
    let corridor = fixture_corridor();
    let rows = flight_rows(&scenario, &reference, 0, 0..0);
    let f = assembled(&scenario, &reference, &load_table(&scenario.params, &rows));
    let track = f.corridor.as_ref().unwrap();
    assert_eq!(track.knots.len(), corridor.knots.len());
    for (knot, drawn) in corridor.knots.iter().zip(&track.knots) {
        assert_eq!(knot.lines.len(), drawn.segments.len());
        let x = reference.at(&scenario.params, knot.time).0;
        for (line, seg) in knot.lines.iter().zip(&drawn.segments) {
            for end in seg.ends {
                assert!(line.margin(end).abs() < 1e-12, "an end off its line");
            }
            let (centre, _) = quadload_planner::vehicle::PlannedVehicle::body_pose(
                &scenario.params,
                line.body,
                &x,
            );
            let mid = [
                (seg.ends[0][0] + seg.ends[1][0]) / 2.0,
                (seg.ends[0][1] + seg.ends[1][1]) / 2.0,
            ];
            // The middle is the body centre's foot on the line.
            let foot_distance = (mid[0] - centre[0]).hypot(mid[1] - centre[1]);
            assert!((foot_distance - line.margin(centre).abs()).abs() < 1e-9);
        }
    }
}

#[test]
fn the_plain_quadrotor_has_one_body_no_cable_and_no_tension() {
    let scenario =
        match AnyScenario::load(repo().join("scenarios/quadrotor/window_box.toml")).unwrap() {
            AnyScenario::Quadrotor(s) => s,
            AnyScenario::Load(_) => panic!("a quadrotor scenario"),
        };
    let p = scenario.params;
    let knots: Vec<SVector<f64, 6>> = (0..=20)
        .map(|i| p.hover_state(6.0 * i as f64 / 20.0, -0.1))
        .collect();
    let inputs = vec![p.hover_input(); 20];
    let reference = Reference::<6, 2>::from_uniform_knots(0.1, &knots, &inputs);
    let mut rng = Rng(11);
    let mut s = String::from(
        "time,plant.y,plant.z,plant.phi,plant.dy,plant.dz,plant.dphi,controller.F1,controller.F2\n",
    );
    let mut flown = Vec::new();
    for k in 0..250 {
        let t = 0.01 * k as f64;
        let mut x = reference.at(&p, t).0;
        x[0] += rng.symmetric(0.02);
        x[2] += rng.symmetric(0.3);
        writeln!(
            s,
            "{t},{},{},{},{},{},{},2.4,2.5",
            x[0], x[1], x[2], x[3], x[4], x[5]
        )
        .unwrap();
        flown.push(x);
    }
    let table = FlownTable::parse(&s, "quadrotor.csv").unwrap();
    let f = assemble(FlightInputs {
        id: "q".into(),
        title: "q".into(),
        scenario: &scenario,
        reference: &reference,
        corridor: None,
        table: &table,
        thrust_limits: (scenario.bounds.f_min, scenario.bounds.f_max),
        extra_panels: &[],
        notes: Vec::new(),
    })
    .unwrap();
    assert_eq!(f.vehicle, <QuadrotorParams as Vehicle<6, 2>>::NAME);
    assert!(f.cable.is_none() && f.corridor.is_none());
    let ids: Vec<_> = f.panels.iter().map(|p| p.id.as_str()).collect();
    assert_eq!(ids, ["tracking", "clearance", "thrusts"]);
    assert_eq!(f.bodies.len(), 1);
    let g = scenario.bodies[0].1.half_extents();
    for (k, x) in flown.iter().enumerate() {
        assert_eq!(
            f.bodies[0].flown[k],
            world_vertices(BodyKind::Quadrotor, &g, &p, x)
        );
        let r = reference.at(&p, 0.01 * k as f64).0;
        let e = (x[0] - r[0]).hypot(x[1] - r[1]);
        assert!((f.panels[0].series[0].values[k] - e).abs() < 1e-15);
    }
}

#[test]
fn a_table_without_a_state_of_the_vehicle_is_refused_naming_the_column() {
    let scenario = window();
    let reference = fixture_reference();
    let table = FlownTable::parse("time,plant.y_L,plant.z_L\n0,0,0\n", "short.csv").unwrap();
    let e = assemble(FlightInputs {
        id: "x".into(),
        title: "x".into(),
        scenario: &scenario,
        reference: &reference,
        corridor: None,
        table: &table,
        thrust_limits: (0.0, 1.0),
        extra_panels: &[],
        notes: Vec::new(),
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("short.csv") && e.contains("plant.phi_L"), "{e}");
}
