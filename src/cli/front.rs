//! `flapopt front`: the lift-constrained efficiency front, for the
//! problem's thorax and (when that is compliant) the rigid thorax beside it.
//!
//! The required lifts are visited from the highest down; each optimisation
//! starts at the optimum of the next higher lift. That optimum is feasible
//! at every lower lift (only the lift constraint changes, and its lift
//! exceeds the lower requirement), so when a (local) optimisation ends
//! below it, the neighbour's design is kept instead: the best PL found is
//! then non-increasing in the required lift by construction, and the row
//! says which lift's optimisation found it.

use std::io::Write;

use clap::Args;
use serde::Serialize;
use serde_json::json;

use super::control::{interrupted, interruption, Control, RunDir};
use super::optimize::{run_logged, settings, RunArgs};
use super::progress::Progress;
use super::{CliError, Format, ProblemArgs};
use crate::design::{DesignVariable, PowerMeasure, RunChoice};
use crate::optimize::StopReason;
use crate::output::{to_json, write_text, VERSION};
use crate::params::ThoraxModel;
use crate::plot::front::write_front_png;
use crate::problem::{parse_overrides, ProblemFile};
use crate::table::front::{front_text, write_front_csv, FrontRow};
use crate::table::journal::Journal;

#[derive(Debug, Args)]
pub struct FrontArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// Required mean lifts per wing in N: A..B:N, N ≥ 2 evenly spaced values from A to B.
    #[arg(long, value_name = "A..B:N")]
    pub min_lift: String,
    /// One optimisation per lift and thorax, each with these choices.
    #[command(flatten)]
    pub run: RunArgs,
    #[command(flatten)]
    pub control: Control,
}

/// `A..B:N` as N evenly spaced values from A to B (A > 0, B > A, N ≥ 2).
pub fn parse_lift_range(text: &str) -> Result<Vec<f64>, String> {
    let bad = |why: &str| format!("--min-lift {text}: {why}");
    let (range, n) = text
        .split_once(':')
        .ok_or_else(|| bad("expected A..B:N, e.g. 0.01..0.03:5"))?;
    let (a, b) = range
        .split_once("..")
        .ok_or_else(|| bad("expected A..B:N, e.g. 0.01..0.03:5"))?;
    let num = |s: &str, what: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(&format!("{what} `{s}` is not a finite number")))
    };
    let (a, b) = (num(a, "A")?, num(b, "B")?);
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| bad(&format!("N `{n}` is not an integer")))?;
    if a <= 0.0 {
        return Err(bad("A must be > 0 (a lift in N)"));
    }
    if b <= a {
        return Err(bad("B must be > A"));
    }
    if !(2..=1000).contains(&n) {
        return Err(bad("N must be an integer in [2, 1000]"));
    }
    // Rounded to 12 significant digits, so that round lifts stay round
    // (0.025, not 0.024999999999999998) in the CSV.
    let last = (n - 1) as f64;
    Ok((0..n)
        .map(|i| {
            let v = a + (b - a) * i as f64 / last;
            format!("{v:.11e}").parse().unwrap_or(v)
        })
        .collect())
}

/// `front --format json` and `summary.json`.
#[derive(Debug, Serialize)]
struct FrontReport<'a> {
    power: PowerMeasure,
    settings: &'a RunChoice,
    rows: &'a [FrontRow],
    problem: &'a ProblemFile,
    /// The seed of every optimisation (the default when none was given).
    seed: u64,
    /// Worker threads the run used (the results do not depend on them).
    threads: usize,
    version: &'static str,
}

/// The best point one optimisation at one lift produced.
#[derive(Clone)]
struct Found {
    x: Vec<f64>,
    row: FrontRow,
}

pub(super) fn run(args: &FrontArgs, stdout: &mut dyn Write) -> Result<(), CliError> {
    let lifts = parse_lift_range(&args.min_lift).map_err(CliError::Usage)?;
    let own = args.problem.load()?;
    let in_problem = |error| CliError::Design {
        origin: args.problem.origin(),
        error,
    };
    // Check the setup once (and fail before any simulation).
    let columns: Vec<DesignVariable> = own
        .design(Some(lifts[0]))
        .map_err(in_problem)?
        .variables()
        .iter()
        .map(|(v, _)| *v)
        .collect();
    let choice =
        RunChoice::resolve(own.optimize.as_ref(), &args.run.choice()).map_err(in_problem)?;
    let threads = args.control.threads()?;
    let run_dir = match &args.problem.out {
        Some(dir) => {
            let fingerprint = json!({"problem": &own, "min_lift_n": &lifts, "choice": &choice});
            Some(RunDir::begin(
                dir,
                "front",
                fingerprint,
                args.control.resume,
            )?)
        }
        None => None,
    };
    let mut thoraxes = vec![(own.params.thorax.model, own.clone())];
    if own.params.thorax.model == ThoraxModel::Compliant {
        let mut sets = args.problem.set.clone();
        sets.push("thorax.model=rigid".to_string());
        let rigid = ProblemFile::load(args.problem.problem.as_deref(), &parse_overrides(&sets)?)?;
        thoraxes.push((ThoraxModel::Rigid, rigid));
    }
    let first = settings(&own.design(Some(lifts[0])).map_err(in_problem)?, &choice)?;
    let per_run = first.budget;
    let progress = Progress::new(
        Some(per_run * lifts.len() * thoraxes.len()),
        args.problem.format == Format::Text,
    );
    let mut rows = Vec::new();
    let mut tally = Tally::default();
    let journal = run_dir.as_ref().map(|d| &d.journal);
    let pool = Control::pool(threads)?;
    for (thorax, problem) in &thoraxes {
        let context = Context {
            lifts: &lifts,
            choice: &choice,
            progress: &progress,
            journal,
            in_problem: &in_problem,
        };
        rows.extend(pool.install(|| front_of(*thorax, problem, &context, &mut tally))?);
        if tally.stopped {
            break;
        }
    }
    progress.finish();

    let report = FrontReport {
        power: own
            .optimize
            .as_ref()
            .map_or_else(PowerMeasure::default, |o| o.power),
        settings: &choice,
        rows: &rows,
        problem: &own,
        seed: first.seed,
        threads,
        version: VERSION,
    };
    let mut written = Vec::new();
    if let Some(dir) = &args.problem.out {
        let csv = dir.join("front.csv");
        write_front_csv(&csv, &columns, &rows)?;
        let png = dir.join("front.png");
        write_front_png(
            &png,
            &rows,
            &format!(
                "{}: lift-constrained efficiency front",
                args.problem.short_name()
            ),
        )?;
        let summary = dir.join("summary.json");
        write_text(&summary, &to_json(&report)?)?;
        written.extend([csv, png, summary]);
    }
    if let Some(d) = run_dir {
        let dir = d.dir.display().to_string();
        let computed = d.journal.appended();
        d.finish(!tally.stopped, tally.reused)?;
        if tally.stopped {
            return Err(interruption(format!(
                "{} finished rows and every evaluation kept in {dir}",
                rows.len()
            )));
        }
        if tally.reused > 0 {
            eprintln!(
                "resumed: {} evaluations reused, {computed} computed",
                tally.reused
            );
        }
    }
    let text = match args.problem.format {
        Format::Json => to_json(&report)?,
        Format::Text => {
            let mut t = format!(
                "flapopt {VERSION} front: {} ({} lifts × {} thorax{}, {} per optimisation)\n",
                args.problem.origin(),
                lifts.len(),
                thoraxes.len(),
                if thoraxes.len() == 1 { "" } else { "es" },
                choice.method.map_or_else(
                    || format!("default method, budget {per_run}"),
                    |m| format!("{m}, budget {per_run}")
                ),
            );
            t.push_str(&front_text(&rows));
            for path in written {
                t.push_str(&format!("  wrote {}\n", path.display()));
            }
            t
        }
    };
    stdout.write_all(text.as_bytes())?;
    Ok(())
}

/// What every optimisation of a front shares.
struct Context<'a> {
    lifts: &'a [f64],
    choice: &'a RunChoice,
    progress: &'a Progress,
    journal: Option<&'a Journal>,
    in_problem: &'a (dyn Fn(crate::design::DesignError) -> CliError + Sync),
}

/// Evaluations reused so far, and whether Ctrl-C stopped the front.
#[derive(Default)]
struct Tally {
    reused: usize,
    stopped: bool,
}

/// The front of one thorax: rows in ascending required lift (on Ctrl-C,
/// the rows of the finished optimisations).
fn front_of(
    thorax: ThoraxModel,
    problem: &ProblemFile,
    cx: &Context<'_>,
    tally: &mut Tally,
) -> Result<Vec<FrontRow>, CliError> {
    let (lifts, in_problem) = (cx.lifts, cx.in_problem);
    let mut rows = Vec::with_capacity(lifts.len());
    // The previous (higher-lift) optimum: start point, and fallback design.
    let mut neighbour: Option<Found> = None;
    let mut start: Option<Vec<f64>> = None;
    for (i, &lift) in lifts.iter().enumerate().rev() {
        let design = problem.design(Some(lift)).map_err(in_problem)?;
        if i + 1 == lifts.len() {
            for notice in design.notices() {
                eprintln!("{notice}");
            }
        }
        let mut s = settings(&design, cx.choice)?;
        if start.is_some() {
            s.start = start.clone();
        }
        let id = format!("{thorax:?}@{lift}");
        let run = run_logged(
            &design,
            &s,
            cx.progress,
            None,
            cx.journal.map(|j| (j, &*id)),
        )?;
        tally.reused += run.reused;
        if interrupted() && run.stop_reason == StopReason::Interrupted {
            tally.stopped = true;
            break;
        }
        let shown = run.best_record().or(run.least_violation_record());
        let mut found = shown.map(|rec| {
            let result = design.result_at(&rec.x);
            Found {
                x: rec.x.clone(),
                row: FrontRow {
                    thorax,
                    min_lift_n: lift,
                    variables: design
                        .variables()
                        .iter()
                        .map(|(v, _)| *v)
                        .zip(design.to_physical(&rec.x))
                        .collect(),
                    mean_lift_n: result.as_ref().map(|r| r.mean_lift_n),
                    mean_power_w: result.as_ref().map(|r| r.mean_power_w),
                    lift_per_power_n_per_w: rec.objective(),
                    evaluations: run.evaluations,
                    feasible: rec.is_feasible(),
                    design_from_min_lift_n: lift,
                },
            }
        });
        // The neighbour's feasible optimum, if better than this optimisation's.
        if let Some(n) = neighbour.as_ref().filter(|n| n.row.feasible) {
            let own_pl = found
                .as_ref()
                .filter(|f| f.row.feasible)
                .and_then(|f| f.row.lift_per_power_n_per_w);
            if own_pl.is_none_or(|pl| n.row.lift_per_power_n_per_w.is_some_and(|npl| npl > pl)) {
                found = Some(Found {
                    x: n.x.clone(),
                    row: FrontRow {
                        min_lift_n: lift,
                        evaluations: run.evaluations,
                        ..n.row.clone()
                    },
                });
            }
        }
        let row = match found {
            Some(f) => {
                start = Some(f.x.clone());
                neighbour = Some(f.clone());
                f.row
            }
            None => FrontRow {
                thorax,
                min_lift_n: lift,
                variables: Vec::new(),
                mean_lift_n: None,
                mean_power_w: None,
                lift_per_power_n_per_w: None,
                evaluations: run.evaluations,
                feasible: false,
                design_from_min_lift_n: lift,
            },
        };
        rows.push(row);
    }
    rows.reverse();
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lift_ranges() {
        let v = parse_lift_range("0.01..0.03:3").unwrap();
        assert_eq!(v.len(), 3);
        assert_eq!(v, [0.01, 0.02, 0.03]);
        assert_eq!(parse_lift_range("0.01..0.03:5").unwrap()[3], 0.025);
        for (text, needle) in [
            ("0.01..0.03:1", "N must be an integer in [2, 1000]"),
            ("0.03..0.01:3", "B must be > A"),
            ("0..0.01:3", "A must be > 0"),
            ("0.01-0.03:3", "expected A..B:N"),
            ("0.01..0.03", "expected A..B:N"),
            ("0.01..x:3", "B `x` is not a finite number"),
            ("0.01..0.03:2.5", "N `2.5` is not an integer"),
        ] {
            let e = parse_lift_range(text).unwrap_err();
            assert!(e.contains(needle), "{text}: {e}");
            assert!(e.starts_with(&format!("--min-lift {text}: ")), "{e}");
        }
    }
}
