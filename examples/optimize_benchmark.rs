//! The optimizers on the wing: evaluations and wall time each method needs
//! to come within 1 % of the best lift per power any method finds, and the
//! parallel speedup of `pso` on 2 threads against 1.
//!
//! Problem: `problems/hawkmoth_benchmark.toml` as shipped (min_lift_n =
//! 0.02 over k_α, k_φ and amplitude; seed 1, no start: the box centre).
//!
//! `cargo run --release --example optimize_benchmark [-- --quick|--small] [--power positive] [--seeds N] [--out FILE]`
//! prints the markdown tables and writes them to `docs/optimize_benchmark.md`
//! (or FILE). `--quick` uses reduced numerics (12 strips, 200 steps per
//! cycle) instead of the file's (50, 400); its table is kept in
//! `docs/optimize_benchmark_quick.md` (`-- --quick --out` that file). The
//! full run with `--seeds 5` took 6 min 44 s on the shared 2-core machine
//! (load 1.4–3.6, Newton-shooting simulator), `--small` 2.3–2.7 min.
//! `--small` uses 10 strips and 100 steps per cycle (the tests' numerics);
//! `--power positive` sets `optimize.power`; the global method runs with
//! seeds 1..=N (`--seeds`, default 5), the others with seed 1, and the
//! target asks every global seed to come within 1 % of the best PL in the
//! table (the reference: the best of all these runs).

use std::fmt::Write as _;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use flapopt::WingDesign;
use flapopt::{optimize, Method, OptResult, Record, Settings};
use flapopt::{parse_overrides, ProblemFile};

/// The shipped benchmark problem file.
const HAWKMOTH_BENCHMARK: &str = include_str!("../problems/hawkmoth_benchmark.toml");

/// Simulation budget of each method in the table.
fn budget(method: Method) -> usize {
    match method {
        Method::NelderMead => 300,
        Method::Pso => 600,
        Method::Surrogate | Method::Hybrid => 60,
        Method::Sqp => 40,
        Method::Global => 100,
    }
}

/// Budget of the PSO runs timed on 1 and 2 threads (6 swarms of 15).
const SPEEDUP_BUDGET: usize = 90;

/// Accepted shortfall against the best PL found.
const REL: f64 = 0.01;

const QUICK: [&str; 2] = ["numerics.strips=12", "numerics.steps_per_cycle=200"];
const SMALL: [&str; 2] = ["numerics.strips=10", "numerics.steps_per_cycle=100"];

struct Options {
    quick: bool,
    small: bool,
    power: String,
    seeds: u64,
    out: String,
}

fn options() -> anyhow::Result<Options> {
    let mut o = Options {
        quick: false,
        small: false,
        power: "net".to_string(),
        seeds: 5,
        out: "docs/optimize_benchmark.md".to_string(),
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--quick" => o.quick = true,
            "--small" => o.small = true,
            "--power" => o.power = args.next().context("--power needs net or positive")?,
            "--seeds" => o.seeds = args.next().context("--seeds needs a number")?.parse()?,
            "--out" => o.out = args.next().context("--out needs a file name")?,
            _ => bail!(
                "unknown argument {a:?}; expected --quick, --small, --power P, --seeds N or --out FILE"
            ),
        }
    }
    Ok(o)
}

/// One timed optimizer run: the result and the wall time after each evaluation.
struct Timed {
    result: OptResult,
    at: Vec<Duration>,
    total: Duration,
}

fn run(design: &WingDesign, method: Method, budget: usize, seed: u64) -> anyhow::Result<Timed> {
    let settings = Settings {
        method,
        budget,
        seed,
        start: design.start(),
        ..Settings::default()
    };
    let t0 = Instant::now();
    let at = Mutex::new(Vec::new());
    let observe = |_: &Record| {
        at.lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(t0.elapsed())
    };
    let result = optimize(design, &settings, Some(&observe))?;
    let total = t0.elapsed();
    let at = at.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok(Timed { result, at, total })
}

/// Best feasible PL of a run.
fn best_pl(r: &OptResult) -> Option<f64> {
    r.best_record().and_then(Record::objective)
}

/// 1-based index of the first feasible evaluation with PL ≥ target.
fn first_within(r: &OptResult, target: f64) -> Option<usize> {
    r.history
        .iter()
        .position(|h| h.is_feasible() && h.objective().is_some_and(|f| f >= target))
        .map(|i| i + 1)
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".to_string())
}

/// Wall time of a PSO run in a pool of `threads`.
fn pso_on(design: &WingDesign, threads: usize) -> anyhow::Result<Duration> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    Ok(pool
        .install(|| run(design, Method::Pso, SPEEDUP_BUDGET, 1))?
        .total)
}

fn main() -> anyhow::Result<()> {
    let o = options()?;
    let mut sets: Vec<String> = match (o.quick, o.small) {
        (true, _) => QUICK.map(String::from).to_vec(),
        (false, true) => SMALL.map(String::from).to_vec(),
        (false, false) => Vec::new(),
    };
    sets.push(format!("optimize.power={}", o.power));
    let problem = ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "hawkmoth", &parse_overrides(&sets)?)?;
    let design = problem.design(None)?;
    let numerics = &problem.params.numerics;
    let load_before = load_average();

    let mut runs = Vec::new();
    let cases = Method::ALL
        .into_iter()
        .map(|m| (m, 1))
        .chain((2..=o.seeds).map(|s| (Method::Global, s)));
    for (method, seed) in cases {
        eprintln!("{method} seed {seed} (budget {}) ...", budget(method));
        let t = run(&design, method, budget(method), seed)?;
        eprintln!(
            "  {} evaluations in {:.1} s, best PL {:?}",
            t.result.evaluations,
            t.total.as_secs_f64(),
            best_pl(&t.result)
        );
        runs.push(((method, seed), t));
    }
    let best = runs
        .iter()
        .filter_map(|(_, t)| best_pl(&t.result))
        .fold(f64::NEG_INFINITY, f64::max);
    if !best.is_finite() {
        bail!("no method found a feasible design");
    }
    let target = (1.0 - REL) * best;

    let mut out = String::new();
    let _ = writeln!(
        out,
        "Hawkmoth benchmark, min_lift_n = 0.02 N, {} power, variables k_α, k_φ, amplitude; numerics: {} strips, {} steps per cycle{}. Best PL found by any run below: **{best:.5} N/W**; target {target:.5} N/W (within 1 %). Machine: 2 cores, shared (load average {load_before} at the start).\n",
        o.power,
        numerics.strips,
        numerics.steps_per_cycle,
        match (o.quick, o.small) {
            (true, _) => " (`--quick`)",
            (false, true) => " (`--small`)",
            (false, false) => " (the file's)",
        },
    );
    let _ = writeln!(
        out,
        "| method | seed | budget | evaluations | stop | basins | best PL (N/W) | evaluations to 1 % | wall time to 1 % (s) | total wall time (s) |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|");
    let mut hits = Vec::new();
    for ((method, seed), t) in &runs {
        let hit = first_within(&t.result, target);
        let time = hit.and_then(|i| t.at.get(i - 1));
        let _ = writeln!(
            out,
            "| {method} | {seed} | {} | {} | {} | {} | {} | {} | {} | {:.1} |",
            budget(*method),
            t.result.evaluations,
            t.result.stop_reason,
            t.result.basins_explored,
            best_pl(&t.result).map_or("—".to_string(), |f| format!("{f:.5}")),
            hit.map_or("—".to_string(), |i| i.to_string()),
            time.map_or("—".to_string(), |d| format!("{:.1}", d.as_secs_f64())),
            t.total.as_secs_f64(),
        );
        hits.push((*method, hit));
    }
    let global_ok = runs
        .iter()
        .filter(|((m, _), _)| *m == Method::Global)
        .all(|(_, t)| first_within(&t.result, target).is_some());
    let _ = writeln!(
        out,
        "\nglobal: every seed within 1 % of the best in ≤ {} evaluations: {}.",
        budget(Method::Global),
        if global_ok { "yes" } else { "no" }
    );
    let hit_of = |m: Method| hits.iter().find(|(k, _)| *k == m).and_then(|(_, h)| *h);
    let verdict = match (hit_of(Method::Surrogate), hit_of(Method::Pso)) {
        (Some(s), Some(p)) => format!(
            "surrogate: {s} evaluations, pso: {p} ({:.1}× as many); goal (≤ 60 and 10× fewer than pso) {}",
            p as f64 / s as f64,
            if s <= 60 && 10 * s <= p { "met" } else { "not met" }
        ),
        (Some(s), None) => format!(
            "surrogate: {s} evaluations; pso did not get within 1 % in {} evaluations",
            budget(Method::Pso)
        ),
        (None, _) => "surrogate did not get within 1 % in its budget: goal not met".to_string(),
    };
    let _ = writeln!(out, "\n{verdict}.\n");
    print!("{out}");

    eprintln!("pso speedup ({SPEEDUP_BUDGET} evaluations on 1 and 2 threads) ...");
    let speedup_start = out.len();
    let one = pso_on(&design, 1)?;
    let two = pso_on(&design, 2)?;
    let _ = writeln!(
        out,
        "PSO parallel speedup ({SPEEDUP_BUDGET} evaluations, swarm of 15 evaluated as one batch per iteration, rayon pool of N threads):\n\n| threads | wall time (s) | speedup |\n|---|---|---|\n| 1 | {:.1} | 1.00 |\n| 2 | {:.1} | {:.2} |\n\nLoad average at the end: {}. The speedup means something only on an otherwise idle machine (load average ≲ 1).",
        one.as_secs_f64(),
        two.as_secs_f64(),
        one.as_secs_f64() / two.as_secs_f64(),
        load_average()
    );
    print!("{}", &out[speedup_start..]);
    let args: Vec<String> = std::env::args().skip(1).collect();
    let doc = format!(
        "# Optimize benchmark\n\nGenerated by `cargo run --release --example optimize_benchmark{}`.\n\n{out}",
        if args.is_empty() { String::new() } else { format!(" -- {}", args.join(" ")) }
    );
    std::fs::write(&o.out, doc).with_context(|| format!("cannot write {}", o.out))?;
    Ok(())
}
