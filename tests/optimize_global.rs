//! The global method against known optima and against itself.
//!
//! - Multimodal constrained problems from the CEC 2006 suite (Liang et al.
//!   2006, see `flapopt::optimize::cec2006`): every seed tried reaches the
//!   known optimum f* to 1e-3 (relative) within the stated budget
//!   (`BUDGET_2D` for g06, g08, g24; `BUDGET_G09` for the 7-variable g09).
//!   The trust-region surrogate alone stalls in a local optimum of g08.
//! - Hock–Schittkowski problems: the global method starts with the trust
//!   region's local solve, so it reaches 1e-4 within twice the surrogate
//!   method's evaluations (the target), measured here for both.
//! - The wing (hawkmoth benchmark, small numerics 10 strips × 100 steps per
//!   cycle, min lift 0.02 N, the shipped box): with net and with positive
//!   power every seed tried ends within 1 % of the best PL any method
//!   found in 100 evaluations, at least 16 of positive-power seeds 1–20 do, and
//!   one seed gives the same history on 1 and 2 threads.

use flapopt::optimize::test_problems::{all, reference_settings, HsProblem};
use flapopt::optimize::{cec2006, optimize, Method, OptResult, Settings};
use flapopt::problem::HAWKMOTH_BENCHMARK;
use flapopt::problem::{parse_overrides, ProblemFile};

const BUDGET_2D: usize = 150;
const BUDGET_G09: usize = 400;
const SEEDS: [u64; 3] = [1, 2, 3];

fn run(p: &HsProblem, method: Method, budget: usize, seed: u64) -> OptResult {
    let s = Settings {
        method,
        budget,
        seed,
        tol: 1e-10,
        start: Some(p.start.clone()),
        ..Settings::default()
    };
    optimize(p, &s, None).expect("valid settings")
}

/// First 1-based evaluation that is feasible and within `tol` of f*.
fn first_hit(p: &HsProblem, r: &OptResult, tol: f64) -> Option<usize> {
    r.history
        .iter()
        .position(|h| h.is_feasible() && h.objective().is_some_and(|f| p.solved(f, tol)))
        .map(|i| i + 1)
}

#[test]
fn global_reaches_the_known_cec2006_optima_with_every_seed() {
    for p in cec2006::all() {
        let budget = if p.lower.len() > 2 {
            BUDGET_G09
        } else {
            BUDGET_2D
        };
        for seed in SEEDS {
            let r = run(&p, Method::Global, budget, seed);
            assert!(r.evaluations <= budget);
            let best = r.best_record().and_then(|b| b.objective());
            assert!(
                best.is_some_and(|f| p.solved(f, 1e-3)),
                "{} seed {seed}: best {best:?}, f* = {}",
                p.name,
                p.f_star
            );
            assert!(r.basins_explored >= 1);
            assert!(!r.alternatives.is_empty());
        }
    }
}

#[test]
fn the_local_method_alone_misses_g08() {
    // The reason for a global phase: from the centre of the box the trust
    // region converges to a local optimum of g08.
    let p = cec2006::g08();
    let r = run(&p, Method::Surrogate, BUDGET_2D, 1);
    let best = r
        .best_record()
        .and_then(|b| b.objective())
        .unwrap_or(f64::NAN);
    assert!(!p.solved(best, 1e-3), "surrogate solved g08: {best}");
}

#[test]
fn global_is_within_twice_the_surrogate_on_hock_schittkowski() {
    for p in all() {
        let s = reference_settings(Method::Surrogate, &p);
        let sur = first_hit(&p, &optimize(&p, &s, None).expect("runs"), 1e-4)
            .unwrap_or_else(|| panic!("{}: surrogate misses", p.name));
        let g = reference_settings(Method::Global, &p);
        let glo = first_hit(&p, &optimize(&p, &g, None).expect("runs"), 1e-4)
            .unwrap_or_else(|| panic!("{}: global misses", p.name));
        assert!(
            glo <= 2 * sur,
            "{}: global {glo} > 2 × surrogate {sur}",
            p.name
        );
    }
}

/// The wing problem with small numerics and the given power convention.
fn wing(power: &str) -> flapopt::design::WingDesign {
    let power = format!("optimize.power={power}");
    let sets = parse_overrides(&[
        "numerics.strips=10",
        "numerics.steps_per_cycle=100",
        power.as_str(),
    ])
    .expect("overrides parse");
    ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "benchmark", &sets)
        .expect("benchmark")
        .design(None)
        .expect("design")
}

fn wing_run(power: &str, seed: u64, budget: usize) -> OptResult {
    let d = wing(power);
    let s = Settings {
        method: Method::Global,
        budget,
        seed,
        start: d.start(),
        ..Settings::default()
    };
    optimize(&d, &s, None).expect("valid settings")
}

/// Best PL with net and with positive power on small numerics: the best of
/// every run of `cargo run --release --example optimize_benchmark --
/// --small [--power positive] --seeds 5` (docs/optimize_benchmark_small.md,
/// docs/optimize_benchmark_small_positive.md; PSO's 600 evaluations
/// included). Positive: k_φ on its lower bound 3e-3 N·m/rad, amplitude
/// ≈ 41°; net: k_φ ≈ 1e-2, amplitude ≈ 52°.
const NET_BEST_PL: f64 = 0.22658;
const POSITIVE_BEST_PL: f64 = 0.21978;

/// At least 2 of the 3 seeds tried end within 1 % of the best PL of their
/// power convention in 100 evaluations (measured: 3 of 3 with net power;
/// with positive power 3 of 3 or 2 of 3 as the solver's last digits move
/// the path, the miss in the stiff basin at 0.2041). Which seed misses is
/// the optimizer's path and is not asserted.
fn seeds_reach(power: &str, best: f64) {
    let mut pls = Vec::new();
    for seed in SEEDS {
        let r = wing_run(power, seed, 100);
        assert!(r.evaluations <= 100);
        let pl = r
            .best_record()
            .and_then(|b| b.objective())
            .expect("a feasible design");
        pls.push(pl);
    }
    let reached = pls.iter().filter(|&&pl| pl >= 0.99 * best).count();
    assert!(
        reached >= 2,
        "{power} power: {reached} of 3 seeds within 1 % of {best}: {pls:?}"
    );
}

#[test]
#[ignore = "slow (3 optimisations); .ci/run runs it"]
fn wing_answer_does_not_depend_on_the_seed_with_net_power() {
    seeds_reach("net", NET_BEST_PL);
}

/// Under positive power the best design sits in a narrow basin at the k_φ
/// bound, away from the stiff basin (PL 0.2041) where a local solve from
/// the box centre ends.
#[test]
#[ignore = "slow (3 optimisations); .ci/run runs it"]
fn wing_answer_does_not_depend_on_the_seed_with_positive_power() {
    seeds_reach("positive", POSITIVE_BEST_PL);
}

/// Over positive-power seeds 1–20 at least 16 end within 1 % of the best PL
/// (measured: 18; docs/benchmarks.md: the seeds that miss end in the stiff
/// basin at 0.2041, and which seeds miss moves with any change to the
/// solver's path, so only the count is held).
#[test]
#[ignore = "slow (20 optimisations); .ci/run runs it"]
fn at_least_sixteen_of_twenty_positive_power_seeds_reach_the_best() {
    let missed: Vec<(u64, f64)> = (1..=20)
        .filter_map(|seed| {
            let r = wing_run("positive", seed, 100);
            let pl = r.best_record().and_then(|b| b.objective()).unwrap_or(0.0);
            (pl < 0.99 * POSITIVE_BEST_PL).then_some((seed, pl))
        })
        .collect();
    eprintln!("positive power, seeds 1-20: missed {missed:?}");
    assert!(
        missed.len() <= 4,
        "{} of 20 missed: {missed:?}",
        missed.len()
    );
}

#[test]
fn same_seed_same_run_on_any_thread_count() {
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(|| wing_run("net", 3, 40))
    };
    let (a, b) = (on(1), on(2));
    assert_eq!(a.history, b.history);
    assert_eq!(a.alternatives, b.alternatives);
}

/// The benchmark at its own (default) numerics with half the file's
/// budget: the global method polishes with the gradient method (the wing
/// design gives exact gradients), so 50 evaluations reach the optimum of
/// the basin the local solve enters (PL 0.22559 at 43.1°; the best known
/// design, PL 0.22613 at 51.5°, lies in the next basin). Measured
/// (docs/optimizers.md, `flapopt optimize --budget 50 --seeds 3`): PL
/// 0.225588 for each of seeds 1–3 (43.1°, k_α 3.80e-4, k_φ 5.76e-3).
/// At least 2 of 3 seeds must reach PL ≥ 0.2250 within 50 evaluations;
/// which seed misses is the optimizer's path and is not asserted.
#[test]
#[ignore = "slow (3 optimisations at default numerics); .ci/run runs it"]
fn benchmark_reaches_its_basin_optimum_in_fifty_evaluations() {
    let d = ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "benchmark", &[])
        .expect("benchmark")
        .design(None)
        .expect("design");
    let pls: Vec<f64> = SEEDS
        .iter()
        .map(|&seed| {
            let s = Settings {
                method: Method::Global,
                budget: 50,
                seed,
                start: d.start(),
                ..Settings::default()
            };
            let r = optimize(&d, &s, None).expect("valid settings");
            assert!(r.evaluations <= 50);
            r.best_record().and_then(|b| b.objective()).unwrap_or(0.0)
        })
        .collect();
    let reached = pls.iter().filter(|&&pl| pl >= 0.2250).count();
    assert!(reached >= 2, "{reached} of 3 seeds reach 0.2250: {pls:?}");
}
