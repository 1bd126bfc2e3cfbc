//! Reading reference tables, and the reference between and after knots.

use quadload_control::linearize::discretize;
use quadload_control::lqr;
use quadload_control::reference::{rk4, Reference, ReferenceError};
use quadload_physics::{taut, Input, Params, State};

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
    let x1 = rk4(&p, &x0, &u0, h);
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
    let (xm, um) = r.at(&p, 0.04);
    assert_eq!(um, u0);
    assert!((xm - rk4(&p, &x0, &u0, 0.04)).amax() < 1e-15);
    // At the next knot the RK4 step lands on the table's row.
    let (xe, _) = r.at(&p, h - 1e-12);
    assert!((xe - x1).amax() < 1e-9);
    // After the end: the final state with hover input.
    let (xf, uf) = r.at(&p, 5.0);
    assert_eq!(xf, x1);
    assert_eq!(uf, taut::hover_input(&p));
}

#[test]
fn the_discretized_model_predicts_small_deviations() {
    let p = Params::default();
    let x = State::from([0.3, -0.2, 0.4, -0.3, 0.5, 0.2, 1.0, -0.5]);
    let u = Input::new(2.5, 3.3);
    let dt = 0.02;
    let (a, b) = discretize(&p, &x, &u, dt);
    let flow = |x: &State, u: &Input| {
        let mut y = *x;
        for _ in 0..200 {
            y = rk4(&p, &y, u, dt / 200.0);
        }
        y
    };
    let dx = State::from([1e-5, -2e-5, 3e-5, 1e-5, -1e-5, 2e-5, -3e-5, 1e-5]);
    let du = Input::new(2e-5, -1e-5);
    let predicted = a * dx + b * du;
    // Exact discretization: the frozen-Jacobian linear ODE integrated finely.
    let (ac, bc) = taut::jacobians(&p, &x, &u);
    let mut e = dx;
    let n = 2000;
    let sub = dt / n as f64;
    for _ in 0..n {
        let f = |e: &State| ac * e + bc * du;
        let k1 = f(&e);
        let k2 = f(&(e + k1 * (sub / 2.0)));
        let k3 = f(&(e + k2 * (sub / 2.0)));
        let k4 = f(&(e + k3 * sub));
        e += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (sub / 6.0);
    }
    assert!(
        (predicted - e).amax() < 1e-14,
        "exact discretization off by {}",
        (predicted - e).amax()
    );
    // The nonlinear flow: a first-order prediction, off by O(dt) relative terms.
    let actual = flow(&(x + dx), &(u + du)) - flow(&x, &u);
    let rel = (predicted - actual).amax() / actual.amax();
    assert!(rel < 0.02, "relative prediction error {rel}");
}

#[test]
fn the_riccati_solution_satisfies_its_equation_and_stabilizes_hover() {
    let p = Params::default();
    let (a, b) = discretize(&p, &State::zeros(), &taut::hover_input(&p), 0.01);
    let q = lqr::diag8(&[10.0, 10.0, 2.0, 1.0, 1.0, 1.0, 0.5, 0.1]);
    let r = lqr::diag2(&[0.1, 0.1]);
    let pm = lqr::dare(&a, &b, &q, &r).unwrap();
    let k = lqr::gain(&a, &b, &pm, &r).unwrap();
    let residual = q + a.transpose() * pm * (a - b * k) - pm;
    assert!(
        residual.amax() < 1e-8 * pm.amax(),
        "DARE residual {}",
        residual.amax()
    );
    let closed = a - b * k;
    let radius = closed
        .complex_eigenvalues()
        .iter()
        .map(|e| e.norm())
        .fold(0.0, f64::max);
    assert!(radius < 1.0, "closed-loop spectral radius {radius}");
    // The doubling solution equals plain Riccati iteration.
    let mut pi = q;
    for _ in 0..20000 {
        let ki = lqr::gain(&a, &b, &pi, &r).unwrap();
        pi = q + a.transpose() * pi * (a - b * ki);
    }
    assert!((pi - pm).amax() < 1e-6 * pm.amax());
}
