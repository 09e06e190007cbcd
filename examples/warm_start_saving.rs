//! Would a sweep gain from starting each point from its neighbour's
//! periodic state? The benchmark (its own numerics) along three axes of
//! 20 points, one thread: every point from rest (what `flapopt sweep`
//! does) against a chain along the axis, each point warm-started
//! (`flapopt::simulate_from`) from its predecessor's periodic state,
//! falling back to rest where the warm search fails or ends on an
//! unstable orbit (Newton shooting converges to any periodic state near
//! its start, also one the wing would leave).
//!
//!     cargo run --release --example warm_start_saving
//!
//! Prints per axis: wall time from rest and warm and their ratio, the warm
//! searches that were discarded (failed or unstable), and the points whose
//! warm PL differs from rest by more than 1e-6 relative (another periodic
//! state: where two coexist, a warm point follows its neighbour's branch).

use std::time::Instant;

use flapopt::problem::sweep::Sweep;
use flapopt::problem::{parse_overrides, ProblemFile};
use flapopt::study::{Axis, Grid, Shard};
use flapopt::{simulate, simulate_from, PeriodicState};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let problem = ProblemFile::load(None, &parse_overrides::<&str>(&[])?)?;
    let load = std::fs::read_to_string("/proc/loadavg")?;
    let load: Vec<&str> = load.split_whitespace().take(3).collect();
    println!(
        "warm_start_saving: benchmark, 1 thread; load average {}",
        load.join(" ")
    );
    println!("| axis (20 points) | from rest (s) | warm chain (s) | speedup | warm searches discarded | other orbit |");
    println!("|---|---|---|---|---|---|");
    for x in [
        "k_alpha_nm_per_rad=1e-4..3e-3:20:log",
        "k_phi_nm_per_rad=3e-3..0.3:20:log",
        "amplitude_deg=30..80:20",
    ] {
        let grid = Grid::new(Axis::parse("--x", x)?, None)?;
        let sweep = Sweep::new(problem.clone(), "built-in", grid, Shard::ALL)?;
        let (mut t_rest, mut t_warm) = (0.0, 0.0);
        let (mut discarded, mut other) = (0, 0);
        let mut previous: Option<PeriodicState> = None;
        for i in 0..sweep.grid.points() {
            let p = sweep.point_params(i)?;
            let clock = Instant::now();
            let rest = simulate(&p);
            t_rest += clock.elapsed().as_secs_f64();
            let clock = Instant::now();
            let warm = previous
                .as_ref()
                .map(|s| simulate_from(&p, s))
                .and_then(|r| match r {
                    Ok(r) if r.stability.stable => Some(Ok(r)),
                    _ => {
                        discarded += 1;
                        None
                    }
                })
                .unwrap_or_else(|| simulate(&p));
            t_warm += clock.elapsed().as_secs_f64();
            if let (Ok(a), Ok(b)) = (&rest, &warm) {
                let (a, b) = (a.lift_per_power_n_per_w, b.lift_per_power_n_per_w);
                other += usize::from((a - b).abs() > 1e-6 * a.abs());
            }
            previous = warm.ok().map(|r| r.periodic_state);
        }
        println!(
            "| `{x}` | {t_rest:.2} | {t_warm:.2} | {:.2} | {discarded} | {other} |",
            t_rest / t_warm
        );
    }
    Ok(())
}
