//! The QP methods of the fast MPC on small problems with independently known optima: an
//! analytic case, random strictly convex QPs against the enumeration of every active set
//! (the optimum is the one feasible KKT point), an infeasible QP, the bound guess from a
//! wrong start, and the softened rows against a brute-force evaluation of the penalty.

use nalgebra::{DMatrix, DVector};
use quadload_control::active_set::{ActiveSet, ActiveSetError, Rows};
use quadload_control::bounded::Bounded;
use quadload_control::soft::{self, Slacks};

/// A small deterministic generator (the tests need no statistical quality).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn dense_rows(a: &[Vec<f64>], b: &[f64]) -> Rows {
    let mut rows = Rows::default();
    rows.clear();
    for (row, &bound) in a.iter().zip(b) {
        for (c, &v) in row.iter().enumerate() {
            if v != 0.0 {
                rows.column.push(c);
                rows.value.push(v);
            }
        }
        rows.start.push(rows.column.len());
        rows.bound.push(bound);
    }
    rows
}

/// The optimum by enumerating every subset of rows held with equality: the unique point
/// that is feasible with nonnegative multipliers.
fn enumerate(h: &DMatrix<f64>, q: &DVector<f64>, a: &[Vec<f64>], b: &[f64]) -> Option<Vec<f64>> {
    let n = q.len();
    let m = a.len();
    let mut best: Option<(f64, Vec<f64>)> = None;
    for mask in 0u32..(1 << m) {
        let active: Vec<usize> = (0..m).filter(|k| mask & (1 << k) != 0).collect();
        if active.len() > n {
            continue;
        }
        let size = n + active.len();
        let mut kkt = DMatrix::<f64>::zeros(size, size);
        let mut rhs = DVector::<f64>::zeros(size);
        kkt.view_mut((0, 0), (n, n)).copy_from(h);
        rhs.rows_mut(0, n).copy_from(&(-q));
        for (w, &k) in active.iter().enumerate() {
            for c in 0..n {
                kkt[(n + w, c)] = a[k][c];
                kkt[(c, n + w)] = a[k][c];
            }
            rhs[n + w] = b[k];
        }
        let Some(z) = kkt.lu().solve(&rhs) else {
            continue;
        };
        let x: Vec<f64> = z.as_slice()[..n].to_vec();
        let feasible =
            (0..m).all(|k| a[k].iter().zip(&x).map(|(a, x)| a * x).sum::<f64>() <= b[k] + 1e-9);
        let dual = z.as_slice()[n..].iter().all(|&l| l >= -1e-9);
        if feasible && dual {
            let xv = DVector::from_column_slice(&x);
            let cost = 0.5 * xv.dot(&(h * &xv)) + q.dot(&xv);
            if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                best = Some((cost, x));
            }
        }
    }
    best.map(|(_, x)| x)
}

fn random_qp(
    rng: &mut Lcg,
    n: usize,
    m: usize,
) -> (DMatrix<f64>, DVector<f64>, Vec<Vec<f64>>, Vec<f64>) {
    let g = DMatrix::from_fn(n, n, |_, _| rng.next());
    let h = &g * g.transpose() + DMatrix::identity(n, n) * 0.1;
    let q = DVector::from_fn(n, |_, _| 3.0 * rng.next());
    let a: Vec<Vec<f64>> = (0..m)
        .map(|_| (0..n).map(|_| rng.next()).collect())
        .collect();
    let b: Vec<f64> = (0..m).map(|_| 0.5 * rng.next()).collect();
    (h, q, a, b)
}

#[test]
fn the_dual_active_set_finds_the_analytic_optimum() {
    // min (x0 - 2)^2 + (x1 - 1)^2 s.t. x0 + x1 <= 1: x = (1, 0), multiplier 2.
    let h = [2.0, 0.0, 0.0, 2.0];
    let q = [-4.0, -2.0];
    let rows = dense_rows(&[vec![1.0, 1.0]], &[1.0]);
    let mut solver = ActiveSet::default();
    solver.solve(&h, &q, &rows, &[]).unwrap();
    assert!(
        (solver.x[0] - 1.0).abs() < 1e-12 && solver.x[1].abs() < 1e-12,
        "{:?}",
        solver.x
    );
    assert!((solver.multiplier(0) - 2.0).abs() < 1e-12);
}

#[test]
fn the_dual_active_set_equals_the_enumerated_optimum_on_random_qps() {
    let mut rng = Lcg(7);
    let mut solver = ActiveSet::default();
    let mut checked = 0;
    for trial in 0..300 {
        let (n, m) = (2 + trial % 5, 3 + trial % 7);
        let (h, q, a, b) = random_qp(&mut rng, n, m);
        let rows = dense_rows(&a, &b);
        let expected = enumerate(&h, &q, &a, &b);
        let got = solver.solve(h.as_slice(), q.as_slice(), &rows, &[]);
        match (expected, got) {
            (Some(x), Ok(())) => {
                for (a, b) in solver.x.iter().zip(&x) {
                    assert!(
                        (a - b).abs() < 1e-8,
                        "trial {trial}: {:?} vs {x:?}",
                        solver.x
                    );
                }
                // A hint changes the path, not the optimum.
                let hint: Vec<usize> = (0..m).rev().collect();
                let first = solver.x.clone();
                solver
                    .solve(h.as_slice(), q.as_slice(), &rows, &hint)
                    .unwrap();
                for (a, b) in solver.x.iter().zip(&first) {
                    assert!((a - b).abs() < 1e-9, "trial {trial} with a hint");
                }
                checked += 1;
            }
            (None, Err(ActiveSetError::Infeasible { .. })) => {}
            (expected, got) => panic!("trial {trial}: enumeration {expected:?}, solver {got:?}"),
        }
    }
    assert!(checked > 200, "{checked}");
}

#[test]
fn an_infeasible_qp_is_reported() {
    // x <= -1 and -x <= -1 (x >= 1).
    let rows = dense_rows(&[vec![1.0], vec![-1.0]], &[-1.0, -1.0]);
    let mut solver = ActiveSet::default();
    let got = solver.solve(&[1.0], &[0.0], &rows, &[]);
    assert!(
        matches!(got, Err(ActiveSetError::Infeasible { .. })),
        "{got:?}"
    );
    assert_eq!(
        solver.solve(&[-1.0], &[0.0], &rows, &[]),
        Err(ActiveSetError::NotConvex)
    );
}

#[test]
fn the_bound_guess_reaches_the_enumerated_optimum_from_wrong_guesses() {
    let mut rng = Lcg(11);
    let mut bounded = Bounded::default();
    let mut accepted = 0;
    for trial in 0..200 {
        let n = 3 + trial % 4;
        let (h, q, _, _) = random_qp(&mut rng, n, 0);
        // Box rows only: x_i <= hi_i, -x_i <= -lo_i.
        let mut a = Vec::new();
        let mut b = Vec::new();
        for sign in [1.0, -1.0] {
            for i in 0..n {
                let mut row = vec![0.0; n];
                row[i] = sign;
                a.push(row);
                b.push(0.2 + 0.3 * rng.next().abs());
            }
        }
        let rows = dense_rows(&a, &b);
        let expected = enumerate(&h, &q, &a, &b).unwrap();
        // A wrong guess: every upper bound.
        let guess: Vec<usize> = (0..n).collect();
        if bounded.solve(h.as_slice(), q.as_slice(), &rows, &guess) {
            for (a, b) in bounded.x.iter().zip(&expected) {
                assert!((a - b).abs() < 1e-9, "trial {trial}");
            }
            accepted += 1;
        }
    }
    // The primal-dual steps are not guaranteed to converge; on these they nearly always do.
    assert!(accepted > 180, "{accepted}");
}

#[test]
fn the_softened_rows_minimize_the_exact_penalty() {
    // min 0.5 |x - c|^2 + rho max(0, x0 - 0.5, x1 - 0.5), |x_i| <= 2: with c = (2, 0) and rho
    // 0.5 the penalty is cheaper than meeting the row: x0 = 2 - rho = 1.5, slack 1.
    let (h, q) = ([1.0, 0.0, 0.0, 1.0], [-2.0, 0.0]);
    let mut a = vec![
        vec![1.0, 0.0],
        vec![0.0, 1.0],
        vec![-1.0, 0.0],
        vec![0.0, -1.0],
    ];
    let mut b = vec![2.0, 2.0, 2.0, 2.0];
    a.push(vec![1.0, 0.0]);
    a.push(vec![0.0, 1.0]);
    b.extend([0.5, 0.5]);
    let rows = dense_rows(&a, &b);
    let of_row = [None, None, None, None, Some(0), Some(0)];
    for (rho, x0, s) in [(0.5, 1.5, 1.0), (5.0, 0.5, 0.0)] {
        let slacks = Slacks {
            of_row: &of_row,
            count: 1,
            penalty: rho,
        };
        let mut work = ActiveSet::default();
        let (held, free) = soft::guess(&h, &q, &rows, &slacks, &mut work).unwrap();
        let solution =
            soft::solve(&h, &q, &rows, &slacks, &held, &free, soft::MAX_UPDATES).unwrap();
        assert!(
            (solution.x[0] - x0).abs() < 1e-9,
            "rho {rho}: {:?}",
            solution.x
        );
        assert!(solution.x[1].abs() < 1e-9);
        assert!(
            (solution.s[0] - s).abs() < 1e-9,
            "rho {rho}: {:?}",
            solution.s
        );
    }
}
