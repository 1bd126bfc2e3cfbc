//! Tests of the safe IPOPT wrapper (`quadload_ipopt`) against the system IPOPT.
//!
//! The tests of this file run in parallel threads (libtest's default); the wrapper serializes
//! the solves with its global lock, which is what makes that safe.

use std::cell::Cell;
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use quadload_ipopt::{solve, IpoptError, IterationInfo, Options, Problem, Solution, SolveStatus};

/// Hock & Schittkowski problem 71, the IPOPT tutorial example:
/// min x0 x3 (x0 + x1 + x2) + x2  s.t.  x0 x1 x2 x3 >= 25,  x0² + x1² + x2² + x3² = 40,
/// 1 <= x <= 5, from x = (1, 5, 5, 1).
#[derive(Default)]
struct Hs071 {
    /// Multipliers (z_L, z_U, lambda) to warm start from.
    warm: Option<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    /// Panic in the objective after this many evaluations.
    panic_objective_after: Option<usize>,
    /// Write one value past the end of the Hessian values.
    hessian_out_of_bounds: bool,
    objective_evaluations: Cell<usize>,
}

impl Problem for Hs071 {
    fn num_variables(&self) -> usize {
        4
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
        xl.fill(1.0);
        xu.fill(5.0);
        gl.copy_from_slice(&[25.0, 40.0]);
        gu.copy_from_slice(&[f64::INFINITY, 40.0]);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[1.0, 5.0, 5.0, 1.0]);
    }
    fn initial_multipliers(&self, z_l: &mut [f64], z_u: &mut [f64], lambda: &mut [f64]) -> bool {
        match &self.warm {
            Some((a, b, c)) => {
                z_l.copy_from_slice(a);
                z_u.copy_from_slice(b);
                lambda.copy_from_slice(c);
                true
            }
            None => false,
        }
    }
    fn objective(&self, x: &[f64]) -> f64 {
        let k = self.objective_evaluations.get();
        self.objective_evaluations.set(k + 1);
        if let Some(limit) = self.panic_objective_after {
            if k >= limit {
                panic!("objective exploded on purpose");
            }
        }
        x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        g[0] = x[0] * x[3] + x[3] * (x[0] + x[1] + x[2]);
        g[1] = x[0] * x[3];
        g[2] = x[0] * x[3] + 1.0;
        g[3] = x[0] * (x[0] + x[1] + x[2]);
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        g[0] = x[0] * x[1] * x[2] * x[3];
        g[1] = x.iter().map(|v| v * v).sum();
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..2).flat_map(|r| (0..4).map(move |c| (r, c))).collect()
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        v[0] = x[1] * x[2] * x[3];
        v[1] = x[0] * x[2] * x[3];
        v[2] = x[0] * x[1] * x[3];
        v[3] = x[0] * x[1] * x[2];
        for i in 0..4 {
            v[4 + i] = 2.0 * x[i];
        }
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        (0..4).flat_map(|r| (0..=r).map(move |c| (r, c))).collect()
    }
    fn hessian_values(&self, x: &[f64], s: f64, l: &[f64], v: &mut [f64]) {
        // Lower triangle, row by row: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (3,2) (3,3).
        v[0] = s * 2.0 * x[3] + l[1] * 2.0;
        v[1] = s * x[3] + l[0] * x[2] * x[3];
        v[2] = l[1] * 2.0;
        v[3] = s * x[3] + l[0] * x[1] * x[3];
        v[4] = l[0] * x[0] * x[3];
        v[5] = l[1] * 2.0;
        v[6] = s * (2.0 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2];
        v[7] = s * x[0] + l[0] * x[0] * x[2];
        v[8] = s * x[0] + l[0] * x[0] * x[1];
        v[9] = l[1] * 2.0;
        if self.hessian_out_of_bounds {
            let len = v.len();
            v[len] = 0.0;
        }
    }
}

const X_STAR: [f64; 4] = [1.0, 4.742_999_64, 3.821_149_98, 1.379_408_29];
const F_STAR: f64 = 17.014_017_1;

fn assert_hs071_optimum(sol: &Solution) {
    assert_eq!(sol.status, SolveStatus::SolveSucceeded, "{sol:?}");
    for (x, x_star) in sol.x.iter().zip(X_STAR) {
        assert!((x - x_star).abs() < 1e-6, "x = {:?}", sol.x);
    }
    assert!(
        (sol.objective - F_STAR).abs() < 1e-6,
        "f = {}",
        sol.objective
    );
    // Both constraints active at the optimum.
    assert!((sol.g[0] - 25.0).abs() < 1e-6 && (sol.g[1] - 40.0).abs() < 1e-6);
    // Multipliers of IPOPT's tutorial output (L = f + lambda^T g).
    assert!((sol.constraint_multipliers[0] + 0.552_293_6).abs() < 1e-6);
    assert!((sol.constraint_multipliers[1] - 0.161_468_5).abs() < 1e-6);
    assert!((sol.z_lower[0] - 1.087_872).abs() < 1e-5);
    assert!(sol.z_upper.iter().all(|&z| z.abs() < 1e-5));
    assert!(sol.iterations > 0 && sol.solve_seconds >= 0.0);
}

#[test]
fn hs071_exact_hessian() {
    let mut calls = Vec::new();
    let mut record = |info: &IterationInfo| {
        calls.push(*info);
        true
    };
    let sol = solve(&Hs071::default(), &Options::default(), Some(&mut record)).unwrap();
    assert_hs071_optimum(&sol);
    // Intermediate callback: iterations 0, 1, ..., N, and N is the reported count.
    let iters: Vec<usize> = calls.iter().map(|i| i.iteration).collect();
    assert_eq!(iters, (0..=sol.iterations).collect::<Vec<_>>());
    assert_eq!(sol.last_iteration, calls.last().copied());
    let last = calls.last().unwrap();
    assert!(last.inf_pr < 1e-8 && last.inf_du < 1e-8);
}

/// Solves with a log file and returns the solution and the log.
fn solve_with_log(problem: &dyn Problem) -> (Solution, String) {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("ipopt.log");
    let options = Options::default().with_output_file(&log, 5);
    let sol = solve(problem, &options, None).unwrap();
    (sol, std::fs::read_to_string(&log).unwrap())
}

/// IPOPT's "Number of Iterations....: N" line.
fn logged_iterations(log: &str) -> usize {
    let line = log
        .lines()
        .find(|l| l.starts_with("Number of Iterations"))
        .unwrap_or_else(|| panic!("no iteration count in the log:\n{log}"));
    line.rsplit(':').next().unwrap().trim().parse().unwrap()
}

#[test]
fn iteration_count_matches_ipopt_log() {
    let (sol, log) = solve_with_log(&Hs071::default());
    assert_hs071_optimum(&sol);
    assert_eq!(sol.iterations, logged_iterations(&log));
    assert!(log.contains("This is Ipopt version 3.11"), "{log}");
    assert!(log.contains("EXIT: Optimal Solution Found."), "{log}");

    // Through the restoration phase: IPOPT counts restoration iterations, but when it stops
    // inside the restoration phase its statistic omits the last one (documented pitfall).
    let mut restoration = false;
    let mut watch = |info: &IterationInfo| {
        restoration |= info.restoration;
        true
    };
    let plain = solve(&Infeasible, &Options::default(), Some(&mut watch)).unwrap();
    assert!(
        restoration,
        "the infeasible problem should enter restoration"
    );
    let (sol, log) = solve_with_log(&Infeasible);
    assert_eq!(sol.iterations, plain.iterations);
    assert!(sol.last_iteration.unwrap().restoration);
    assert_eq!(sol.iterations, logged_iterations(&log) + 1);
    assert!(
        log.contains("EXIT: Converged to a point of local infeasibility"),
        "{log}"
    );
}

#[test]
fn unwritable_output_file_is_an_error() {
    let options = Options::default().with_output_file("/nonexistent-dir/ipopt.log", 5);
    match solve(&Hs071::default(), &options, None) {
        Err(IpoptError::OutputFile { path }) => assert!(path.ends_with("ipopt.log")),
        other => panic!("expected an output-file error, got {other:?}"),
    }
}

#[test]
fn warm_start_from_the_optimum_takes_few_iterations() {
    let cold = solve(&Hs071::default(), &Options::default(), None).unwrap();
    let problem = Hs071 {
        warm: Some((
            cold.z_lower.clone(),
            cold.z_upper.clone(),
            cold.constraint_multipliers.clone(),
        )),
        ..Hs071::default()
    };
    // Start from the optimum too (primal and dual).
    struct AtOptimum<'a>(&'a Hs071, Vec<f64>);
    impl Problem for AtOptimum<'_> {
        fn num_variables(&self) -> usize {
            self.0.num_variables()
        }
        fn num_constraints(&self) -> usize {
            self.0.num_constraints()
        }
        fn bounds(&self, a: &mut [f64], b: &mut [f64], c: &mut [f64], d: &mut [f64]) {
            self.0.bounds(a, b, c, d)
        }
        fn initial_point(&self, x: &mut [f64]) {
            x.copy_from_slice(&self.1)
        }
        fn initial_multipliers(&self, a: &mut [f64], b: &mut [f64], c: &mut [f64]) -> bool {
            self.0.initial_multipliers(a, b, c)
        }
        fn objective(&self, x: &[f64]) -> f64 {
            self.0.objective(x)
        }
        fn gradient(&self, x: &[f64], g: &mut [f64]) {
            self.0.gradient(x, g)
        }
        fn constraints(&self, x: &[f64], g: &mut [f64]) {
            self.0.constraints(x, g)
        }
        fn jacobian_structure(&self) -> Vec<(usize, usize)> {
            self.0.jacobian_structure()
        }
        fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
            self.0.jacobian_values(x, v)
        }
        fn hessian_structure(&self) -> Vec<(usize, usize)> {
            self.0.hessian_structure()
        }
        fn hessian_values(&self, x: &[f64], s: f64, l: &[f64], v: &mut [f64]) {
            self.0.hessian_values(x, s, l, v)
        }
    }
    let options = Options::default()
        .with("warm_start_bound_push", 1e-9)
        .with("warm_start_mult_bound_push", 1e-9)
        .with("mu_init", 1e-9);
    let warm = solve(&AtOptimum(&problem, cold.x.clone()), &options, None).unwrap();
    assert_hs071_optimum(&warm);
    assert!(
        warm.iterations < cold.iterations,
        "warm {} vs cold {}",
        warm.iterations,
        cold.iterations
    );
}

/// min (x0 - 1)² + (x1 - 2)²  s.t.  x0 + x1 <= 1 (no lower bound), x0 <= 10 (no lower bound),
/// x1 free. Optimum (0, 1), f = 2, lambda = 2 (active upper constraint bound).
struct InfiniteBounds;

impl Problem for InfiniteBounds {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
        xl[0] = f64::NEG_INFINITY;
        xu[0] = 10.0;
        // x1: left at the prefilled (-inf, +inf).
        gl[0] = f64::NEG_INFINITY;
        gu[0] = 1.0;
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[-3.0, 5.0]);
    }
    fn objective(&self, x: &[f64]) -> f64 {
        (x[0] - 1.0).powi(2) + (x[1] - 2.0).powi(2)
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        g[0] = 2.0 * (x[0] - 1.0);
        g[1] = 2.0 * (x[1] - 2.0);
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        g[0] = x[0] + x[1];
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (0, 1)]
    }
    fn jacobian_values(&self, _x: &[f64], v: &mut [f64]) {
        v.fill(1.0);
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 1)]
    }
    fn hessian_values(&self, _x: &[f64], s: f64, _l: &[f64], v: &mut [f64]) {
        v.fill(2.0 * s);
    }
}

#[test]
fn infinite_bounds() {
    let sol = solve(&InfiniteBounds, &Options::default(), None).unwrap();
    assert_eq!(sol.status, SolveStatus::SolveSucceeded);
    assert!(
        (sol.x[0]).abs() < 1e-7 && (sol.x[1] - 1.0).abs() < 1e-7,
        "{sol:?}"
    );
    assert!((sol.objective - 2.0).abs() < 1e-7);
    assert!((sol.constraint_multipliers[0] - 2.0).abs() < 1e-6);
    // No bound, no multiplier; the upper bound 10 on x0 is inactive.
    assert!(sol
        .z_lower
        .iter()
        .chain(&sol.z_upper)
        .all(|z| z.abs() < 1e-7));
}

/// x >= 2 and x <= 1 as two constraints (the bounds themselves are consistent).
struct Infeasible;

impl Problem for Infeasible {
    fn num_variables(&self) -> usize {
        1
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn bounds(&self, _xl: &mut [f64], _xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
        gl[0] = 2.0;
        gu[1] = 1.0;
    }
    fn initial_point(&self, x: &mut [f64]) {
        x[0] = 0.0;
    }
    fn objective(&self, x: &[f64]) -> f64 {
        x[0] * x[0]
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        g[0] = 2.0 * x[0];
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        g[0] = x[0];
        g[1] = x[0];
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 0)]
    }
    fn jacobian_values(&self, _x: &[f64], v: &mut [f64]) {
        v.fill(1.0);
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0)]
    }
    fn hessian_values(&self, _x: &[f64], s: f64, _l: &[f64], v: &mut [f64]) {
        v[0] = 2.0 * s;
    }
}

#[test]
fn infeasible_problem_is_detected() {
    let sol = solve(&Infeasible, &Options::default(), None).unwrap();
    assert_eq!(
        sol.status,
        SolveStatus::InfeasibleProblemDetected,
        "{sol:?}"
    );
    assert!(!sol.status.is_success());
    assert!(sol
        .status
        .to_string()
        .starts_with("Infeasible_Problem_Detected: "));
}

#[test]
fn max_iter_2() {
    let options = Options {
        max_iter: 2,
        ..Options::default()
    };
    let mut seen = 0;
    let mut count = |_: &IterationInfo| {
        seen += 1;
        true
    };
    let sol = solve(&Hs071::default(), &options, Some(&mut count)).unwrap();
    assert_eq!(sol.status, SolveStatus::MaximumIterationsExceeded);
    assert_eq!(sol.iterations, 2);
    assert_eq!(seen, 3); // iterations 0, 1, 2
    assert_eq!(sol.x.len(), 4);
    assert!(sol.objective.is_finite());
}

#[test]
fn callback_returning_false_stops() {
    let mut stop_at_3 = |info: &IterationInfo| info.iteration < 3;
    let sol = solve(&Hs071::default(), &Options::default(), Some(&mut stop_at_3)).unwrap();
    assert_eq!(sol.status, SolveStatus::UserRequestedStop);
    assert_eq!(sol.iterations, 3);
    // The current iterate (not the starting point) is returned, within the bounds.
    assert!(
        sol.x.iter().all(|&x| (1.0..=5.0).contains(&x)),
        "{:?}",
        sol.x
    );
    assert_ne!(sol.x, [1.0, 5.0, 5.0, 1.0]);
    let mut g = [0.0; 2];
    Hs071::default().constraints(&sol.x, &mut g);
    assert_eq!(sol.g, g);
    assert_eq!(sol.objective, Hs071::default().objective(&sol.x));
}

#[test]
fn progress_observer_sees_every_iteration() {
    let count = Arc::new(AtomicUsize::new(0));
    let c = Arc::clone(&count);
    let options = Options::default().with_progress(move |_| {
        c.fetch_add(1, Ordering::Relaxed);
    });
    let sol = solve(&Hs071::default(), &options, None).unwrap();
    assert_hs071_optimum(&sol);
    assert_eq!(count.load(Ordering::Relaxed), sol.iterations + 1);
}

#[test]
fn rejected_options_are_errors_naming_the_option() {
    let cases = [
        Options::default().with("no_such_option", 1.0),
        Options::default().with("linear_solver", "no_such_solver"),
        Options::default().with("mu_strategy", 3),
        Options {
            print_level: 99,
            ..Options::default()
        },
        Options {
            tol: -1.0,
            ..Options::default()
        },
    ];
    let names = [
        "no_such_option",
        "linear_solver",
        "mu_strategy",
        "print_level",
        "tol",
    ];
    for (options, expected) in cases.iter().zip(names) {
        match solve(&Hs071::default(), options, None) {
            Err(e @ IpoptError::InvalidOption { .. }) => {
                let IpoptError::InvalidOption { name, .. } = &e else {
                    unreachable!()
                };
                assert_eq!(name, expected);
                assert!(e.to_string().contains(expected), "{e}");
            }
            other => panic!("{expected}: expected InvalidOption, got {other:?}"),
        }
    }
    // Accepted when set, refused when the solve starts: HSL's MA27 is not in Debian's IPOPT.
    let options = Options {
        linear_solver: "ma27".into(),
        ..Options::default()
    };
    match solve(&Hs071::default(), &options, None) {
        Err(e @ IpoptError::OptionsRefused { .. }) => assert!(e.to_string().contains("ma27")),
        other => panic!("expected OptionsRefused, got {other:?}"),
    }
    // A valid extra option is accepted.
    let sol = solve(
        &Hs071::default(),
        &Options::default()
            .with("acceptable_tol", 1e-6)
            .with("max_cpu_time", 100.0),
        None,
    )
    .unwrap();
    assert_hs071_optimum(&sol);
}

#[test]
fn panicking_callbacks_are_errors_not_crashes() {
    // In the objective, after a few evaluations (inside the iterations).
    let problem = Hs071 {
        panic_objective_after: Some(5),
        ..Hs071::default()
    };
    match solve(&problem, &Options::default(), None) {
        Err(IpoptError::CallbackPanicked { callback, message }) => {
            assert_eq!(callback, "objective");
            assert!(message.contains("exploded on purpose"));
        }
        other => panic!("expected a panic error, got {other:?}"),
    }
    // The solve stopped right away: no user code after the panic.
    assert_eq!(problem.objective_evaluations.get(), 6);

    // At the first evaluation.
    let problem = Hs071 {
        panic_objective_after: Some(0),
        ..Hs071::default()
    };
    assert!(matches!(
        solve(&problem, &Options::default(), None),
        Err(IpoptError::CallbackPanicked {
            callback: "objective",
            ..
        })
    ));

    // Writing past the end of the value array.
    let problem = Hs071 {
        hessian_out_of_bounds: true,
        ..Hs071::default()
    };
    assert!(matches!(
        solve(&problem, &Options::default(), None),
        Err(IpoptError::CallbackPanicked {
            callback: "hessian_values",
            ..
        })
    ));

    // In the iteration callback.
    let mut boom = |info: &IterationInfo| -> bool {
        assert!(info.iteration < 2, "callback exploded");
        true
    };
    assert!(matches!(
        solve(&Hs071::default(), &Options::default(), Some(&mut boom)),
        Err(IpoptError::CallbackPanicked {
            callback: "on_iteration",
            ..
        })
    ));

    // In the progress observer.
    let options = Options::default().with_progress(|_| panic!("observer exploded"));
    assert!(matches!(
        solve(&Hs071::default(), &options, None),
        Err(IpoptError::CallbackPanicked {
            callback: "progress",
            ..
        })
    ));

    // The process and IPOPT are still fine.
    assert_hs071_optimum(&solve(&Hs071::default(), &Options::default(), None).unwrap());
}

/// HS071 with a broken structure or problem data.
struct Broken(u8);

impl Problem for Broken {
    fn num_variables(&self) -> usize {
        if self.0 == 5 {
            0
        } else {
            4
        }
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
        Hs071::default().bounds(xl, xu, gl, gu);
        match self.0 {
            2 => xl[1] = 6.0,
            3 => gu[0] = f64::NAN,
            6 => panic!("bounds exploded"),
            _ => {}
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        Hs071::default().initial_point(x);
        if self.0 == 4 {
            x[2] = f64::INFINITY;
        }
    }
    fn objective(&self, x: &[f64]) -> f64 {
        Hs071::default().objective(x)
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        Hs071::default().gradient(x, g)
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        Hs071::default().constraints(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let mut s = Hs071::default().jacobian_structure();
        if self.0 == 0 {
            s[7] = (2, 3); // row out of range (m = 2)
        }
        s
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        Hs071::default().jacobian_values(x, v)
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        let mut s = Hs071::default().hessian_structure();
        if self.0 == 1 {
            s[1] = (0, 1); // upper triangle
        }
        s
    }
    fn hessian_values(&self, x: &[f64], f: f64, l: &[f64], v: &mut [f64]) {
        Hs071::default().hessian_values(x, f, l, v)
    }
}

#[test]
fn inconsistent_problems_are_errors() {
    let expect = [
        "Jacobian entry 7 is (2, 3)",
        "Hessian entry 1 is (0, 1), above the diagonal",
        "variable bounds 1 are inconsistent",
        "constraint bound 0 is NaN",
        "initial point[2] = inf",
        "no variables",
    ];
    for (case, text) in expect.iter().enumerate() {
        match solve(&Broken(case as u8), &Options::default(), None) {
            Err(e @ IpoptError::InvalidProblem(_)) => {
                assert!(e.to_string().contains(text), "case {case}: {e}")
            }
            other => panic!("case {case}: expected InvalidProblem, got {other:?}"),
        }
    }
    assert!(matches!(
        solve(&Broken(6), &Options::default(), None),
        Err(IpoptError::CallbackPanicked {
            callback: "bounds",
            ..
        })
    ));
    assert_hs071_optimum(&solve(&Broken(99), &Options::default(), None).unwrap());
}

#[test]
fn file_print_level_out_of_range_is_an_error() {
    let options = Options::default().with_output_file("unused.log", 13);
    assert!(matches!(
        solve(&Hs071::default(), &options, None),
        Err(IpoptError::InvalidOption { name, .. }) if name == "file_print_level"
    ));
    assert!(!std::path::Path::new("unused.log").exists());
}

#[test]
fn solving_twice_in_a_row() {
    let problem = Hs071::default();
    let a = solve(&problem, &Options::default(), None).unwrap();
    let b = solve(&problem, &Options::default(), None).unwrap();
    assert_hs071_optimum(&a);
    assert_hs071_optimum(&b);
    assert_eq!(a.x, b.x);
    assert_eq!(a.iterations, b.iterations);
}

#[test]
fn two_threads_one_after_the_other() {
    let reference = solve(&Hs071::default(), &Options::default(), None).unwrap();
    for _ in 0..2 {
        let sol = std::thread::spawn(|| solve(&Hs071::default(), &Options::default(), None))
            .join()
            .expect("solver thread panicked")
            .unwrap();
        assert_hs071_optimum(&sol);
        assert_eq!(sol.x, reference.x);
        assert_eq!(sol.iterations, reference.iterations);
    }
}

#[test]
fn nested_solve_is_refused() {
    let mut nested = None;
    let mut inner = |_: &IterationInfo| {
        if nested.is_none() {
            nested = Some(solve(&InfiniteBounds, &Options::default(), None));
        }
        true
    };
    let outer = solve(&Hs071::default(), &Options::default(), Some(&mut inner)).unwrap();
    assert_hs071_optimum(&outer);
    assert!(matches!(nested, Some(Err(IpoptError::Reentrant))));
    // The flag is reset afterwards.
    assert!(solve(&InfiniteBounds, &Options::default(), None).is_ok());
}

/// Runs one test of this binary in a child process and returns its stdout.
fn run_child(test: &str, mode: &str) -> String {
    let out = Command::new(std::env::current_exe().unwrap())
        .args([test, "--exact", "--nocapture", "--test-threads=1"])
        .env("QUADLOAD_IPOPT_CHILD", mode)
        .output()
        .unwrap();
    assert!(out.status.success(), "child failed: {out:?}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn console_is_quiet_by_default_and_verbose_on_request() {
    match std::env::var("QUADLOAD_IPOPT_CHILD").as_deref() {
        Ok("quiet") => {
            assert_hs071_optimum(&solve(&Hs071::default(), &Options::default(), None).unwrap());
        }
        Ok("verbose") => {
            let options = Options {
                print_level: 5,
                ..Options::default()
            };
            assert_hs071_optimum(&solve(&Hs071::default(), &options, None).unwrap());
        }
        _ => {
            let name = "console_is_quiet_by_default_and_verbose_on_request";
            let quiet = run_child(name, "quiet");
            assert!(
                !quiet.contains("Ipopt") && !quiet.contains("EXIT"),
                "{quiet}"
            );
            let verbose = run_child(name, "verbose");
            assert!(
                verbose.contains("EXIT: Optimal Solution Found."),
                "{verbose}"
            );
            assert!(verbose.contains("Number of Iterations"), "{verbose}");
        }
    }
}
