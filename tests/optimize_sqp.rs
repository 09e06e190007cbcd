//! The gradient-based SQP method (`Method::Sqp`): on the Hock–Schittkowski
//! problems with their analytic gradients (`test_problems::analytic`), and
//! on the benchmark wing with its exact design gradients.

use flapopt::optimize::test_problems::{analytic, reference_settings, Analytic};
use flapopt::optimize::{optimize, Method, OptResult, Settings, StopReason};
use flapopt::problem::{ProblemFile, HAWKMOTH_BENCHMARK};

/// Relative accuracy of the objective the counts are measured to.
const TOL: f64 = 1e-6;
/// Largest constraint violation a counted point may have (SQP iterates
/// meet an active constraint to rounding, from either side).
const FEASIBLE: f64 = 1e-8;

fn run(a: &Analytic) -> OptResult {
    optimize(a, &reference_settings(Method::Sqp, &a.problem), None).expect("valid settings")
}

/// Evaluations to the first point within `TOL` of f* and `FEASIBLE` of
/// feasibility (the rule of scripts/slsqp_hs.py).
fn first_hit(a: &Analytic, r: &OptResult) -> Option<usize> {
    let p = &a.problem;
    r.history
        .iter()
        .position(|h| {
            h.outcome.is_ok()
                && (p.g)(&h.x).iter().all(|&g| g >= -FEASIBLE)
                && p.solved(-(p.f)(&h.x), TOL)
        })
        .map(|i| i + 1)
}

/// SciPy 1.17.1's SLSQP on the same problems, gradients, boxes and starts:
/// its evaluations (nfev) to the first point within 1e-6 of f* and 1e-8
/// of feasibility, recorded from `sh scripts/slsqp_hs.sh` (docs/optimizers.md,
/// *sqp: measurements*; the script runs in no test).
const SLSQP: [(&str, usize); 7] = [
    ("HS18", 9),
    ("HS21", 3),
    ("HS24", 5),
    ("HS29", 11),
    ("HS30", 11),
    ("HS35", 7),
    ("HS65", 9),
];

/// sqp needs at most one evaluation more than SLSQP to 1e-6, on any
/// problem and in all (measured: as many on six, 56 against 55; HS29 12
/// against 11, the last step's linearisation error of its curved
/// constraint, 1.1e-8, just above the feasibility rule: SLSQP's steps
/// from its 8th point leave its linearisation g + ∇gᵀd at 5e-6 to 3e-5,
/// not 0, and its 11th point lands inside by 1.8e-5; docs/optimizers.md);
/// the KKT test filed at the final iterate passes to 1e-5 (measured ≤
/// 1.1e-8).
#[test]
fn sqp_solves_hs_to_1e6_as_fast_as_slsqp_and_passes_kkt() {
    let (mut ours, mut theirs) = (0, 0);
    for a in analytic() {
        let r = run(&a);
        let name = a.problem.name;
        let (_, slsqp) = SLSQP
            .iter()
            .find(|(n, _)| *n == name)
            .copied()
            .expect("recorded");
        let hit = first_hit(&a, &r);
        assert!(
            hit.is_some_and(|h| h <= slsqp + 1),
            "{name}: first hit {hit:?}, SLSQP {slsqp} ({} evaluations, {})",
            r.evaluations,
            r.stop_reason
        );
        ours += hit.unwrap_or(usize::MAX / 16);
        theirs += slsqp;
        let kkt = r.kkt.as_ref().expect("sqp files its KKT test");
        assert!(kkt.residual() <= 1e-5, "{name}: {kkt:?}");
        println!(
            "{name}: first hit {hit:?} (SLSQP {slsqp}), {} evaluations, {} gradients, KKT {:.1e}",
            r.evaluations,
            r.gradients,
            kkt.residual()
        );
    }
    println!("in all: sqp {ours}, SLSQP {theirs}");
    assert!(ours <= theirs + 1, "sqp {ours} against SLSQP {theirs}");
}

/// The multipliers sqp reports are the known ones: HS18 λ = (0.2, 0) and
/// HS35 λ = 2/9 (KKT at x*: ∇f = Σ λ∇g; tests/optimize_gradients.rs
/// solves for them), to 1e-6.
#[test]
fn sqp_multipliers_are_the_known_ones() {
    for (name, want) in [("HS18", vec![0.2, 0.0]), ("HS35", vec![2.0 / 9.0])] {
        let a = analytic()
            .into_iter()
            .find(|a| a.problem.name == name)
            .expect("problem");
        let kkt = run(&a).kkt.expect("filed");
        for (got, want) in kkt.multipliers.iter().zip(&want) {
            assert!((got - want).abs() <= 1e-6, "{name}: λ {got} vs {want}");
        }
    }
}

/// Without gradients (forward differences through the runner, one
/// evaluation per variable and iterate) sqp's final iterate on HS35 and
/// HS65 is within 1e-4 of f* and 1e-6 of feasibility (measured: HS65
/// violation 3.3e-7, the differences' O(h) error keeps it off the curved
/// constraint), every difference in the history and the budget.
#[test]
fn sqp_differences_a_problem_without_gradients() {
    for p in [
        flapopt::optimize::test_problems::hs35(),
        flapopt::optimize::test_problems::hs65(),
    ] {
        let s = Settings {
            method: Method::Sqp,
            budget: 200,
            start: Some(p.start.clone()),
            ..Settings::default()
        };
        let r = optimize(&p, &s, None).expect("runs");
        assert_eq!(r.gradients, 0, "{}", p.name);
        let last = &r.history[r.kkt.as_ref().expect("filed").index];
        let f = last.objective().expect("evaluated");
        assert!(
            p.solved(f, 1e-4),
            "{}: f {} after {} ({})",
            p.name,
            -f,
            r.evaluations,
            r.stop_reason
        );
        assert!(
            last.violation() <= 1e-6,
            "{}: violation {}",
            p.name,
            last.violation()
        );
    }
}

fn benchmark(sets: &[&str]) -> flapopt::design::WingDesign {
    let o = flapopt::problem::parse_overrides(sets).expect("overrides");
    ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "benchmark", &o)
        .expect("parses")
        .design(None)
        .expect("design")
}

/// The benchmark from the file's start (the box centre): sqp converges on
/// the KKT test (measured residual 9.9e-7) in ≤ 24 evaluations (measured
/// 16) to the local optimum of the basin it starts in, PL 0.20847 at 75.5°
/// (the best design any method finds, PL 0.22613 at 51.5°, lies in another
/// basin). The lift multiplier is the price of lift: its dPL/dL_min
/// (measured −0.672 (N/W)/N) equals the central difference of sqp's optima
/// at L_min = 0.0198 and 0.0202 N (measured −0.672) within 3 %.
#[test]
#[ignore = "three wing optimisations, about 15 s on 2 cores (ignored by cargo test; CI runs ignored tests)"]
fn sqp_on_the_benchmark_converges_and_prices_lift() {
    let solve = |lift: &str| {
        let d = benchmark(&[&format!("optimize.min_lift_n={lift}")]);
        let s = Settings {
            method: Method::Sqp,
            budget: 40,
            ..Settings::default()
        };
        let r = optimize(&d, &s, None).expect("runs");
        let pl = r
            .best_record()
            .and_then(|b| b.objective())
            .expect("feasible");
        (d, r, pl)
    };
    let (d, r, pl) = solve("0.02");
    assert_eq!(r.stop_reason, StopReason::Converged);
    assert!(r.evaluations <= 24, "{} evaluations", r.evaluations);
    assert!((pl - 0.20847).abs() <= 1e-3 * 0.20847, "PL {pl}");
    let kkt = r.kkt.as_ref().expect("filed");
    assert!(kkt.residual() <= 1e-6, "{kkt:?}");
    assert!(d.constraints()[0].name() == "min_lift_n");
    let price = -kkt.multipliers[0] / 0.02;
    let (_, _, low) = solve("0.0198");
    let (_, _, high) = solve("0.0202");
    let difference = (high - low) / 0.0004;
    assert!(
        (price - difference).abs() <= 0.03 * difference.abs(),
        "price {price}, difference {difference}"
    );
}

/// From a start in the basin of the best design any method finds (k_α
/// 4e-4, k_φ 6e-3, 45°; the global method's best is PL 0.22613 at 51.5°),
/// sqp is within 0.1 % of it in ≤ 32 evaluations (measured 23, converged).
#[test]
#[ignore = "one wing optimisation, about 8 s"]
fn sqp_in_the_best_basin_reaches_the_best_design() {
    let d = benchmark(&[
        "optimize.variables.k_alpha_nm_per_rad.start=4e-4",
        "optimize.variables.k_phi_nm_per_rad.start=6e-3",
        "optimize.variables.amplitude_deg.start=45",
    ]);
    let s = Settings {
        method: Method::Sqp,
        budget: 40,
        start: d.start(),
        ..Settings::default()
    };
    let r = optimize(&d, &s, None).expect("runs");
    let hit = r
        .history
        .iter()
        .position(|h| h.is_feasible() && h.objective().is_some_and(|f| f >= 0.22613 * (1.0 - 1e-3)))
        .map(|i| i + 1);
    assert!(
        hit.is_some_and(|h| h <= 32),
        "first within 0.1 %: {hit:?} ({} evaluations, {})",
        r.evaluations,
        r.stop_reason
    );
}

/// A run resumed from the first records of an earlier one (`--resume`:
/// the gradients are computed again, the evaluations replayed) is the
/// uninterrupted run, record for record.
#[test]
fn a_resumed_sqp_run_is_the_uninterrupted_run() {
    for a in analytic() {
        let s = reference_settings(Method::Sqp, &a.problem);
        let full = run(&a);
        let recorded: Vec<_> = full.history[..full.history.len() / 2]
            .iter()
            .map(|r| (r.x.clone(), r.outcome.clone()))
            .collect();
        let resumed = flapopt::optimize::Runner::new(&a, &s)
            .expect("valid")
            .replay(recorded)
            .run()
            .expect("runs");
        assert_eq!(resumed.history, full.history, "{}", a.problem.name);
        assert_eq!(resumed.kkt, full.kkt, "{}", a.problem.name);
    }
}
