//! Structural damping (docs/model.md §5.1) against the step: at the three
//! optima of docs/numerics.md (*Structural damping and the verdict*), for
//! ζ_s = 0, 0.5, 1, 2 and 5 % and 200/400/800/1600 steps per cycle, prints
//! L̄, P̄, D̄_s and the largest Floquet multiplier (`cargo run --release
//! --example damping_study`; the vehicle files are read from `problems/`).
use std::path::Path;

use flapopt::problem::ProblemFile;

fn main() {
    let designs = [
        (
            "50-strip benchmark optimum",
            "problems/hawkmoth_benchmark.toml",
            3.7652e-4,
            5.8294e-3,
            43.705,
        ),
        (
            "50-strip Nano Hummingbird optimum",
            "problems/nano_hummingbird.toml",
            1.3076e-3,
            1.5822e-2,
            52.579,
        ),
        (
            "RoboBee optimum",
            "problems/robobee.toml",
            3.84e-6,
            3.37e-5,
            20.0,
        ),
    ];
    for (name, file, k_alpha, k_phi, amplitude) in designs {
        let mut p = ProblemFile::load(Some(Path::new(file)), &[])
            .unwrap_or_else(|e| panic!("{file}: {e}"))
            .params;
        p.hinge.k_alpha_nm_per_rad = k_alpha;
        p.thorax.k_phi_nm_per_rad = k_phi;
        p.drive.amplitude_deg = amplitude;
        println!("{name} (k_α {k_alpha:e}, k_φ {k_phi:e}, {amplitude}°)");
        println!("  ζ_s     steps  L̄ (N)        P̄ (W)        D̄_s (W)     max |μ|");
        for zeta in [0.0, 0.005, 0.01, 0.02, 0.05] {
            for steps in [200, 400, 800, 1600] {
                let mut q = p.clone();
                q.wing.structural_damping_ratio = zeta;
                q.numerics.steps_per_cycle = steps;
                q.numerics.allow_suspect = true;
                match flapopt::simulate(&q) {
                    Ok(r) => println!(
                        "  {:<6} {steps:>6}  {:.6e}  {:.6e}  {:.3e}   {:.4}{}",
                        format!("{:.1}%", zeta * 100.0),
                        r.mean_lift_n,
                        r.mean_power_w,
                        r.mean_structural_dissipation_w,
                        r.stability.max_floquet_modulus,
                        if r.stats.steps_per_cycle != steps {
                            format!(" (at {} steps)", r.stats.steps_per_cycle)
                        } else {
                            String::new()
                        }
                    ),
                    Err(e) => println!("  {:.1}% {steps:>6}  failed: {e}", zeta * 100.0),
                }
            }
        }
    }
}
