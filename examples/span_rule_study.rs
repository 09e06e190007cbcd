//! The aerodynamic span integral (docs/numerics.md, *The span integral*):
//! L̄ and P̄ of the Gauss–Legendre rule at n points against the continuum
//! limit, Richardson over 400 and 800 midpoint strips (the midpoint rule's
//! error falls as N⁻²), on each shipped problem's design and random designs
//! in its `[optimize]` box; prints each design's relative errors and, per
//! n, the largest over all designs, and the largest multiplier's change
//! against the 50-strip midpoint rule (`cargo run --release --example
//! span_rule_study [designs per box]`, default 20).
use std::path::Path;

use flapopt::params::{Params, SpanRule};
use flapopt::problem::ProblemFile;
use flapopt::test_models::Lcg;

const POINTS: [usize; 8] = [4, 5, 6, 7, 8, 10, 12, 16];

/// A 64-bit LCG in [0, 1).
fn run(p: &Params, rule: SpanRule, n: usize) -> Option<flapopt::SimResult> {
    let mut q = p.clone();
    q.numerics.span_rule = rule;
    q.numerics.strips = n;
    q.numerics.allow_suspect = true;
    flapopt::simulate(&q).ok()
}

fn main() {
    let per_box: usize = std::env::args()
        .nth(1)
        .map_or(20, |a| a.parse().expect("a count"));
    // The files' `[optimize.variables]` boxes: k_α, k_φ (log), amplitude.
    let files = [
        (
            "hawkmoth_benchmark",
            [(1e-4, 3e-3, true), (3e-3, 0.3, true), (30.0, 80.0, false)],
        ),
        (
            "nano_hummingbird",
            [(2e-4, 1e-2, true), (1e-3, 1.0, true), (30.0, 80.0, false)],
        ),
        (
            "robobee",
            [(1e-6, 1e-4, true), (3e-6, 3e-3, true), (20.0, 80.0, false)],
        ),
    ];
    let mut worst = [[0.0f64; 3]; POINTS.len()];
    let mut designs = 0;
    let mut skipped = 0;
    let mut g = Lcg(26);
    for (file, boxes) in files {
        let path = format!("problems/{file}.toml");
        let pf = ProblemFile::load(Some(Path::new(&path)), &[]).unwrap_or_else(|e| panic!("{e}"));
        let base = pf.params.clone();
        println!("{file}: box {boxes:?}");
        for k in 0..=per_box {
            let mut p = base.clone();
            if k > 0 {
                let mut pick = |lo: f64, hi: f64, log: bool| {
                    let u = g.unit();
                    if log {
                        (lo.ln() + u * (hi.ln() - lo.ln())).exp()
                    } else {
                        lo + u * (hi - lo)
                    }
                };
                let [(a0, a1, al), (f0, f1, fl), (m0, m1, ml)] = boxes;
                p.hinge.k_alpha_nm_per_rad = pick(a0, a1, al);
                p.thorax.k_phi_nm_per_rad = pick(f0, f1, fl);
                p.drive.amplitude_deg = pick(m0, m1, ml);
            }
            let tag = format!(
                "  k_α {:.4e} k_φ {:.4e} {:.3}°",
                p.hinge.k_alpha_nm_per_rad, p.thorax.k_phi_nm_per_rad, p.drive.amplitude_deg
            );
            let (Some(m50), Some(m400), Some(m800)) = (
                run(&p, SpanRule::Midpoint, 50),
                run(&p, SpanRule::Midpoint, 400),
                run(&p, SpanRule::Midpoint, 800),
            ) else {
                println!("{tag}: no result at a midpoint rule, skipped");
                skipped += 1;
                continue;
            };
            designs += 1;
            let limit = |a: f64, b: f64| b + (b - a) / 3.0;
            let (l, pw) = (
                limit(m400.mean_lift_n, m800.mean_lift_n),
                limit(m400.mean_power_w, m800.mean_power_w),
            );
            let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
            let mut line = format!(
                "{tag}: L̄ {l:.6e} P̄ {pw:.6e}; midpoint 50: {:.1e} {:.1e}; gauss",
                rel(m50.mean_lift_n, l),
                rel(m50.mean_power_w, pw)
            );
            for (i, &n) in POINTS.iter().enumerate() {
                match run(&p, SpanRule::Gauss, n) {
                    Some(r) => {
                        let e = [
                            rel(r.mean_lift_n, l),
                            rel(r.mean_power_w, pw),
                            (r.stability.max_floquet_modulus - m50.stability.max_floquet_modulus)
                                .abs(),
                        ];
                        for (w, e) in worst[i].iter_mut().zip(e) {
                            *w = w.max(e);
                        }
                        line += &format!(" {n}: {:.1e} {:.1e} {:.1e};", e[0], e[1], e[2]);
                    }
                    None => {
                        line += &format!(" {n}: failed;");
                        worst[i] = [f64::INFINITY; 3];
                    }
                }
            }
            println!("{line}");
        }
    }
    println!("{designs} designs ({skipped} skipped: no result with a midpoint rule)");
    println!(
        "gauss points: largest relative error in L̄, in P̄; largest |Δ max|μ|| against midpoint 50"
    );
    for (n, w) in POINTS.iter().zip(worst) {
        println!("  {n:>2}: {:.2e} {:.2e} {:.2e}", w[0], w[1], w[2]);
    }
}
