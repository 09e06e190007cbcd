//! The gradient-based SQP method (`Method::Sqp`) on the Hock–Schittkowski
//! problems with their analytic gradients (`test_problems::analytic`).

use flapopt::optimize::test_problems::{analytic, reference_settings, Analytic};
use flapopt::optimize::{optimize, Method, OptResult};

/// Relative accuracy of the objective the counts are measured to.
const TOL: f64 = 1e-6;

fn run(a: &Analytic) -> OptResult {
    optimize(a, &reference_settings(Method::Sqp, &a.problem), None).expect("valid settings")
}

/// Evaluations to the first feasible point within `TOL` of f*.
fn first_hit(a: &Analytic, r: &OptResult) -> Option<usize> {
    let p = &a.problem;
    r.history
        .iter()
        .position(|h| h.outcome.is_ok() && (p.g)(&h.x).iter().all(|&g| g >= 0.0) && p.solved(-(p.f)(&h.x), TOL))
        .map(|i| i + 1)
}

#[test]
fn print_counts() {
    for a in analytic() {
        let r = run(&a);
        let k = r.kkt.as_ref().map(|k| (k.residual(), k.multipliers.clone()));
        println!("{} hit {:?} evals {} grads {} stop {} kkt {:?}", a.problem.name, first_hit(&a, &r), r.evaluations, r.gradients, r.stop_reason, k);
    }
}

#[test]
fn print_paths() {
    for a in analytic().into_iter().filter(|a| ["HS21", "HS29", "HS30"].contains(&a.problem.name)) {
        let r = run(&a);
        println!("{}", a.problem.name);
        for h in &r.history {
            println!("  {:?} f {:?} g {:?}", h.x, h.objective().map(|f| -f), h.outcome.as_ref().map(|e| e.constraints.clone()));
        }
    }
}
