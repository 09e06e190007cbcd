//! flapopt as a library: simulate the benchmark, change k_α, optimise the
//! springs for a lift requirement, and print the design with its L̄, P̄ and
//! PL. Uses only the public API (the items of the crate root).
//!
//!     cargo run --release --example library

use flapopt::{optimize, simulate, Error, Method, Params, ProblemFile, Settings};

fn main() -> Result<(), Error> {
    // 1. One simulation of the shipped benchmark (docs/model.md §6).
    let mut params = Params::hawkmoth_benchmark();
    let r = simulate(&params)?;
    println!(
        "benchmark:       L = {:.5} N, P = {:.5} W, PL = {:.4} N/W ({} cycles)",
        r.mean_lift_n, r.mean_power_w, r.lift_per_power_n_per_w, r.stats.cycles
    );

    // 2. A stiffer wing-root pitch spring.
    params.hinge.k_alpha_nm_per_rad = 7e-4;
    let r = simulate(&params)?;
    println!(
        "k_alpha = 7e-4:  L = {:.5} N, P = {:.5} W, PL = {:.4} N/W",
        r.mean_lift_n, r.mean_power_w, r.lift_per_power_n_per_w
    );

    // 3. The best springs for L ≥ 0.02 N over the benchmark's [optimize] box.
    let problem = ProblemFile::hawkmoth_benchmark();
    let design = problem.design(Some(0.02))?;
    let settings = Settings {
        method: Method::Surrogate,
        budget: 40,
        ..Settings::default()
    };
    let run = optimize(&design, &settings, None)?;
    let best = run
        .best_record()
        .and_then(|rec| design.result_at(&rec.x).map(|res| (rec, res)));
    match best {
        Some((rec, res)) => {
            println!("optimum after {} simulations:", run.evaluations);
            for ((var, _), value) in design.variables().iter().zip(design.to_physical(&rec.x)) {
                println!("  {:<20} {value:.4e}", var.key());
            }
            println!(
                "  L = {:.5} N, P = {:.5} W, PL = {:.4} N/W",
                res.mean_lift_n,
                design.power_of(&res),
                res.mean_lift_n / design.power_of(&res)
            );
        }
        None => println!("no simulation succeeded"),
    }
    Ok(())
}
