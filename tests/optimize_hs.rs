//! The optimizers on Hock–Schittkowski problems (Hock & Schittkowski,
//! *Test Examples for Nonlinear Programming Codes*, LNEMS 187, Springer
//! 1981) and on the evaluator's contract: memoisation, failures, budget,
//! infeasible problems, bad settings and reproducibility.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use flapopt::optimize::test_problems::{all, reference_settings, HsProblem};
use flapopt::optimize::{
    optimize, ConstrainedProblem, Evaluation, Failure, Method, OptError, Record, Settings,
    StopReason,
};

/// Relative accuracy demanded in the objective.
const TOL: f64 = 1e-4;

fn check_method(method: Method) {
    for p in all() {
        let s = reference_settings(method, &p);
        let r = optimize(&p, &s, None).expect("valid settings");
        assert!(r.evaluations <= s.budget);
        assert_eq!(r.evaluations, r.history.len());
        let best = r
            .best_record()
            .unwrap_or_else(|| panic!("{method} on {}: no feasible point", p.name));
        let f = -best.objective().expect("feasible record has a value");
        assert!(
            p.solved(-f, TOL),
            "{method} on {}: f = {f}, f* = {}, rel err {:.2e} after {} evals ({})",
            p.name,
            p.f_star,
            (f - p.f_star).abs() / p.f_star.abs(),
            r.evaluations,
            r.stop_reason
        );
        assert!(best.is_feasible());
    }
}

#[test]
fn nelder_mead_solves_hs() {
    check_method(Method::NelderMead);
}

#[test]
fn pso_solves_hs() {
    check_method(Method::Pso);
}

#[test]
fn surrogate_solves_hs() {
    check_method(Method::Surrogate);
}

#[test]
fn hybrid_solves_hs() {
    check_method(Method::Hybrid);
}

/// Evaluations to the first feasible point within 1e-4 of f* (the
/// Hock–Schittkowski table of docs/optimizers.md, printed by `cargo run
/// --release --example optimizer_benchmark`): nelder-mead, pso, surrogate,
/// hybrid per problem.
const HS_COUNTS: [(&str, [usize; 4]); 7] = [
    ("HS18", [382, 2604, 21, 47]),
    ("HS21", [3, 125, 4, 42]),
    ("HS24", [93, 2674, 10, 47]),
    ("HS29", [311, 4885, 22, 54]),
    ("HS30", [113, 1304, 14, 59]),
    ("HS35", [116, 2532, 15, 66]),
    ("HS65", [202, 3683, 23, 60]),
];

/// The quoted counts hold with a margin: each method reaches 1e-4 within
/// 1.5 × its quoted evaluations (a count that grows past that is a
/// regression; one that shrinks is welcome and the table is re-printed).
#[test]
fn evaluation_counts_hold_the_quoted_table() {
    let methods = [
        Method::NelderMead,
        Method::Pso,
        Method::Surrogate,
        Method::Hybrid,
    ];
    let problems = all();
    for (name, counts) in HS_COUNTS {
        let p = problems
            .iter()
            .find(|p| p.name == name)
            .expect("problem in the suite");
        for (method, quoted) in methods.into_iter().zip(counts) {
            let r = optimize(p, &reference_settings(method, p), None).expect("valid settings");
            let hit = r
                .history
                .iter()
                .position(|h| {
                    h.outcome.is_ok()
                        && (p.g)(&h.x).iter().all(|&g| g >= 0.0)
                        && p.solved(-(p.f)(&h.x), TOL)
                })
                .map(|i| i + 1);
            let limit = quoted + quoted / 2;
            assert!(
                hit.is_some_and(|n| n <= limit),
                "{method} on {name}: first hit {hit:?}, quoted {quoted}, limit {limit}"
            );
        }
    }
}

#[test]
fn reference_optima_are_consistent() {
    for p in all() {
        let e = p.evaluate(&p.x_star).expect("evaluates");
        assert!(
            (-e.objective - p.f_star).abs() <= 1e-6 * p.f_star.abs(),
            "{}",
            p.name
        );
        assert!(
            e.violation() <= 1e-6,
            "{}: x* violates by {}",
            p.name,
            e.violation()
        );
        let (l, u) = p.bounds();
        assert!(p
            .start
            .iter()
            .zip(l.iter().zip(&u))
            .all(|(x, (l, u))| l <= x && x <= u));
    }
}

/// Counts calls and remembers the points, to check memoisation.
struct Counting {
    inner: HsProblem,
    calls: AtomicUsize,
    seen: Mutex<Vec<Vec<u64>>>,
}

impl ConstrainedProblem for Counting {
    type Error = String;
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.inner.bounds()
    }
    fn num_constraints(&self) -> usize {
        self.inner.num_constraints()
    }
    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, String> {
        self.calls.fetch_add(1, Ordering::SeqCst);
        if let Ok(mut seen) = self.seen.lock() {
            seen.push(x.iter().map(|v| v.to_bits()).collect());
        }
        self.inner.evaluate(x)
    }
}

#[test]
fn evaluations_are_memoised_and_observed() {
    for method in Method::ALL {
        let p = Counting {
            inner: test_problems_hs35(),
            calls: AtomicUsize::new(0),
            seen: Mutex::new(Vec::new()),
        };
        let observed = AtomicUsize::new(0);
        let observer = |_: &Record| {
            observed.fetch_add(1, Ordering::SeqCst);
        };
        let s = Settings {
            method,
            budget: 300,
            start: Some(vec![0.5; 3]),
            ..Settings::default()
        };
        let r = optimize(&p, &s, Some(&observer)).expect("runs");
        let calls = p.calls.load(Ordering::SeqCst);
        assert_eq!(calls, r.evaluations, "{method}");
        assert_eq!(observed.load(Ordering::SeqCst), r.evaluations, "{method}");
        let mut seen = p.seen.into_inner().expect("lock");
        let n = seen.len();
        seen.sort();
        seen.dedup();
        assert_eq!(seen.len(), n, "{method}: a point was evaluated twice");
    }
}

fn test_problems_hs35() -> HsProblem {
    flapopt::optimize::test_problems::hs35()
}

/// HS35, but the evaluation fails (Err) for x₁ + x₂ > 2.5 and panics for
/// x₃ > 8.
struct Failing(HsProblem);

impl ConstrainedProblem for Failing {
    type Error = String;
    fn dimension(&self) -> usize {
        3
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.0.bounds()
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, String> {
        if x[2] > 8.0 {
            panic!("simulated crash");
        }
        if x[0] + x[1] > 2.5 {
            return Err("no periodic state".into());
        }
        self.0.evaluate(x)
    }
}

#[test]
fn failures_are_recorded_not_panics() {
    for method in Method::ALL {
        let p = Failing(test_problems_hs35());
        let s = Settings {
            method,
            budget: 400,
            seed: 3,
            start: Some(vec![0.5; 3]),
            ..Settings::default()
        };
        let r = optimize(&p, &s, None).expect("runs despite failures");
        let failures: Vec<&Record> = r.history.iter().filter(|h| h.outcome.is_err()).collect();
        if method == Method::Pso || method == Method::Hybrid {
            assert!(
                !failures.is_empty(),
                "{method}: swarm should hit the failing region"
            );
        }
        for f in &failures {
            let reason = f.outcome.as_ref().expect_err("failure");
            assert!(
                *reason == Failure::Problem("no periodic state".into())
                    || *reason == Failure::Panicked,
                "{reason}"
            );
            assert!(!f.is_feasible());
        }
        let best = r.best_record().expect("a feasible point");
        assert!(best.outcome.is_ok());
        // The optimum (4/3, 7/9, 4/9) lies in the working region.
        if method != Method::Pso {
            let f = -best.objective().expect("value");
            assert!((f - 1.0 / 9.0).abs() < 1e-3, "{method}: f = {f}");
        }
    }
}

#[test]
fn budget_is_respected_exactly() {
    for method in Method::ALL {
        for budget in [1, 2, 7, 33] {
            let p = flapopt::optimize::test_problems::hs65();
            let s = Settings {
                method,
                budget,
                start: Some(p.start.clone()),
                ..Settings::default()
            };
            let r = optimize(&p, &s, None).expect("runs");
            assert!(
                r.evaluations <= budget,
                "{method} used {} > {budget}",
                r.evaluations
            );
            if method != Method::Pso {
                // Only PSO may leave budget unused (whole swarms only).
                assert_eq!(r.evaluations, budget, "{method}");
                assert_eq!(r.stop_reason, StopReason::Budget, "{method}");
            }
        }
    }
}

/// x₁ + x₂ ≥ 3 and x₁ + x₂ ≤ 1 on [0, 1]²: no feasible point.
struct Infeasible;

impl ConstrainedProblem for Infeasible {
    type Error = String;
    fn dimension(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 2], vec![1.0; 2])
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, String> {
        Ok(Evaluation {
            objective: x[0] - x[1],
            constraints: vec![x[0] + x[1] - 3.0, 1.0 - x[0] - x[1] + 0.0 * x[0]],
        })
    }
}

#[test]
fn infeasible_problem_reports_least_violation() {
    for method in Method::ALL {
        let s = Settings {
            method,
            budget: 200,
            ..Settings::default()
        };
        let r = optimize(&Infeasible, &s, None).expect("runs");
        assert!(r.best.is_none(), "{method}");
        let lv = r.least_violation_record().expect("some successful point");
        // The least max-violation is 1 (x₁ + x₂ = 2 → both violated by 1,
        // or at x₁ + x₂ = 1 the first by 2); it is ≥ 1 everywhere.
        assert!(lv.violation() >= 1.0 - 1e-12, "{method}");
        let min = r
            .history
            .iter()
            .map(Record::violation)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(lv.violation(), min, "{method}");
    }
}

/// A problem with arbitrary bounds, to test validation.
struct Boxed(Vec<f64>, Vec<f64>);

impl ConstrainedProblem for Boxed {
    type Error = String;
    fn dimension(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (self.0.clone(), self.1.clone())
    }
    fn num_constraints(&self) -> usize {
        0
    }
    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, String> {
        Ok(Evaluation {
            objective: -x[0] * x[0] - x[1] * x[1],
            constraints: vec![],
        })
    }
}

#[test]
fn bad_settings_are_errors() {
    let good = Boxed(vec![-1.0; 2], vec![1.0; 2]);
    let run = |p: &Boxed, s: Settings| optimize(p, &s, None).map(|_| ());
    let base = Settings::default();
    assert_eq!(
        run(
            &good,
            Settings {
                budget: 0,
                ..base.clone()
            }
        ),
        Err(OptError::ZeroBudget)
    );
    assert!(matches!(
        run(
            &good,
            Settings {
                start: Some(vec![0.0; 3]),
                ..base.clone()
            }
        ),
        Err(OptError::StartLength {
            expected: 2,
            got: 3
        })
    ));
    assert!(matches!(
        run(
            &good,
            Settings {
                start: Some(vec![0.0, 2.0]),
                ..base.clone()
            }
        ),
        Err(OptError::StartOutOfBounds { index: 1, .. })
    ));
    assert!(matches!(
        run(
            &good,
            Settings {
                start: Some(vec![f64::NAN, 0.0]),
                ..base.clone()
            }
        ),
        Err(OptError::StartOutOfBounds { index: 0, .. })
    ));
    assert!(matches!(
        run(&Boxed(vec![0.0, 1.0], vec![1.0, 1.0]), base.clone()),
        Err(OptError::InvalidBounds { index: 1, .. })
    ));
    assert!(matches!(
        run(
            &Boxed(vec![f64::NEG_INFINITY, 0.0], vec![1.0, 1.0]),
            base.clone()
        ),
        Err(OptError::InvalidBounds { index: 0, .. })
    ));
    assert!(matches!(
        run(&Boxed(vec![0.0], vec![1.0, 1.0]), base.clone()),
        Err(OptError::BoundsLength { .. })
    ));
    assert!(matches!(
        run(
            &good,
            Settings {
                tol: 0.0,
                ..base.clone()
            }
        ),
        Err(OptError::InvalidSetting(_))
    ));
    // Unconstrained problems are fine.
    assert!(run(&good, base).is_ok());
}

#[test]
fn method_names_round_trip() {
    for m in Method::ALL {
        assert_eq!(m.to_string().parse::<Method>(), Ok(m));
        let json = serde_json::to_string(&m).expect("serialises");
        assert_eq!(json, format!("\"{m}\""));
        assert_eq!(serde_json::from_str::<Method>(&json).expect("parses"), m);
    }
    let err = "newton".parse::<Method>().expect_err("unknown");
    let text = err.to_string();
    for m in Method::ALL {
        assert!(text.contains(m.name()), "{text}");
    }
    assert_eq!(StopReason::Budget.to_string(), "budget");
    assert_eq!(
        serde_json::to_string(&StopReason::Tolerance).expect("serialises"),
        "\"tolerance\""
    );
}

#[test]
fn pso_is_reproducible_with_a_seed() {
    let p = flapopt::optimize::test_problems::hs29();
    let run = |seed| {
        let s = Settings {
            method: Method::Pso,
            budget: 600,
            seed,
            ..Settings::default()
        };
        optimize(&p, &s, None).expect("runs")
    };
    let (a, b, c) = (run(7), run(7), run(8));
    assert_eq!(a.history, b.history);
    assert_eq!(a.best, b.best);
    assert_ne!(a.history, c.history);
}

#[test]
fn surrogate_is_frugal_on_a_noisy_wing_like_problem() {
    use flapopt::optimize::test_problems::WingLike;
    for n in [3, 4] {
        // Reference: the noise-free problem, solved by Nelder–Mead and
        // by the surrogate with large budgets; they must agree.
        let smooth = WingLike { n, noise: 0.0 };
        let reference = |method, budget| {
            let s = Settings {
                method,
                budget,
                tol: 1e-12,
                ..Settings::default()
            };
            let r = optimize(&smooth, &s, None).expect("runs");
            r.best_record()
                .and_then(Record::objective)
                .expect("feasible")
        };
        let f_nm = reference(Method::NelderMead, 4000);
        let f_sur = reference(Method::Surrogate, 300);
        assert!(
            (f_nm - f_sur).abs() < 1e-6 * f_nm.abs(),
            "{f_nm} vs {f_sur}"
        );
        // The noisy problem (relative noise 1e-3) within 60 evaluations.
        let noisy = WingLike { n, noise: 1e-3 };
        let s = Settings {
            method: Method::Surrogate,
            budget: 60,
            ..Settings::default()
        };
        let r = optimize(&noisy, &s, None).expect("runs");
        assert!(r.evaluations <= 60);
        let best = r.best_record().expect("feasible");
        let (lift, power) = noisy.smooth(&best.x);
        assert!(
            (lift - f_nm).abs() < 2e-3 * f_nm.abs(),
            "n = {n}: {lift} vs {f_nm}"
        );
        assert!(power > -1e-3, "n = {n}: power constraint {power}");
    }
}

/// Every evaluation fails.
struct AlwaysFails;

impl ConstrainedProblem for AlwaysFails {
    type Error = String;
    fn dimension(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 2], vec![1.0; 2])
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn evaluate(&self, _: &[f64]) -> Result<Evaluation, String> {
        Err("diverged".into())
    }
}

#[test]
fn all_failures_and_failing_starts_are_handled() {
    for method in Method::ALL {
        let s = Settings {
            method,
            budget: 50,
            ..Settings::default()
        };
        let r = optimize(&AlwaysFails, &s, None).expect("runs");
        assert!(r.evaluations <= 50 && r.evaluations > 0, "{method}");
        assert!(r.best.is_none() && r.least_violation.is_none(), "{method}");
        assert!(r.history.iter().all(|h| h.outcome.is_err()));
    }
    // HS35 from a start in its failing region (x₁ + x₂ > 2.5).
    for method in [Method::NelderMead, Method::Surrogate] {
        let s = Settings {
            method,
            budget: 400,
            start: Some(vec![2.0, 1.0, 0.0]),
            ..Settings::default()
        };
        let r = optimize(&Failing(test_problems_hs35()), &s, None).expect("runs");
        assert!(r.history[0].outcome.is_err(), "{method}");
        let f = -r
            .best_record()
            .and_then(Record::objective)
            .expect("feasible");
        assert!((f - 1.0 / 9.0).abs() < 1e-3, "{method}: f = {f}");
    }
}

#[test]
fn one_dimensional_and_unconstrained_problems_work() {
    /// max −(x − 0.3)² on [0, 1].
    struct OneD;
    impl ConstrainedProblem for OneD {
        type Error = String;
        fn dimension(&self) -> usize {
            1
        }
        fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
            (vec![0.0], vec![1.0])
        }
        fn num_constraints(&self) -> usize {
            0
        }
        fn evaluate(&self, x: &[f64]) -> Result<Evaluation, String> {
            Ok(Evaluation {
                objective: -(x[0] - 0.3).powi(2),
                constraints: vec![],
            })
        }
    }
    for method in Method::ALL {
        let s = Settings {
            method,
            budget: 300,
            ..Settings::default()
        };
        let r = optimize(&OneD, &s, None).expect("runs");
        let best = r.best_record().expect("feasible");
        assert!((best.x[0] - 0.3).abs() < 1e-2, "{method}: {:?}", best.x);
    }
}

/// An observer that returns `Break` stops every method: no new point is
/// reserved after the stop, and the run reports `interrupted`.
#[test]
fn an_observer_can_stop_the_run() {
    use flapopt::optimize::Runner;
    use std::ops::ControlFlow;
    for method in Method::ALL {
        let p = test_problems_hs35();
        let seen = AtomicUsize::new(0);
        let stop_after_five = |_: &Record| {
            if seen.fetch_add(1, Ordering::SeqCst) + 1 >= 5 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        let s = Settings {
            method,
            budget: 300,
            swarm_size: Some(4),
            start: Some(vec![0.5; 3]),
            ..Settings::default()
        };
        let r = Runner::new(&p, &s)
            .expect("valid")
            .observe(&stop_after_five)
            .run()
            .expect("runs");
        assert_eq!(r.stop_reason, StopReason::Interrupted, "{method}");
        // The stop comes with the 5th evaluation; only the rest of its batch
        // (at most 2n+1 = 7 points, the surrogate's initial design) may
        // still finish, nothing after it: 5 ≤ evaluations ≤ 4 + 7.
        assert!(
            (5..=11).contains(&r.evaluations),
            "{method}: {}",
            r.evaluations
        );
        assert_eq!(seen.load(Ordering::SeqCst), r.evaluations, "{method}");
    }
}
