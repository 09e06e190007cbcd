//! Parallel speedup of a 2-D sweep: the same grid (k_α × amplitude,
//! small numerics) on 1 and on 2 worker threads, each timed twice (best
//! of two), in one process.
//!
//!     cargo run --release --example sweep_speedup [NX NY]
//!
//! Prints the wall and CPU times (CPU / wall = the cores actually
//! obtained), the speedup, and the load average before and after (the
//! machine may be shared).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use flapopt::problem::sweep::Sweep;
use flapopt::problem::{parse_overrides, ProblemFile};
use flapopt::study::{Axis, Grid, Shard};

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".to_string())
}

/// CPU seconds used by this process so far (user + system, Linux).
fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            // Fields after the ")" of the command name: utime is the 12th, stime the 13th.
            let rest = s.rsplit_once(')')?.1;
            let f: Vec<&str> = rest.split_whitespace().collect();
            Some((f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?) / 100.0)
        })
        .unwrap_or(f64::NAN)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let (nx, ny) = match args[..] {
        [nx, ny] => (nx, ny),
        _ => (4, 4),
    };
    let overrides = parse_overrides(&["numerics.strips=10", "numerics.steps_per_cycle=100"])?;
    let problem = ProblemFile::load(None, &overrides)?;
    let x = Axis::parse("--x", &format!("k_alpha_nm_per_rad=4e-4..1.5e-3:{nx}:log"))?;
    let y = Axis::parse("--y", &format!("amplitude_deg=45..65:{ny}"))?;
    let sweep = Sweep::new(problem, "built-in", Grid::new(x, Some(y))?, Shard::ALL)?;
    println!(
        "sweep_speedup: {nx} × {ny} = {} points, 10 strips; load average before: {}",
        sweep.grid.points(),
        load_average()
    );
    let time = |threads: usize| -> Result<(f64, f64, usize), Box<dyn std::error::Error>> {
        let failed = AtomicUsize::new(0);
        let start = Instant::now();
        let cpu = cpu_seconds();
        sweep
            .run(threads, &|p| {
                if p.outcome.is_err() {
                    failed.fetch_add(1, Ordering::Relaxed);
                }
                Ok::<(), std::convert::Infallible>(())
            })?
            .unwrap_or_else(|never| match never {});
        Ok((
            start.elapsed().as_secs_f64(),
            cpu_seconds() - cpu,
            failed.into_inner(),
        ))
    };
    let mut best = [f64::INFINITY; 2];
    for round in 0..2 {
        for (k, threads) in [1, 2].into_iter().enumerate() {
            let (t, cpu, failed) = time(threads)?;
            println!(
                "  round {round}, {threads} thread(s): {t:.2} s wall, {cpu:.2} s CPU \
                 ({:.2} cores obtained, {failed} failed points)",
                cpu / t
            );
            best[k] = best[k].min(t);
        }
    }
    println!(
        "best of two: 1 thread {:.2} s, 2 threads {:.2} s, speedup {:.2}; load average after: {}",
        best[0],
        best[1],
        best[0] / best[1],
        load_average()
    );
    Ok(())
}
