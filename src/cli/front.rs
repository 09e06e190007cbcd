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
//!
//! Which method runs where:
//!
//! - With `--method M`, M runs at every lift, with the whole budget.
//! - Without it, the problem's method (`optimize.method`, default global)
//!   runs at the highest and at the lowest lift. Where the problem gives
//!   an exact gradient at the first feasible optimum
//!   ([`ConstrainedProblem::gradient`]; the wing design problem does
//!   wherever its orbit derivative exists), every lift between them with a
//!   feasible neighbour *steps*: the gradient method `sqp` from the
//!   neighbour's optimum, with at most [`STEP_BUDGET`] simulations
//!   (never more than the budget). Then
//!   the way up: from the lowest lift's own optimum, `sqp` steps up (each
//!   from the last one's optimum) for as long as each beats the way down
//!   at its lift by more than [`UPWARD_GAIN`], following a basin that only
//!   the lower lifts reach (the best design can change basin along the
//!   front, where no local step follows it). Without a gradient the
//!   problem's method runs at every lift, as with `--method`.
//!
//! Each row names its method, and its evaluations and budget sum the
//! lift's optimisations (two where the way up passed it).
use std::io::Write;

use clap::Args;
use serde::Serialize;
use serde_json::json;

use super::control::{interrupted, interruption, Control, RunDir};
use super::optimize::{run_logged, settings, RunArgs};
use super::progress::Progress;
use super::{CliError, Format, ProblemArgs};
use crate::design::{DesignVariable, PowerMeasure, RunChoice, WingDesign};
use crate::optimize::{ConstrainedProblem, Method, Record, Settings, StopReason};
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

/// The budget of a stepped lift (method `sqp` from the neighbour's
/// optimum). Measured with 40 allowed on the fronts of the benchmark
/// (0.01..0.03:5, steps of 17–50 % in lift) and the RoboBee (2e-4..6e-4:5),
/// both thoraxes: a step came within 0.01 % of its final PL in 1–26
/// simulations (docs/optimizers.md, *sqp: measurements*).
pub const STEP_BUDGET: usize = 30;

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
    // Without --method, the lifts between the highest and the lowest step
    // with sqp where the problem gives gradients (the bar's length assumes
    // it does, and no way up).
    let stepping = args.run.method.is_none();
    let step = if stepping {
        per_run.min(STEP_BUDGET)
    } else {
        per_run
    };
    let per_thorax = 2 * per_run + step * (lifts.len() - 2);
    let progress = Progress::new(
        Some(per_thorax * thoraxes.len()),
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
            stepping,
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
            let methods = match stepping {
                true => format!(
                    "{}, budget {per_run}, at the highest and the lowest lift; sqp, budget {step}, stepping between them where the problem gives gradients",
                    first.method
                ),
                false => format!("{}, budget {per_run}, per optimisation", first.method),
            };
            let mut t = format!(
                "flapopt {VERSION} front: {} ({} lifts × {} thorax{}; {methods})\n",
                args.problem.origin(),
                lifts.len(),
                thoraxes.len(),
                if thoraxes.len() == 1 { "" } else { "es" },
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
    /// Whether lower lifts may step (no `--method`).
    stepping: bool,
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
    let last = lifts.len() - 1;
    let mut rows: Vec<Option<Found>> = vec![None; lifts.len()];
    // The budget of a stepped lift, once the first feasible optimum (of
    // the problem's method) has shown that the problem gives gradients.
    let mut step_budget: Option<usize> = None;
    // Down: the problem's method at the highest lift, steps below it, the
    // problem's method again at the lowest.
    for i in (0..=last).rev() {
        let design = problem.design(Some(lifts[i])).map_err(in_problem)?;
        if i == last {
            for notice in design.notices() {
                eprintln!("{notice}");
            }
        }
        let neighbour = rows.get(i + 1).cloned().flatten();
        let mut s = settings(&design, cx.choice)?;
        if let Some(n) = neighbour.as_ref().filter(|n| !n.x.is_empty()) {
            s.start = Some(n.x.clone());
            if let (Some(budget), true, true) = (step_budget, n.row.feasible, i > 0) {
                s.method = Method::Sqp;
                s.budget = budget;
            }
        }
        let id = format!("{thorax:?}@{}", lifts[i]);
        let Some(mut found) = optimise(&design, &s, cx, tally, &id, (thorax, lifts[i]))? else {
            return Ok(finished(rows));
        };
        if step_budget.is_none() && cx.stepping && gives_gradient(&design, &found) {
            step_budget = Some(STEP_BUDGET.min(s.budget));
        }
        if let Some(n) = &neighbour {
            inherit(&mut found, n);
        }
        rows[i] = Some(found);
    }
    // Up, while a step from the lowest lift's optimum beats the way down
    // (another basin): each step from the previous one's optimum.
    if let Some(budget) = step_budget {
        let mut from = rows[0]
            .clone()
            .filter(|f| f.row.feasible && f.row.design_from_min_lift_n == lifts[0]);
        for i in 1..last {
            let Some(start) = from.take() else { break };
            let design = problem.design(Some(lifts[i])).map_err(in_problem)?;
            let mut s = settings(&design, cx.choice)?;
            (s.method, s.budget, s.start) = (Method::Sqp, budget, Some(start.x));
            let id = format!("{thorax:?}@{}/up", lifts[i]);
            let Some(up) = optimise(&design, &s, cx, tally, &id, (thorax, lifts[i]))? else {
                return Ok(finished(rows));
            };
            let Some(down) = rows[i].as_mut() else { break };
            down.row.evaluations += up.row.evaluations;
            down.row.budget += up.row.budget;
            if up.row.feasible && better(&up.row, &down.row, UPWARD_GAIN) {
                let spent = (down.row.evaluations, down.row.budget);
                *down = up;
                (down.row.evaluations, down.row.budget) = spent;
                from = Some(down.clone());
            }
        }
    }
    // A feasible design of a higher lift is feasible at every lower one:
    // kept where it beats that lift's own.
    for i in (0..last).rev() {
        if let (Some(n), Some(r)) = (rows[i + 1].clone(), rows[i].as_mut()) {
            inherit(r, &n);
        }
    }
    Ok(finished(rows))
}

/// The design of the higher lift's row `n` in `r` where it is feasible and
/// beats `r`'s own (it is feasible at `r`'s lower lift too); `r` keeps its
/// lift and what its optimisations spent.
fn inherit(r: &mut Found, n: &Found) {
    if n.row.feasible && (!r.row.feasible || better(&n.row, &r.row, 0.0)) {
        r.x = n.x.clone();
        r.row = FrontRow {
            min_lift_n: r.row.min_lift_n,
            evaluations: r.row.evaluations,
            method: r.row.method,
            budget: r.row.budget,
            ..n.row.clone()
        };
    }
}

/// The least relative gain in PL over the way down for which the way up
/// goes on (a step into the same basin ends at the same PL to ~10⁻⁸).
const UPWARD_GAIN: f64 = 1e-4;

/// Whether `a` has a higher PL than `b` by more than the fraction `gain`.
fn better(a: &FrontRow, b: &FrontRow, gain: f64) -> bool {
    match (a.lift_per_power_n_per_w, b.lift_per_power_n_per_w) {
        (Some(pa), Some(pb)) => pa > pb * (1.0 + gain),
        (Some(_), None) => true,
        _ => false,
    }
}

/// The finished rows, in ascending required lift.
fn finished(rows: Vec<Option<Found>>) -> Vec<FrontRow> {
    rows.into_iter().flatten().map(|f| f.row).collect()
}

/// One optimisation of `thorax` at required lift `lift`: the best feasible point, else the least
/// violation (a row without a design when every simulation failed);
/// `None` when Ctrl-C stopped it.
fn optimise(
    design: &WingDesign,
    s: &Settings,
    cx: &Context<'_>,
    tally: &mut Tally,
    id: &str,
    (thorax, lift): (ThoraxModel, f64),
) -> Result<Option<Found>, CliError> {
    let run = run_logged(design, s, cx.progress, None, cx.journal.map(|j| (j, id)))?;
    tally.reused += run.reused;
    if interrupted() && run.stop_reason == StopReason::Interrupted {
        tally.stopped = true;
        return Ok(None);
    }
    let shown = run.best_record().or(run.least_violation_record());
    let result = shown.and_then(|rec| design.result_at(&rec.x));
    Ok(Some(Found {
        x: shown.map_or_else(Vec::new, |rec| rec.x.clone()),
        row: FrontRow {
            thorax,
            min_lift_n: lift,
            variables: shown.map_or_else(Vec::new, |rec| {
                design
                    .variables()
                    .iter()
                    .map(|(v, _)| *v)
                    .zip(design.to_physical(&rec.x))
                    .collect()
            }),
            mean_lift_n: result.as_ref().map(|r| r.mean_lift_n),
            mean_power_w: result.as_ref().map(|r| r.mean_power_w),
            lift_per_power_n_per_w: shown.and_then(Record::objective),
            evaluations: run.evaluations,
            method: s.method,
            budget: s.budget,
            feasible: shown.is_some_and(Record::is_feasible),
            design_from_min_lift_n: lift,
        },
    }))
}

/// Whether `design` gives an exact gradient at the feasible optimum `f`
/// (from the final cycle of its evaluation when that is among the
/// latest, else from one more simulation).
fn gives_gradient(design: &WingDesign, f: &Found) -> bool {
    f.row.feasible && matches!(design.gradient(&f.x), Some(Ok(_)))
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
