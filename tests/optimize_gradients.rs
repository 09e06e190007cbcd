//! The Hock–Schittkowski problems' analytic gradients
//! (`test_problems::analytic`, `ConstrainedProblem::gradient`): against
//! central differences, and the KKT conditions at the known optima.

use flapopt::optimize::test_problems::analytic;
use flapopt::optimize::ConstrainedProblem;
use nalgebra::{DMatrix, DVector};

/// Central differences of the objective and constraints at x (step h).
fn central<P: ConstrainedProblem<Error = String>>(
    p: &P,
    x: &[f64],
    h: f64,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = x.len();
    let at = |j: usize, s: f64| {
        let mut y = x.to_vec();
        y[j] += s * h;
        p.evaluate(&y).unwrap()
    };
    let cols: Vec<_> = (0..n).map(|j| (at(j, 1.0), at(j, -1.0))).collect();
    let df = cols
        .iter()
        .map(|(a, b)| (a.objective - b.objective) / (2.0 * h))
        .collect();
    let m = p.num_constraints();
    let dg = (0..m)
        .map(|i| {
            cols.iter()
                .map(|(a, b)| (a.constraints[i] - b.constraints[i]) / (2.0 * h))
                .collect()
        })
        .collect();
    (df, dg)
}

/// At the start and the optimum of each problem the analytic gradients
/// equal central differences (step 1e-5; the problems are polynomials of
/// degree ≤ 4, so the quotients' error is ~1e-10 of the entries: measured
/// ≤ 4.7e-10 relative).
#[test]
fn analytic_gradients_match_central_differences() {
    let mut worst = 0.0_f64;
    for a in analytic() {
        for x in [&a.problem.start, &a.problem.x_star] {
            let g = a.gradient(x).unwrap().unwrap();
            let (df, dg) = central(&a, x, 1e-5);
            let scale = g.objective.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            for (e, d) in g.objective.iter().zip(&df) {
                worst = worst.max((e - d).abs() / scale);
                assert!(
                    (e - d).abs() <= 1e-7 * scale,
                    "{} ∇f {e} vs {d}",
                    a.problem.name
                );
            }
            for (row, drow) in g.constraints.iter().flatten().zip(&dg) {
                let scale = row.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
                for (e, d) in row.iter().zip(drow) {
                    worst = worst.max((e - d).abs() / scale);
                    assert!(
                        (e - d).abs() <= 1e-7 * scale,
                        "{} ∇g {e} vs {d}",
                        a.problem.name
                    );
                }
            }
        }
    }
    println!("largest relative difference {worst:.1e}");
}

/// KKT at x*: with the active constraints (|gᵢ| ≤ 1e-5; HS65's x* is
/// tabulated to 10 digits, g = 4.3e-6 there) and active bounds,
/// ∇f = Σ λᵢ ∇gᵢ + Σ μ_j ±e_j (the maximised objective: ∇F + Σ λᵢ ∇gᵢ ± μ e = 0)
/// has a least-squares solution with every multiplier ≥ 0 and a residual
/// at the precision of the tabulated x* (≤ 1e-6 of |∇f|; measured: ≤ 1e-15,
/// HS65 8.1e-7).
#[test]
fn kkt_holds_at_the_known_optima() {
    for a in analytic() {
        let x = &a.problem.x_star;
        let (lo, hi) = a.bounds();
        let g = a.gradient(x).unwrap().unwrap();
        let e = a.evaluate(x).unwrap();
        // Columns: each active constraint's ∇gᵢ and each active bound's
        // inward normal (+e_j at a lower bound, −e_j at an upper one).
        let mut cols: Vec<Vec<f64>> = Vec::new();
        for (i, gi) in e.constraints.iter().enumerate() {
            if gi.abs() <= 1e-5 {
                cols.push(g.constraints[i].clone().expect("analytic"));
            }
        }
        for j in 0..x.len() {
            let mut ej = vec![0.0; x.len()];
            if (x[j] - lo[j]).abs() <= 1e-12 {
                ej[j] = 1.0;
                cols.push(ej);
            } else if (x[j] - hi[j]).abs() <= 1e-12 {
                ej[j] = -1.0;
                cols.push(ej);
            }
        }
        // Stationarity of the Lagrangian F + Σ λ g: −∇F = Σ λ ∇g.
        let b = DVector::from_iterator(x.len(), g.objective.iter().map(|v| -v));
        let norm = b.norm().max(1e-300);
        if cols.is_empty() {
            assert!(
                norm <= 1e-6,
                "{}: unconstrained optimum with |∇f| {norm}",
                a.problem.name
            );
            continue;
        }
        let m = DMatrix::from_fn(x.len(), cols.len(), |i, k| cols[k][i]);
        let lambda = m.clone().svd(true, true).solve(&b, 1e-12).unwrap();
        let residual = (&m * &lambda - &b).norm() / norm;
        assert!(
            residual <= 1e-6,
            "{}: KKT residual {residual:e}",
            a.problem.name
        );
        assert!(
            lambda.iter().all(|l| *l >= -1e-8),
            "{}: multipliers {lambda}",
            a.problem.name
        );
        println!(
            "{}: multipliers {:?}, residual {residual:.1e}",
            a.problem.name,
            lambda.as_slice()
        );
    }
}
