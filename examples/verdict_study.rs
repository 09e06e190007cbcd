//! The stability verdict against the step (docs/numerics.md, *The
//! verdict's convergence*).
//!
//! `cargo run --release --example verdict_study -- diagnose` prints, at the
//! optima of docs/numerics.md and at ζ_s = 0 and the file's damping (2 %
//! where the file has none), for 200 to 3200 steps per cycle: the largest
//! multiplier (in-plane pair excluded), its phase per cycle, its
//! eigenvector's shares by coordinate, the phases the trapezoidal rule
//! gives the structural modes at rest, and the observed order and
//! Richardson estimate of |μ|. `-- diagnose FILE K_ALPHA K_PHI AMPLITUDE`
//! does the same at one design of `problems/FILE.toml`.
//!
//! `-- converge FILE K_ALPHA K_PHI AMPLITUDE` prints the levels and the
//! step-converged value of one design.
//!
//! `cargo run --release --example verdict_study -- target [PER_BOX]` takes
//! PER_BOX (20) designs uniform in the unit box of each shipped file's
//! `[optimize.variables]` (seeded), and compares the verdict `simulate`
//! reports at the file's settings with the step-converged value: the
//! largest multiplier at N that is unchanged to 0.005 at 2N and 4N, N from
//! the file's steps doubled up to 16 times them (shooting warm-started from
//! the coarser orbit). Where the undamped file has none, the same at 2 %
//! structural damping.
use std::f64::consts::PI;
use std::path::Path;

use flapopt::integrate::floquet::{analyse, eigenpairs};
use flapopt::integrate::periodic::{steady_state_from, Scale};
use flapopt::physics::dof::NAMES;
use flapopt::physics::model::Model;
use flapopt::physics::modes::modes_at_rest;
use flapopt::physics::{DofVec, NDOF};
use flapopt::problem::ProblemFile;
use flapopt::test_models::Lcg;
use flapopt::Params;

/// The largest multiplier of one orbit, in-plane pair excluded.
struct Largest {
    modulus: f64,
    /// arg μ / 2π, in (−½, ½].
    phase: f64,
    /// (|v_i|² + |v_{i̇}|²) / ‖v‖² of its eigenvector, by coordinate.
    shares: [f64; NDOF],
}

/// The orbit of `params` at `steps` per cycle (warm from `from`) and its
/// largest multiplier.
fn orbit(
    model: &Model,
    params: &Params,
    steps: usize,
    from: Option<&(DofVec, DofVec)>,
) -> Option<(Largest, (DofVec, DofVec))> {
    let mut set = flapopt::simulate::settings(params);
    set.steps_per_cycle = steps;
    let p = steady_state_from(model, &set, from).ok()?;
    let (m, _) = p.monodromy.as_ref()?;
    let m = Scale::of(model).monodromy(m);
    let s = analyse(&m);
    let pairs = eigenpairs(&m)?;
    // The eigenpair whose modulus is the verdict's (the in-plane pair
    // excluded by `analyse`).
    let (mu, v) = pairs
        .iter()
        .min_by(|a, b| {
            (a.0.norm() - s.max_floquet_modulus)
                .abs()
                .total_cmp(&(b.0.norm() - s.max_floquet_modulus).abs())
        })?
        .clone();
    let all = v.norm_squared().max(f64::MIN_POSITIVE);
    let shares = std::array::from_fn(|i| (v[i].norm_sqr() + v[NDOF + i].norm_sqr()) / all);
    Some((
        Largest {
            modulus: s.max_floquet_modulus,
            phase: mu.arg() / (2.0 * PI),
            shares,
        },
        p.start,
    ))
}

fn load(file: &str, design: Option<[f64; 3]>) -> (ProblemFile, Params) {
    let path = format!("problems/{file}.toml");
    let pf = ProblemFile::load(Some(Path::new(&path)), &[]).unwrap_or_else(|e| panic!("{e}"));
    let mut p = pf.params.clone();
    if let Some([a, f, m]) = design {
        p.hinge.k_alpha_nm_per_rad = a;
        p.thorax.k_phi_nm_per_rad = f;
        p.drive.amplitude_deg = m;
    }
    p.numerics.allow_suspect = true;
    (pf, p)
}

/// Observed order and Richardson limit from the last three of `mu` (steps
/// doubling).
fn richardson(mu: &[f64]) -> Option<(f64, f64)> {
    let [a, b, c] = mu.get(mu.len().checked_sub(3)?..)? else {
        return None;
    };
    let ratio = (b - a) / (c - b);
    let order = ratio.abs().log2();
    (ratio > 1.0).then(|| (order, c + (c - b) / (ratio - 1.0)))
}

fn diagnose(name: &str, file: &str, design: [f64; 3]) {
    let (_, base) = load(file, Some(design));
    let file_zeta = base.wing.structural_damping_ratio;
    println!(
        "{name} (problems/{file}.toml; k_α {:.4e}, k_φ {:.4e}, {:.3}°)",
        design[0], design[1], design[2]
    );
    for zeta in [0.0, if file_zeta > 0.0 { file_zeta } else { 0.02 }] {
        let mut p = base.clone();
        p.wing.structural_damping_ratio = zeta;
        let model = Model::new(&p).expect("valid");
        let f = p.drive.frequency_hz;
        let modes = modes_at_rest(&model).unwrap_or_default();
        println!(
            "  ζ_s {:.1} %; modes at rest (in vacuo) ω/2πf:",
            zeta * 100.0
        );
        for m in &modes {
            println!(
                "    {:>8.3} ({} {:.0} %), ωΔt at 400 steps {:.3}",
                m.omega / (2.0 * PI * f),
                NAMES[m.dominant],
                m.share * 100.0,
                m.omega / (f * 400.0)
            );
        }
        let mut moduli = Vec::new();
        let mut from = None;
        for steps in [200, 400, 800, 1600, 3200] {
            match orbit(&model, &p, steps, from.as_ref()) {
                Some((l, start)) => {
                    let shares: Vec<String> = (0..NDOF)
                        .filter(|&i| l.shares[i] >= 0.01)
                        .map(|i| format!("{} {:.0} %", NAMES[i], 100.0 * l.shares[i]))
                        .collect();
                    // The phase per cycle the trapezoidal rule gives each
                    // undamped mode of frequency ω: N · 2 atan(ωΔt/2) / 2π,
                    // folded into [0, ½].
                    let aliased: Vec<String> = modes
                        .iter()
                        .map(|m| {
                            let dt = 1.0 / (f * steps as f64);
                            let c = steps as f64 * 2.0 * (0.5 * m.omega * dt).atan() / (2.0 * PI);
                            format!("{:.3}", (c - c.round()).abs())
                        })
                        .collect();
                    println!(
                        "    N {steps:>5}: |μ| {:.4}, arg μ/2π {:+.3}; shares {}; trapezoidal phases of the modes {}",
                        l.modulus,
                        l.phase,
                        shares.join(", "),
                        aliased.join(" ")
                    );
                    moduli.push(l.modulus);
                    from = Some(start);
                }
                None => println!("    N {steps:>5}: no periodic orbit"),
            }
        }
        match richardson(&moduli) {
            Some((order, limit)) => {
                println!("    observed order {order:.2} (last three), Richardson |μ| {limit:.4}")
            }
            None => println!("    no monotone convergence over the last three"),
        }
    }
}

/// The step-converged largest multiplier (unchanged to 0.005 at 2N and
/// 4N), with every level's value.
fn converged(p: &Params) -> (Option<(usize, f64)>, Vec<String>) {
    let model = Model::new(p).expect("valid");
    let n0 = p.numerics.steps_per_cycle;
    let (mut levels, mut text, mut from) = (Vec::new(), Vec::new(), None);
    for k in 0..5 {
        let steps = n0 << k;
        match orbit(&model, p, steps, from.as_ref()) {
            Some((l, start)) => {
                text.push(format!("{steps}: {:.4}", l.modulus));
                levels.push((steps, l.modulus));
                from = Some(start);
            }
            None => {
                // Shooting finds no orbit: `simulate`'s fallbacks (Anderson,
                // plain marching) at these steps, where they keep them.
                let mut q = p.clone();
                q.numerics.steps_per_cycle = steps;
                match flapopt::simulate(&q) {
                    Ok(r)
                        if r.stats.steps_per_cycle == steps
                            && r.stability.verdict_steps == steps =>
                    {
                        text.push(format!(
                            "{steps}: {:.4} ({})",
                            r.stability.max_floquet_modulus,
                            r.status.solver.name()
                        ));
                        levels.push((steps, r.stability.max_floquet_modulus));
                    }
                    _ => text.push(format!("{steps}: none")),
                }
            }
        }
        if let [.., (n, a), (_, b), (_, c)] = levels[..] {
            if (b - a).abs() <= 0.005 && (c - a).abs() <= 0.005 {
                return (Some((n, c)), text);
            }
        }
    }
    (None, text)
}

fn target(per_box: usize) {
    let mut g = Lcg(26);
    let (mut total, mut met) = (0, 0);
    for file in ["hawkmoth_benchmark", "robobee", "nano_hummingbird"] {
        let (pf, base) = load(file, None);
        let spec = pf.optimize.expect("an [optimize] section");
        println!(
            "{file} (ζ_s {:.1} %)",
            base.wing.structural_damping_ratio * 100.0
        );
        println!("  design | reported (± error @ steps) | converged | levels");
        for _ in 0..per_box {
            let mut p = base.clone();
            for (var, vs) in &spec.variables {
                var.set(&mut p, vs.at_unit(g.unit()));
            }
            let tag = format!(
                "k_α {:.4e}, k_φ {:.4e}, {:.2}°",
                p.hinge.k_alpha_nm_per_rad, p.thorax.k_phi_nm_per_rad, p.drive.amplitude_deg
            );
            let started = std::time::Instant::now();
            let reported = flapopt::simulate(&p).ok().map(|r| r.stability);
            let (conv, levels) = converged(&p);
            let rep = reported.as_ref().map_or("failed".to_string(), |s| {
                format!(
                    "{:.4}{} @ {}{}",
                    s.max_floquet_modulus,
                    s.modulus_error
                        .map_or(String::new(), |e| format!(" ± {e:.3}")),
                    s.verdict_steps,
                    if s.resolved { "" } else { " unresolved" }
                )
            });
            let verdict = match (&reported, conv) {
                (Some(s), Some((_, c))) => {
                    total += 1;
                    let ok = (s.max_floquet_modulus - c).abs() <= 0.02;
                    met += usize::from(ok);
                    format!("{c:.4} ({})", if ok { "within 0.02" } else { "OFF" })
                }
                (None, Some((_, c))) => format!("{c:.4} (no report)"),
                (_, None) => "none".to_string(),
            };
            println!(
                "  {tag} | {rep} | {verdict} | {} [{:.1} s]",
                levels.join(", "),
                started.elapsed().as_secs_f64()
            );
            if conv.is_none() && p.wing.structural_damping_ratio == 0.0 {
                let mut q = p.clone();
                q.wing.structural_damping_ratio = 0.02;
                let damped = flapopt::simulate(&q).ok().map(|r| r.stability);
                let (dc, dl) = converged(&q);
                println!(
                    "    at ζ_s 2 %: reported {} | converged {} | {}",
                    damped.map_or("failed".to_string(), |s| format!(
                        "{:.4} @ {}",
                        s.max_floquet_modulus, s.verdict_steps
                    )),
                    dc.map_or("none".to_string(), |(_, c)| format!("{c:.4}")),
                    dl.join(", ")
                );
            }
        }
    }
    println!("{met} of {total} designs with a step-converged value are reported within 0.02 of it");
}

/// K_ALPHA K_PHI AMPLITUDE from the command line.
fn design_args(args: &[String]) -> [f64; 3] {
    std::array::from_fn(|i| args[i].parse().expect("a number"))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("target") => target(args.get(1).map_or(20, |a| a.parse().expect("a count"))),
        Some("converge") if args.len() == 5 => {
            let (_, p) = load(&args[1], Some(design_args(&args[2..])));
            let (c, levels) = converged(&p);
            println!("{}: converged {c:?}", levels.join(", "));
        }
        Some("diagnose") if args.len() == 5 => {
            diagnose("design", &args[1], design_args(&args[2..]));
        }
        Some("diagnose") => {
            for (name, file, design) in [
                (
                    "benchmark design",
                    "hawkmoth_benchmark",
                    [3.3617720e-4, 1.01936107e-2, 51.541654],
                ),
                (
                    "50-strip benchmark optimum",
                    "hawkmoth_benchmark",
                    [3.7652e-4, 5.8294e-3, 43.705],
                ),
                ("RoboBee optimum", "robobee", [3.8437822e-6, 3.3709176e-5, 20.0]),
                (
                    "Nano Hummingbird design near the stability boundary",
                    "nano_hummingbird",
                    [1.401308019763772e-3, 2.9964081856424178e-2, 55.98750434800276],
                ),
                (
                    "Nano Hummingbird, the better design",
                    "nano_hummingbird",
                    [1.3076015668073175e-3, 1.582155750236378e-2, 52.57851420309704],
                ),
            ] {
                diagnose(name, file, design);
            }
        }
        _ => eprintln!(
            "usage: verdict_study diagnose [FILE K_ALPHA K_PHI AMPLITUDE] | converge FILE K_ALPHA K_PHI AMPLITUDE | target [PER_BOX]"
        ),
    }
}
