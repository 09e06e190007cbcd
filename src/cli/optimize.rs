//! `flapopt optimize`: the wing design study of a problem's `[optimize]`.

use std::io::Write;
use std::ops::ControlFlow;
use std::sync::Mutex;

use clap::Args;
use serde_json::json;

use super::control::{interrupted, interruption, Control, RunDir};
use super::{CliError, Format, ProblemArgs};
use crate::design::{RunChoice, WingDesign, BUDGET_RULE, SEED_RULE};
use crate::optimize::{Method, OptResult, Record, Runner, Settings, StopReason};
use crate::output::{to_json, OutputError};
use crate::plot::timeseries::write_timeseries_pngs;
use crate::report::optimize::{optimize_text, write_optimize_outputs, OptimizeReport, SeedsReport};
use crate::report::vehicle::VehicleReport;
use crate::simulate::simulate;
use crate::table::history::HistoryLog;
use crate::table::journal::Journal;
use crate::table::timeseries::{timeseries_columns, write_columns_csv};

use super::progress::Progress;

/// What `--min-lift` allows.
const MIN_LIFT_RULE: &str = "a finite number > 0 (N)";
/// What `--seeds` allows.
const SEEDS_RULE: &str = "an integer in [1, 1000]";

#[derive(Debug, Args)]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// Minimum mean lift L̄ in N; replaces the file's lift constraint.
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          value_parser = super::number::<f64>(MIN_LIFT_RULE))]
    pub min_lift: Option<f64>,
    /// Run the optimisation N times, with seeds S, S+1, …, S+N−1 (S: --seed
    /// or the file's), each with the whole budget; report the best answer
    /// and how many of the N agree with it (within 1 % in PL).
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          value_parser = super::number::<usize>(SEEDS_RULE))]
    pub seeds: Option<usize>,
    #[command(flatten)]
    pub run: RunArgs,
    #[command(flatten)]
    pub control: Control,
}

/// The optimizer choices of `optimize` and `front`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Optimizer (default: the file's `optimize.method`).
    #[arg(long, value_name = "M", value_parser = method_parser())]
    pub method: Option<Method>,
    /// Maximum number of simulations (of each optimisation).
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          value_parser = super::number::<usize>(BUDGET_RULE))]
    pub budget: Option<usize>,
    /// Random seed of the stochastic optimizers.
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          value_parser = super::number::<u64>(SEED_RULE))]
    pub seed: Option<u64>,
}

/// clap's parser of `--method`: the names of [`Method::ALL`] (listed in
/// `--help` and in the error for any other name).
fn method_parser() -> impl clap::builder::TypedValueParser<Value = Method> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(Method::ALL.map(Method::name))
        .map(|name| name.parse::<Method>().expect("a listed method name parses"))
}

impl RunArgs {
    /// As a [`RunChoice`] (before the file's values fill the gaps).
    pub fn choice(&self) -> RunChoice {
        RunChoice {
            method: self.method,
            budget: self.budget,
            seed: self.seed,
        }
    }
}

pub(super) fn run(args: &OptimizeArgs, stdout: &mut dyn Write) -> Result<(), CliError> {
    let problem = args.problem.load()?;
    let in_problem = |error| CliError::Design {
        origin: args.problem.origin(),
        error,
    };
    let design = problem.design(args.min_lift).map_err(in_problem)?;
    for notice in design.notices() {
        eprintln!("{notice}");
    }
    let choice =
        RunChoice::resolve(problem.optimize.as_ref(), &args.run.choice()).map_err(in_problem)?;
    let settings = settings(&design, &choice)?;
    let seeds = seed_list(settings.seed, args.seeds)?;
    let count = seeds.len();
    let threads = args.control.threads()?;
    // With --out, every finished evaluation goes to the journal (for
    // --resume) and to history.csv at once; history.csv is rewritten whole
    // at the end.
    let (run_dir, log) = match &args.problem.out {
        Some(dir) => {
            let mut fingerprint = json!({
                "problem": &problem,
                "min_lift_n": args.min_lift,
                "settings": &settings,
            });
            if count > 1 {
                fingerprint["seeds"] = json!(count);
            }
            let run_dir = RunDir::begin(dir, "optimize", fingerprint, args.control.resume)?;
            // Several seeds: history.csv is the reported seed's, written at
            // the end; the journal keeps every seed's evaluations.
            let log = match count {
                1 => Some(HistoryLog::create(&dir.join("history.csv"), &design)?),
                _ => None,
            };
            (Some(run_dir), log)
        }
        None => (None, None),
    };
    let progress = Progress::new(
        Some(settings.budget.saturating_mul(count)),
        args.problem.format == Format::Text,
    );
    let runs = run_seeds(
        &design,
        &settings,
        &seeds,
        threads,
        &progress,
        log.as_ref(),
        run_dir.as_ref().map(|d| &d.journal),
    );
    progress.finish();
    let mut runs = runs?;
    let (seeds_report, best) = SeedsReport::new(&design, &runs);
    // Stopped by Ctrl-C: keep what is done, skip the extra simulations.
    let stopped = interrupted()
        && runs
            .iter()
            .any(|(_, r)| r.stop_reason == StopReason::Interrupted);
    let reused: usize = runs.iter().map(|(_, r)| r.reused).sum();
    let computed: usize = runs.iter().map(|(_, r)| r.evaluations).sum::<usize>() - reused;
    let (seed, run) = runs.swap_remove(best);
    let mut report = OptimizeReport::new(&design, &run, &choice, &problem, design.constraints());
    report.seed = seed;
    report.threads = threads;
    if count > 1 {
        report.seeds = Some(seeds_report);
    }
    if !stopped {
        report = Control::pool(threads)?.install(|| report.with_sensitivity(&design, &run));
    }
    // The reported point again, for its final cycle (the design problem
    // keeps no time histories): the vehicle figures and the plots need it.
    let shown = run
        .best
        .or(run.least_violation)
        .and_then(|i| run.history.get(i))
        .filter(|_| !stopped);
    let shown = match shown {
        Some(rec) if problem.vehicle.is_some() || args.problem.out.is_some() => {
            let params = design.params_at(&rec.x);
            let sim = simulate(&params)?;
            Some((params, sim, rec.is_feasible()))
        }
        _ => None,
    };
    if let (Some(v), Some((params, sim, feasible))) = (&problem.vehicle, &shown) {
        report.vehicle = VehicleReport::new(v, params, sim, design.power(), *feasible);
    }
    let written = match &args.problem.out {
        Some(dir) => {
            let mut files = write_optimize_outputs(dir, &design, &run, &report)?;
            if let Some((_, sim, feasible)) = &shown {
                let csv = dir.join("timeseries.csv");
                write_columns_csv(&csv, &timeseries_columns(&sim.final_cycle))?;
                files.push(csv);
                let label = if *feasible {
                    "best design"
                } else {
                    "least violation"
                };
                let title = format!("{}, {label}", args.problem.short_name());
                files.extend(write_timeseries_pngs(dir, &sim.final_cycle, &title)?);
            }
            files
        }
        None => Vec::new(),
    };
    if let Some(d) = run_dir {
        let dir = d.dir.display().to_string();
        let kept = d.journal.recorded() + d.journal.appended();
        d.finish(!stopped, reused)?;
        if stopped {
            return Err(interruption(format!(
                "{kept} evaluations kept in {dir} (summary.json of seed {seed}'s first {} written)",
                run.evaluations
            )));
        }
        if reused > 0 {
            eprintln!("resumed: {reused} evaluations reused, {computed} computed");
        }
    }
    let text = match args.problem.format {
        Format::Json => to_json(&report)?,
        Format::Text => {
            let mut text = optimize_text(&args.problem.origin(), &report);
            for path in written {
                text.push_str(&format!("  wrote {}\n", path.display()));
            }
            text
        }
    };
    stdout.write_all(text.as_bytes())?;
    Ok(())
}

/// The seeds of `--seeds count` from `first` (one without it).
fn seed_list(first: u64, count: Option<usize>) -> Result<Vec<u64>, CliError> {
    let count = count.unwrap_or(1);
    if !(1..=1000).contains(&count) {
        return Err(CliError::Usage(format!(
            "--seeds = {count}: must be {SEEDS_RULE}"
        )));
    }
    let seeds: Vec<u64> = (0..count as u64)
        .map_while(|k| first.checked_add(k))
        .collect();
    if seeds.len() < count {
        return Err(CliError::Usage(format!(
            "--seeds = {count}: seeds from --seed = {first} would pass {}; use a smaller --seed",
            u64::MAX
        )));
    }
    Ok(seeds)
}

/// One optimisation per seed, in turn, each with the whole budget, until
/// the last or a Ctrl-C; each seed's evaluations go to the journal under
/// their own id ("" for a single seed, as before `--seeds`).
fn run_seeds(
    design: &WingDesign,
    settings: &Settings,
    seeds: &[u64],
    threads: usize,
    progress: &Progress,
    log: Option<&HistoryLog<'_>>,
    journal: Option<&Journal>,
) -> Result<Vec<(u64, OptResult)>, CliError> {
    let mut runs = Vec::with_capacity(seeds.len());
    for &seed in seeds {
        let id = match seeds.len() {
            1 => String::new(),
            _ => format!("seed {seed}"),
        };
        let settings = Settings {
            seed,
            ..settings.clone()
        };
        let run = Control::pool(threads)?.install(|| {
            run_logged(
                design,
                &settings,
                progress,
                log,
                journal.map(|j| (j, id.as_str())),
            )
        })?;
        let cut = run.stop_reason == StopReason::Interrupted;
        runs.push((seed, run));
        if cut {
            break;
        }
    }
    Ok(runs)
}

/// The optimizer settings of `choice`, starting at the design's start point.
pub(super) fn settings(design: &WingDesign, choice: &RunChoice) -> Result<Settings, CliError> {
    Ok(choice.settings(design))
}

/// Run the optimizer of `settings` on the design problem (in the current
/// rayon pool), counting each finished evaluation on `progress`, appending
/// it to `log` and to the journal (as optimisation `id`, whose recorded
/// evaluations are reused), and stopping on Ctrl-C.
pub(super) fn run_logged(
    design: &WingDesign,
    settings: &Settings,
    progress: &Progress,
    log: Option<&HistoryLog<'_>>,
    journal: Option<(&Journal, &str)>,
) -> Result<OptResult, CliError> {
    let failure = Mutex::new(None);
    let keep = |written: Result<(), OutputError>| {
        if let Err(e) = written {
            failure
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .get_or_insert(e);
        }
    };
    let on_record = |r: &Record| {
        if let Some((j, id)) = journal {
            keep(j.append(id, r, design.result_at(&r.x).as_ref()));
        }
        if let Some(l) = log {
            keep(l.append(&r.x, &r.outcome));
        }
        progress.record_evaluation(r);
        if interrupted() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let mut runner = Runner::new(design, settings)?.observe(&on_record);
    if let Some((j, id)) = journal {
        runner = runner.replay(j.replay(id, design));
    }
    let result = runner.run();
    let r = result?;
    if let Some(e) = failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e.into());
    }
    Ok(r)
}
