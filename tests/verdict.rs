//! The stability verdict near the optima it decides: designs 1e-9 apart
//! (relative, in each design variable) get the same `stable` and nearly the
//! same largest multiplier, at the optima of the 50-strip rule of the
//! benchmark (paper's lossless plate) and the Nano Hummingbird, and the
//! RoboBee optimum (the vehicles at their files' 2 % structural damping,
//! docs/numerics.md, *Structural damping and the verdict*).

use std::path::Path;

use flapopt::params::Params;
use flapopt::problem::ProblemFile;

fn file(name: &str) -> Params {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("problems")
        .join(name);
    ProblemFile::load(Some(&path), &[])
        .unwrap_or_else(|e| panic!("{e}"))
        .params
}

/// `p` at (k_α, k_φ, amplitude) scaled by (1 + d) in variable `i` (none for
/// i = 3).
fn at(p: &Params, x: [f64; 3], i: usize, d: f64) -> Params {
    let mut q = p.clone();
    let s = |k: usize| if k == i { 1.0 + d } else { 1.0 };
    q.hinge.k_alpha_nm_per_rad = x[0] * s(0);
    q.thorax.k_phi_nm_per_rad = x[1] * s(1);
    q.drive.amplitude_deg = x[2] * s(2);
    q
}

/// Measured: the largest multiplier (0.8758, refined to 800 steps per
/// cycle; 0.5041 and 0.3427 at 400) moves by at most 1.2e-8 (benchmark),
/// 4.9e-10 (Nano Hummingbird) and 2.8e-9 (RoboBee, its optimum on the
/// amplitude's lower bound) over the ±1e-9 steps, asserted below 2e-7;
/// `stable` does not change.
#[test]
fn no_flip_of_the_verdict_between_designs_1e_9_apart() {
    for (name, x) in [
        ("hawkmoth_benchmark.toml", [3.7652e-4, 5.8294e-3, 43.705]),
        ("nano_hummingbird.toml", [1.3076e-3, 1.5822e-2, 52.579]),
        ("robobee.toml", [3.8437822e-6, 3.3709176e-5, 20.0]),
    ] {
        let p = file(name);
        let base = flapopt::simulate(&at(&p, x, 3, 0.0)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut worst = 0.0f64;
        for i in 0..3 {
            for d in [-1e-9, 1e-9] {
                let r =
                    flapopt::simulate(&at(&p, x, i, d)).unwrap_or_else(|e| panic!("{name}: {e}"));
                assert_eq!(
                    r.stability.stable, base.stability.stable,
                    "{name}: variable {i}, {d:e}"
                );
                worst = worst.max(
                    (r.stability.max_floquet_modulus - base.stability.max_floquet_modulus).abs(),
                );
            }
        }
        eprintln!(
            "{name}: max |μ| {:.6}, stable {}, largest change {worst:.1e}",
            base.stability.max_floquet_modulus, base.stability.stable
        );
        assert!(worst < 2e-7, "{name}: max |μ| moved by {worst:e}");
    }
}

/// The verdict's refinement is counted in `stats.verdict_refinement`, and
/// it is the solve that `simulate_from` runs by itself at twice the steps
/// from the same orbit, on the cycle map where the half-period search
/// handed the orbit over. At the benchmark's 43.1° design (k_α 3.8044e-4, k_φ
/// 5.7598e-3, 43.105°; an orbit the cycle map's shooting finds, |μ| 0.876
/// at 400 steps, inside the refinement band) one refinement at 800 steps
/// resolves it; measured 8 800 steps, 17 360 Newton iterations and 2 405
/// exact Jacobians (the half-period search first: 30 783 and 7 271).
#[test]
fn the_refinement_is_counted_and_shoots_on_the_cycle_map() {
    use flapopt::params::Acceleration;
    let p = at(
        &file("hawkmoth_benchmark.toml"),
        [
            3.8044328014298276e-4,
            5.7597677919230495e-3,
            43.10514081781239,
        ],
        3,
        0.0,
    );
    let r = flapopt::simulate(&p).expect("simulates");
    assert_eq!(
        r.status.solver,
        Acceleration::Shooting,
        "handed over to the cycle map"
    );
    assert_eq!(r.stability.verdict_steps, 800);
    let work = r.stats.verdict_refinement;
    assert_eq!(work.solves, 1);
    let mut fine = p.clone();
    fine.numerics.steps_per_cycle = 800;
    fine.numerics.acceleration = Acceleration::Shooting;
    let alone = flapopt::simulate_from(&fine, &r.periodic_state).expect("refines");
    assert_eq!(
        (
            work.cycles,
            work.steps,
            work.newton_iterations,
            work.jacobians
        ),
        (
            alone.stats.cycles,
            alone.stats.steps,
            alone.stats.newton_iterations,
            alone.stats.jacobians
        )
    );
    // Far from the boundary (the benchmark file's design, |μ| 0.699 at
    // 400 steps) nothing is refined and nothing is counted.
    let far = flapopt::simulate(&file("hawkmoth_benchmark.toml")).expect("simulates");
    assert!((far.stability.max_floquet_modulus - 0.6988).abs() < 1e-3);
    assert_eq!(far.stability.verdict_steps, 400);
    assert_eq!(far.stats.verdict_refinement, Default::default());
}
