//! Evaluations each optimizer needs to reach 1e-4 relative accuracy in the
//! objective on Hock–Schittkowski problems, next to the `cobyla` crate and
//! SciPy's COBYQA reference figures.
//!
//! `cargo run --release --example optimizer_benchmark` prints a markdown
//! table and writes it to `docs/optimizer_benchmark.md`.

use std::cell::RefCell;
use std::fmt::Write as _;

use cobyla::{minimize, RhoBeg, StopTols};
use flapopt::optimize::test_problems::{all, HsProblem};
use flapopt::optimize::{optimize, Method, Settings};

/// A constraint for the `cobyla` crate.
type Constraint<'a> = Box<dyn Fn(&[f64], &mut ()) -> f64 + 'a>;

/// Relative accuracy in the objective.
const TOL: f64 = 1e-4;

/// Budget per method (also the per-method budget of the test suite).
fn budget(method: Method) -> usize {
    match method {
        Method::NelderMead => 2000,
        Method::Pso => 4000,
        Method::Surrogate => 150,
        Method::Hybrid => 300,
    }
}

/// SciPy COBYQA figures (evaluations to 1e-4 relative), from the brief.
fn cobyqa(name: &str) -> usize {
    match name {
        "HS18" => 50,
        "HS21" => 25,
        "HS24" => 33,
        "HS29" => 52,
        "HS30" => 45,
        "HS35" => 41,
        "HS65" => 66,
        _ => 0,
    }
}

/// First 1-based evaluation that is feasible and within TOL.
fn first_hit<'a>(p: &HsProblem, evals: impl Iterator<Item = (f64, bool)> + 'a) -> Option<usize> {
    evals
        .enumerate()
        .find(|(_, (f, feasible))| *feasible && p.solved(*f, TOL))
        .map(|(i, _)| i + 1)
}

fn ours(p: &HsProblem, method: Method) -> (Option<usize>, usize, String) {
    let settings = Settings {
        method,
        budget: budget(method),
        seed: 1,
        tol: 1e-8,
        start: Some(p.start.clone()),
        ..Settings::default()
    };
    match optimize(p, &settings, None) {
        Ok(r) => {
            let hit = first_hit(
                p,
                r.history
                    .iter()
                    .map(|rec| (rec.objective().unwrap_or(f64::NAN), rec.is_feasible())),
            );
            (hit, r.evaluations, r.stop_reason.to_string())
        }
        Err(e) => (None, 0, e.to_string()),
    }
}

fn cobyla_run(p: &HsProblem) -> (Option<usize>, usize) {
    // Record (objective to maximise, feasible) per objective call.
    let log = RefCell::new(Vec::new());
    let objective = |x: &[f64], _: &mut ()| {
        let f = (p.f)(x);
        let feasible = (p.g)(x).iter().all(|&g| g >= 0.0);
        log.borrow_mut().push((-f, feasible));
        f
    };
    let m = (p.g)(&p.x_star).len();
    // The crate's convention: constraints c(x) ≥ 0 at the solution, as ours.
    let cons: Vec<Constraint> = (0..m)
        .map(|i| Box::new(move |x: &[f64], _: &mut ()| (p.g)(x)[i]) as Box<_>)
        .collect();
    let bounds: Vec<(f64, f64)> = p
        .lower
        .iter()
        .copied()
        .zip(p.upper.iter().copied())
        .collect();
    let tols = StopTols {
        ftol_rel: 1e-12,
        ..StopTols::default()
    };
    let _ = minimize(
        objective,
        &p.start,
        &bounds,
        &cons,
        (),
        2000,
        RhoBeg::All(0.5),
        Some(tols),
    );
    let log = log.into_inner();
    (first_hit(p, log.iter().copied()), log.len())
}

fn cell(hit: Option<usize>) -> String {
    hit.map_or("—".to_string(), |n| n.to_string())
}

fn main() {
    let methods = Method::ALL;
    let mut table = String::new();
    let _ = writeln!(
        table,
        "Evaluations to reach |f − f*| ≤ 1e-4·|f*| at a feasible point (first such evaluation in the history; — = not within the budget).\n"
    );
    let _ = writeln!(
        table,
        "Budgets: nelder-mead {}, pso {}, surrogate {}, hybrid {}; cobyla crate 2000 (rhobeg 0.5). Start points and boxes: `flapopt::optimize::test_problems`. PSO seed 1.\n",
        budget(Method::NelderMead),
        budget(Method::Pso),
        budget(Method::Surrogate),
        budget(Method::Hybrid)
    );
    let _ = writeln!(
        table,
        "| problem | n | m | nelder-mead | pso | surrogate | hybrid | cobyla crate | SciPy COBYQA |"
    );
    let _ = writeln!(table, "|---|---|---|---|---|---|---|---|---|");
    let mut stops = String::new();
    for p in all() {
        let mut row = format!(
            "| {} | {} | {} |",
            p.name,
            p.lower.len(),
            (p.g)(&p.x_star).len()
        );
        let mut st = format!("- {}:", p.name);
        for &m in &methods {
            let (hit, used, stop) = ours(&p, m);
            let _ = write!(row, " {} |", cell(hit));
            let _ = write!(st, " {m} {used} evals ({stop});");
        }
        let (hit, used) = cobyla_run(&p);
        let _ = write!(row, " {} | {} |", cell(hit), cobyqa(p.name));
        let _ = write!(st, " cobyla {used} evals.");
        let _ = writeln!(table, "{row}");
        let _ = writeln!(stops, "{st}");
    }
    let _ = writeln!(
        table,
        "\nWhole runs (evaluations used, stop reason):\n\n{stops}"
    );
    print!("{table}");
    let doc = format!("# Optimizer benchmark (Hock–Schittkowski)\n\nGenerated by `cargo run --release --example optimizer_benchmark`.\n\n{table}");
    if let Err(e) = std::fs::write("docs/optimizer_benchmark.md", doc) {
        eprintln!("could not write docs/optimizer_benchmark.md: {e}");
    }
}
