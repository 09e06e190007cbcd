//! What the exact design gradient costs on top of its evaluation, on a
//! shared machine: the benchmark (its own numerics, or with `--set`
//! overrides) evaluated alternately by `simulate` and by
//! `simulate_with_gradient` (all four variables), so that both meet the
//! same load, and the fastest and the median of each (the fastest is the
//! figure least moved by other jobs).
//!
//!     cargo run --release --example gradient_cost [-- ROUNDS [--set KEY=VALUE ...]]
//!
//! Prints the load average, then per kind the fastest and the median
//! wall time (ms) and the gradient's extra over the plain evaluation.

use std::time::Instant;

use flapopt::problem::{parse_overrides, ProblemFile};
use flapopt::{simulate, simulate_with_gradient};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let rounds: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(30);
    let sets: Vec<&str> = args
        .windows(2)
        .filter(|w| w[0] == "--set")
        .map(|w| w[1].as_str())
        .collect();
    let params = ProblemFile::load(None, &parse_overrides(&sets)?)?.params;
    let load = std::fs::read_to_string("/proc/loadavg")?;
    let load: Vec<&str> = load.split_whitespace().take(3).collect();
    println!(
        "gradient_cost: {rounds} rounds, load average {}",
        load.join(" ")
    );
    let (mut plain, mut with) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        let t = Instant::now();
        std::hint::black_box(simulate(&params)?);
        plain.push(t.elapsed().as_secs_f64() * 1e3);
        let t = Instant::now();
        std::hint::black_box(simulate_with_gradient(&params, &[])?);
        with.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let stats = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[0], v[v.len() / 2])
    };
    let ((pf, pm), (gf, gm)) = (stats(&mut plain), stats(&mut with));
    println!("simulate:               fastest {pf:.2} ms, median {pm:.2} ms");
    println!("simulate_with_gradient: fastest {gf:.2} ms, median {gm:.2} ms");
    println!(
        "extra: fastest {:+.1} %, median {:+.1} %",
        100.0 * (gf / pf - 1.0),
        100.0 * (gm / pm - 1.0)
    );
    Ok(())
}
