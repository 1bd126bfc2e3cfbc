//! Reading and writing reference tables, and the reference between and after knots.

use quadload_physics::rk4::step as rk4;
use quadload_physics::{taut, Input, Params, State};
use quadload_reference::{Reference, ReferenceError};

const HEADER: &str = "time,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q,F1,F2,T";

fn table(rows: &[&str]) -> String {
    let mut s = String::from(HEADER);
    for r in rows {
        s.push('\n');
        s.push_str(r);
    }
    s
}

#[test]
fn errors_name_the_file_line_and_column() {
    let ok = "0,0,0,0,0,0,0,0,0,2.8,2.8,0.78";
    let e =
        Reference::parse(&table(&[ok, "0.1,0,0,x,0,0,0,0,0,2.8,2.8,0.78"]), "r.csv").unwrap_err();
    assert_eq!(
        e,
        ReferenceError::BadNumber {
            file: "r.csv".into(),
            line: 3,
            column: 4,
            name: "phi_L".into(),
            text: "x".into()
        }
    );
    assert!(e.to_string().contains("r.csv: line 3, column 4 (phi_L)"));
    let e = Reference::parse(&table(&[ok, "0.1,0,0,0"]), "r.csv").unwrap_err();
    assert!(matches!(e, ReferenceError::ShortRow { line: 3, .. }), "{e}");
    let e = Reference::parse(&table(&[ok, ok]), "r.csv").unwrap_err();
    assert!(
        matches!(e, ReferenceError::TimeNotIncreasing { line: 3, .. }),
        "{e}"
    );
    let e =
        Reference::parse(&table(&[ok, "0.1,0,0,0,0,0,0,0,0,2.8,inf,0.78"]), "r.csv").unwrap_err();
    assert!(
        matches!(e, ReferenceError::BadNumber { column: 11, .. }),
        "{e}"
    );
    let e = Reference::parse("", "r.csv").unwrap_err();
    assert!(matches!(e, ReferenceError::Empty { .. }));
    let e = Reference::parse("time,y_L\n0,0\n1,1", "r.csv").unwrap_err();
    assert!(
        matches!(e, ReferenceError::MissingColumn { ref column, .. } if column == "z_L"),
        "{e}"
    );
    let e = Reference::parse(&table(&[ok]), "r.csv").unwrap_err();
    assert!(matches!(e, ReferenceError::TooShort { rows: 1, .. }));
    let e = Reference::load(std::path::Path::new("/nonexistent/ref.csv")).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/ref.csv"));
}

#[test]
fn the_reference_holds_inputs_and_follows_the_planner_step_between_knots() {
    let p = Params::default();
    let x0 = State::from([0.0, 0.0, 0.1, 0.05, 0.2, 0.0, 0.0, 0.0]);
    let u0 = Input::new(2.9, 3.0);
    let h = 0.1;
    let substeps = quadload_reference::RK4_SUBSTEPS;
    let dt = h / substeps as f64;
    let x1 = quadload_physics::rk4::integrate(&p, &x0, &u0, h, substeps);
    let row = |t: f64, x: &State, u: &Input| {
        let cells: Vec<String> = std::iter::once(t)
            .chain(x.iter().copied())
            .chain([u[0], u[1], 0.0])
            .map(|v| format!("{v:.17e}"))
            .collect();
        cells.join(",")
    };
    let text = table(&[&row(0.0, &x0, &u0), &row(h, &x1, &u0)]);
    let r = Reference::parse(&text, "r.csv").unwrap();
    let (xa, ua) = r.at(&p, 0.0);
    assert_eq!((xa, ua), (x0, u0));
    // Inside the first substep: one partial RK4 step from the knot.
    let (xm, um) = r.at(&p, 0.4 * dt);
    assert_eq!(um, u0);
    assert!((xm - rk4(&p, &x0, &u0, 0.4 * dt)).amax() < 1e-15);
    // Inside the second substep: one full substep, then the rest.
    let tau = 1.5 * dt;
    let (xm, _) = r.at(&p, tau);
    let expected = rk4(&p, &rk4(&p, &x0, &u0, dt), &u0, tau - dt);
    assert!((xm - expected).amax() < 1e-15);
    // A single step over the same time is a different (coarser) state: the substeps matter.
    assert!((xm - rk4(&p, &x0, &u0, tau)).amax() > 1e-12);
    // At the next knot the planner's substeps land on the table's row.
    let (xe, _) = r.at(&p, h - 1e-12);
    assert!((xe - x1).amax() < 1e-9);
    // After the end: the final state with hover input.
    let (xf, uf) = r.at(&p, 5.0);
    assert_eq!(xf, x1);
    assert_eq!(uf, taut::hover_input(&p));
}

#[test]
fn a_written_table_reads_back_as_the_same_reference_to_the_last_bit() {
    let p = Params::default();
    let h = 0.0613;
    let mut states = vec![State::from([0.0, 0.0, 0.1, 0.05, 0.2, 0.0, 0.0, 0.0])];
    let inputs: Vec<Input> = (0..7)
        .map(|k| Input::new(2.8 + 0.01 * k as f64, 2.9 - 0.013 * k as f64))
        .collect();
    for u in &inputs {
        let next = quadload_physics::rk4::integrate(
            &p,
            states.last().unwrap(),
            u,
            h,
            quadload_reference::RK4_SUBSTEPS,
        );
        states.push(next);
    }
    let reference = Reference::from_uniform_knots(h, &states, &inputs);
    assert_eq!(reference.times.len(), 8);
    assert_eq!(
        reference.inputs[7], inputs[6],
        "the last knot repeats the last input"
    );
    let text = reference.to_csv(&p);
    assert!(text.starts_with(&quadload_reference::header::<Params, 8, 2>()));
    assert_eq!(quadload_reference::header::<Params, 8, 2>(), HEADER);
    let read = Reference::parse(&text, "r.csv").unwrap();
    assert_eq!(read, reference);
    // The tension column is the taut model's tension under the held input.
    let second = text.lines().nth(2).unwrap();
    let t: f64 = second.rsplit(',').next().unwrap().parse().unwrap();
    assert_eq!(t, taut::tension(&p, &states[1], &inputs[1]));
    // The CombiTimeTable file holds the same numbers, space-separated.
    let combi = reference.to_combi_time_table(&p);
    assert!(combi.starts_with("#1\n"));
    assert!(combi.contains("double reference(8, 12)"));
    assert_eq!(
        combi.lines().nth(3).unwrap().replace(' ', ","),
        text.lines().nth(1).unwrap()
    );
}

#[test]
fn only_regular_files_of_bounded_size_are_read() {
    // A device never ends: read as a table it would grow without bound.
    for path in ["/dev/zero", "/"] {
        let e = Reference::load(std::path::Path::new(path)).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{path}: {e}");
        let e =
            quadload_reference::corridor::Corridor::load(std::path::Path::new(path)).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{path}: {e}");
    }
}

/// The plain quadrotor's table: its own columns, an exact round trip, the reference between
/// knots from the same generic code (landing on the next knot), and a load vehicle's table
/// refused naming the first state column it lacks.
#[test]
fn a_plain_quadrotor_reference_has_its_own_columns() {
    use nalgebra::SVector;
    use quadload_physics::quadrotor::QuadrotorParams;
    use quadload_physics::rk4;
    use quadload_physics::Vehicle;
    let vehicle = QuadrotorParams::default();
    let hover = vehicle.hover_input();
    let inputs: Vec<SVector<f64, 2>> = (0..5)
        .map(|k| hover + SVector::<f64, 2>::new(0.05 * k as f64, -0.03 * k as f64))
        .collect();
    let h = 0.2;
    let mut states = vec![vehicle.hover_state(0.5, -1.0)];
    for u in &inputs {
        let dt = h / quadload_reference::RK4_SUBSTEPS as f64;
        let mut x = *states.last().unwrap();
        for _ in 0..quadload_reference::RK4_SUBSTEPS {
            x = rk4::vehicle_step(&vehicle, &x, u, dt);
        }
        states.push(x);
    }
    let reference = Reference::from_uniform_knots(h, &states, &inputs);
    let text = reference.to_csv(&vehicle);
    assert!(
        text.starts_with("time,y,z,phi,dy,dz,dphi,F1,F2\n"),
        "{text}"
    );
    let back = Reference::<6, 2>::parse_for::<QuadrotorParams>(&text, "q.csv").unwrap();
    assert_eq!(back, reference);
    for k in 0..inputs.len() {
        let (x, u) = back.at(&vehicle, back.times[k + 1] - 1e-12);
        assert!((x - states[k + 1]).amax() < 1e-9, "knot {}", k + 1);
        assert_eq!(u, inputs[k]);
    }
    let (x, u) = back.at(&vehicle, 10.0);
    assert_eq!(
        (x, u),
        (states[5], hover),
        "after the end: hover at the last knot"
    );

    let load_table = table(&[
        "0,0,0,0,0,0,0,0,0,2.8,2.8,0.78",
        "1,0,0,0,0,0,0,0,0,2.8,2.8,0.78",
    ]);
    let e = Reference::<6, 2>::parse_for::<QuadrotorParams>(&load_table, "l.csv").unwrap_err();
    assert!(
        matches!(e, ReferenceError::MissingColumn { ref column, vehicle: "quadrotor", .. } if column == "y"),
        "{e}"
    );
    assert!(
        e.to_string().contains("time,y,z,phi,dy,dz,dphi,F1,F2"),
        "{e}"
    );
}
