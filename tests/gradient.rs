//! The exact design gradients (`simulate_with_gradient`) against central
//! differences of `simulate` (docs/numerics.md, *Design gradients*).
//!
//! Each derivative is compared in elasticity form, p ∂q/∂p / q, against the
//! central differences at relative steps [`STEPS`] of the variable, where
//! two neighbouring quotients agree to [`CONVERGED`] of the largest
//! elasticity of that quantity (the difference quotient has converged; a
//! peak whose attaining sample moves within the step does not), to
//! [`AGREE`] of it. Coarse numerics (10 strips, 100 steps per cycle): the
//! gradient is that of the discrete cycle at any resolution, and the
//! periodic tolerance 1e-12 keeps the quotients' noise below 1e-8.

use flapopt::design::gradient::{orbit_gradient, Quantities};
use flapopt::{
    simulate_from, simulate_with_gradient, Acceleration, DesignVariable, Params, PeriodicState,
    ProblemFile, ThoraxModel,
};

/// The required agreement, relative to the largest elasticity of the
/// quantity (the target; measured: at most 8.5e-7, the rigid thorax, over
/// every case below).
const AGREE: f64 = 1e-5;
/// Two quotients at neighbouring steps this close (same scale) have converged.
const CONVERGED: f64 = 1e-6;
/// The relative steps of the study. At some steps a perturbed design's
/// search lands on a neighbouring orbit (coexisting orbits near the
/// resonances): its quotient then agrees with neither neighbour.
const STEPS: [f64; 4] = [1e-3, 1e-4, 1e-5, 1e-6];

fn coarse(mut p: Params) -> Params {
    p.numerics.strips = 10;
    p.numerics.steps_per_cycle = 100;
    p.numerics.periodic_tol = 1e-12;
    // Newton on the full cycle map from the warm start converges to the
    // orbit nearest the base one (the half-period search prefers the
    // symmetric orbit, which coexists with asymmetric ones here).
    p.numerics.acceleration = Acceleration::Shooting;
    p
}

fn vehicle(name: &str) -> Params {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("problems")
        .join(name);
    coarse(ProblemFile::load(Some(&path), &[]).unwrap().params)
}

/// The Nano Hummingbird at 100 steps has coexisting orbits so close that
/// the perturbed designs' searches land on different ones at every step of
/// the study; at 200 steps (20 strips) they do not.
fn nano_hummingbird() -> Params {
    let mut p = vehicle("nano_hummingbird.toml");
    p.numerics.steps_per_cycle = 200;
    p.numerics.strips = 20;
    p
}

fn set(p: &mut Params, v: DesignVariable, x: f64) {
    match v {
        DesignVariable::KAlpha => p.hinge.k_alpha_nm_per_rad = x,
        DesignVariable::KPhi => p.thorax.k_phi_nm_per_rad = x,
        DesignVariable::Amplitude => p.drive.amplitude_deg = x,
        DesignVariable::Frequency => p.drive.frequency_hz = x,
    }
}

/// Central differences of the quantities in v at relative step `rel`.
fn central(p: &Params, v: DesignVariable, x: f64, rel: f64, start: &PeriodicState) -> [f64; 7] {
    let h = rel * x;
    let at = |s: f64| {
        let mut q = p.clone();
        set(&mut q, v, x + s * h);
        Quantities::of(&simulate_from(&q, start).unwrap()).named()
    };
    let (a, b) = (at(1.0), at(-1.0));
    std::array::from_fn(|i| (a[i].1 - b[i].1) / (2.0 * h))
}

/// Check every derivative at `p`; returns the number of (variable,
/// quantity) pairs whose quotients converged and the largest relative
/// disagreement among them.
fn check(p: &Params) -> (usize, f64) {
    let (r, g) = simulate_with_gradient(p, &[]).unwrap();
    // The differentiated cycle is the reported one.
    for ((name, a), (_, b)) in g.values.named().iter().zip(Quantities::of(&r).named()) {
        assert!((a - b).abs() <= 1e-7 * b.abs(), "{name}: {a} vs {b}");
    }
    let values = g.values.named();
    let elastic = |i: usize, x: f64, d: f64| x * d / values[i].1;
    let exact: Vec<[f64; 7]> = g
        .derivatives
        .iter()
        .zip(&g.at)
        .map(|((_, d), &x)| std::array::from_fn(|i| elastic(i, x, d.named()[i].1)))
        .collect();
    let scale: [f64; 7] =
        std::array::from_fn(|i| exact.iter().map(|e| e[i].abs()).fold(0.0, f64::max));
    let (mut converged, mut worst) = (0, 0.0_f64);
    for (k, ((v, _), &x)) in g.derivatives.iter().zip(&g.at).enumerate() {
        if p.thorax.model == ThoraxModel::Rigid && *v == DesignVariable::KPhi {
            assert!(
                exact[k].iter().all(|e| *e == 0.0),
                "the rigid thorax has no k_φ"
            );
            continue;
        }
        let q: Vec<[f64; 7]> = STEPS
            .iter()
            .map(|&h| central(p, *v, x, h, &r.periodic_state))
            .collect();
        for i in 0..7 {
            let e: Vec<f64> = q.iter().map(|q| elastic(i, x, q[i])).collect();
            // The smallest step whose quotient agrees with the next larger.
            let Some(b) = e
                .windows(2)
                .rev()
                .find(|w| (w[0] - w[1]).abs() <= CONVERGED * scale[i])
            else {
                continue;
            };
            converged += 1;
            let d = (exact[k][i] - b[1]).abs() / scale[i];
            worst = worst.max(d);
            assert!(
                d <= AGREE,
                "{v:?} {}: exact {} vs central {}",
                values[i].0,
                exact[k][i],
                b[1]
            );
        }
    }
    (converged, worst)
}

/// The benchmark: every smooth quantity's quotient converges (the means
/// and ratios of 4 variables: 20 pairs at least).
#[test]
fn benchmark_gradient_matches_central_differences() {
    let (n, worst) = check(&coarse(Params::hawkmoth_benchmark()));
    assert!(n >= 20, "{n} converged");
    println!("benchmark: {n} pairs, worst {worst:.1e}");
}

/// The default half-period search: the gradient reuses the search's step
/// data of the first half cycle, the second half's seen through the
/// reflection, and agrees with central differences as the full cycle's
/// does, and with the gradients from step data built afresh: along the
/// kept states (`linearise`) and on a sensitivity cycle marched from the
/// periodic state from the default Newton starts, whose states differ
/// from the kept ones by the Newton tolerance (elasticities, relative to
/// each quantity's largest; measured: 1.5e-10 and 7.2e-8).
#[test]
fn half_period_gradient_matches_central_differences() {
    let mut p = coarse(Params::hawkmoth_benchmark());
    p.numerics.acceleration = Acceleration::HalfPeriod;
    let (r, g) = simulate_with_gradient(&p, &[]).unwrap();
    assert_eq!(r.status.solver, Acceleration::HalfPeriod);
    let kept = r.final_march.0.as_deref().unwrap();
    assert_eq!(kept.local.len(), 51, "the first half's step data are kept");
    let model = flapopt::physics::model::Model::new(&p).unwrap();
    let mut states = kept.clone();
    (states.local, states.matrices, states.monodromy) = (Vec::new(), Vec::new(), None);
    let at = &r.periodic_state;
    let linearised = orbit_gradient(&model, 100, at, Some(&states), &[]).unwrap();
    let marched = orbit_gradient(&model, 100, at, None, &[]).unwrap();
    // Each quantity's derivatives in elasticity form, against the largest.
    let elastic = |g: &flapopt::Gradient| -> Vec<[f64; 7]> {
        let q = g.values.named();
        g.derivatives
            .iter()
            .zip(&g.at)
            .map(|((_, d), x)| std::array::from_fn(|i| x * d.named()[i].1 / q[i].1))
            .collect()
    };
    let apart = |a: &[[f64; 7]], b: &[[f64; 7]]| {
        (0..7)
            .map(|i| {
                let big = b.iter().map(|e| e[i].abs()).fold(0.0, f64::max);
                a.iter()
                    .zip(b)
                    .map(|(a, b)| (a[i] - b[i]).abs() / big)
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
    };
    let kept = elastic(&g);
    for (name, other, most) in [
        ("linearised", elastic(&linearised), 1.5e-9),
        ("marched", elastic(&marched), 7e-7),
    ] {
        let d = apart(&kept, &other);
        println!("half-period: kept and {name} step data {d:.1e} apart");
        assert!(d <= most, "{name}: {d:e}");
    }
    let (n, worst) = check(&p);
    assert!(n >= 20, "{n} converged");
    println!("half-period: {n} pairs, worst {worst:.1e}");
}

/// The rigid thorax: the prescribed φ_w carries the amplitude and frequency.
#[test]
fn rigid_thorax_gradient_matches_central_differences() {
    let mut p = coarse(Params::hawkmoth_benchmark());
    p.thorax.model = ThoraxModel::Rigid;
    let (n, worst) = check(&p);
    assert!(n >= 15, "{n} converged");
    println!("rigid: {n} pairs, worst {worst:.1e}");
}

/// Near the primary φ_w resonance (k_φ = 3e-3, natural frequency 1.1–1.3 f,
/// docs/stiffness-study.md) and in the third-harmonic band (k_φ = 1.5e-2).
#[test]
fn near_resonance_gradients_match_central_differences() {
    for k_phi in [3e-3, 1.5e-2] {
        let mut p = coarse(Params::hawkmoth_benchmark());
        p.thorax.k_phi_nm_per_rad = k_phi;
        let (n, worst) = check(&p);
        assert!(n >= 20, "k_φ {k_phi}: {n} converged");
        println!("k_φ {k_phi}: {n} pairs, worst {worst:.1e}");
    }
}

#[test]
fn vehicle_gradients_match_central_differences() {
    for (name, p) in [
        ("robobee", vehicle("robobee.toml")),
        ("nano_hummingbird", nano_hummingbird()),
    ] {
        let (n, worst) = check(&p);
        assert!(n >= 20, "{name}: {n} converged");
        println!("{name}: {n} pairs, worst {worst:.1e}");
    }
}

/// The step study behind the docs (run with `CASE=robobee.toml STEPS=100
/// cargo test --release --test gradient step_study -- --ignored
/// --nocapture`; CASE `k3` is the benchmark at k_φ = 3e-3): per variable and
/// quantity, the exact derivative and the relative differences of the
/// central quotients at steps 1e-3 … 1e-6.
#[test]
#[ignore]
fn step_study() {
    let name = std::env::var("CASE").unwrap_or("robobee.toml".into());
    let steps: usize = std::env::var("STEPS").map_or(100, |s| s.parse().unwrap());
    let p = if name == "k3" {
        let mut p = coarse(Params::hawkmoth_benchmark());
        p.thorax.k_phi_nm_per_rad = 3e-3;
        p
    } else {
        vehicle(&name)
    };
    let mut p = p;
    p.numerics.steps_per_cycle = steps;
    p.numerics.strips = steps / 10;
    let (r, g) = simulate_with_gradient(&p, &[]).unwrap();
    println!("{:?}", r.status);
    for ((v, d), &x) in g.derivatives.iter().zip(&g.at) {
        println!("{v:?}");
        let rows: Vec<[f64; 7]> = [1e-3, 1e-4, 1e-5, 1e-6]
            .iter()
            .map(|&h| central(&p, *v, x, h, &r.periodic_state))
            .collect();
        for (i, (n, e)) in d.named().iter().enumerate() {
            println!(
                "  {n:32} {e:+.9e} {}",
                rows.iter()
                    .map(|q| format!("{:+.3e}", (q[i] - e) / e.abs().max(1e-300)))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
    }
}

mod common;

/// `simulate --gradient --format json`: the derivatives by variable and
/// quantity, the same numbers as the library's, and the elasticities.
#[test]
fn cli_gradient_json_matches_the_library() {
    let set = [
        "--set",
        "numerics.strips=10",
        "--set",
        "numerics.steps_per_cycle=100",
    ];
    let run =
        common::flapopt(&[&["simulate", "--gradient", "--format", "json"], &set[..]].concat());
    assert!(run.success, "{}", run.stderr);
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let mut p = Params::hawkmoth_benchmark();
    p.numerics.strips = 10;
    p.numerics.steps_per_cycle = 100;
    let (_, g) = simulate_with_gradient(&p, &[]).unwrap();
    for (i, (var, d)) in g.derivatives.iter().enumerate() {
        for (name, x) in d.named() {
            let json = v["gradient"][var.key()][name].as_f64().unwrap();
            assert!(
                (json - x).abs() <= 1e-12 * x.abs(),
                "{} {name}: {json} vs {x}",
                var.key()
            );
        }
        let e = v["elasticities"][var.key()].as_f64().unwrap();
        assert!((e - g.elasticity(i)).abs() <= 1e-12 * e.abs());
    }
    let text = common::flapopt(&[&["simulate", "--check-gradient"], &set[..]].concat());
    assert!(text.success, "{}", text.stderr);
    assert!(text.stdout.contains("gradient check"), "{}", text.stdout);
    // 4 variables × 7 quantities, each with its exact value and 3 steps.
    let rows = text
        .stdout
        .lines()
        .filter(|l| {
            l.trim_start().starts_with("k_alpha_nm_per_rad")
                || l.trim_start().starts_with("frequency_hz")
        })
        .count();
    assert_eq!(rows, 14, "{}", text.stdout);
}
