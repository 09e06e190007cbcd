//! The stability verdict near the optima it decides: designs 1e-9 apart
//! (relative, in each design variable) get the same `stable` and nearly the
//! same largest multiplier, at the default optimum (benchmark, paper's
//! lossless plate) and the Nano Hummingbird optimum (its file's 2 %
//! structural damping, docs/numerics.md, *Structural damping and the
//! verdict*).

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
/// cycle, and 0.5041 at 400) moves by at most 1.2e-8 (benchmark) and
/// 4.9e-10 (Nano Hummingbird) over the ±1e-9 steps, asserted below 2e-7;
/// `stable` does not change.
#[test]
fn no_flip_of_the_verdict_between_designs_1e_9_apart() {
    for (name, x) in [
        ("hawkmoth_benchmark.toml", [3.7652e-4, 5.8294e-3, 43.705]),
        ("nano_hummingbird.toml", [1.3076e-3, 1.5822e-2, 52.579]),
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
