//! `flapopt sweep`: one simulation per grid point, in parallel, streamed
//! to `sweep.csv` (or printed as a table), with maps or line plots.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

use clap::Args;
use csv::StringRecord;
use serde_json::json;

use super::control::{begin_stamp, interrupted, interruption, Control};
use super::progress::Progress;
use super::{CliError, Format, ProblemArgs};
use crate::output::{to_json, OutputError, VERSION};
use crate::plot::map::write_sweep_plots;
use crate::problem::sweep::Sweep;
use crate::study::{Axis, Grid, Shard};
use crate::table::merge::{SweepDescriptor, TABLE};
use crate::table::sweep::{sweep_header, sweep_json, sweep_row, sweep_text, SweepCsv, SweepTable};

#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// First axis: a design variable (k_alpha_nm_per_rad, k_phi_nm_per_rad,
    /// amplitude_deg, frequency_hz) or a problem field (wing.youngs_modulus_pa)
    /// from MIN to MAX in N points, evenly or on a log scale.
    #[arg(long = "x", value_name = "VAR=MIN..MAX:N[:log]")]
    pub x: Option<String>,
    /// Second axis, for a map (same form as --x).
    #[arg(long = "y", value_name = "VAR=MIN..MAX:N[:log]")]
    pub y: Option<String>,
    /// Compute only shard I of N (I from 0 to N-1), for job arrays; join
    /// the shards with `flapopt merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    #[command(flatten)]
    pub control: Control,
}

/// Why the workers stopped early.
enum Stop {
    Output(OutputError),
    Interrupted,
}

pub(super) fn run(args: &SweepArgs, stdout: &mut dyn Write) -> Result<(), CliError> {
    let x = match (&args.x, &args.y) {
        (Some(x), _) => Axis::parse("--x", x)?,
        (None, Some(_)) => return Err(CliError::Usage("--y needs --x (the first axis)".into())),
        (None, None) => return Err(CliError::Usage(
            "sweep needs --x VAR=MIN..MAX:N[:log] (e.g. --x k_alpha_nm_per_rad=1e-4..3e-3:8:log)"
                .into(),
        )),
    };
    let y = args
        .y
        .as_deref()
        .map(|y| Axis::parse("--y", y))
        .transpose()?;
    let shard = args.shard.as_deref().map(str::parse::<Shard>).transpose()?;
    let threads = args.control.threads()?;
    let problem = args.problem.load()?;
    let sweep = Sweep::new(
        problem,
        &args.problem.origin(),
        Grid::new(x, y)?,
        shard.unwrap_or(Shard::ALL),
    )?;

    let started = Instant::now();
    let visible = std::io::stderr().is_terminal();
    let axes = &sweep.grid.axes;
    let (table, written) = match &args.problem.out {
        Some(dir) => {
            let descriptor = SweepDescriptor::new(&sweep, shard, Some(threads))?;
            let (stamp, resuming) =
                begin_stamp(dir, "sweep", descriptor.fingerprint(), args.control.resume)?;
            let mut written = vec![descriptor.write(dir)?];
            let (csv, done) = if resuming {
                SweepCsv::resume(&dir.join(TABLE), axes, sweep.indices())?
            } else {
                (
                    SweepCsv::create(&dir.join(TABLE), axes)?,
                    Default::default(),
                )
            };
            if resuming {
                eprintln!(
                    "resuming: {} points recorded in {}",
                    done.len(),
                    dir.display()
                );
            }
            let progress = Progress::points(sweep.indices().len() - done.len(), visible);
            let outcome = sweep.run_skipping(threads, &|i| done.contains(&i), &|p| {
                progress.point(p.outcome.is_err());
                csv.append(&p).map_err(Stop::Output)?;
                if interrupted() {
                    Err(Stop::Interrupted)
                } else {
                    Ok(())
                }
            });
            progress.finish();
            let stopped = match outcome? {
                Ok(()) => false,
                Err(Stop::Interrupted) => true,
                Err(Stop::Output(e)) => return Err(e.into()),
            };
            let table = csv.finish()?;
            let computed = table.rows.len() - done.len();
            stamp.finish(dir, !stopped, done.len(), computed)?;
            if stopped {
                return Err(interruption(format!(
                    "{} of {} points kept in {}",
                    table.rows.len(),
                    sweep.indices().len(),
                    dir.display()
                )));
            }
            if resuming {
                eprintln!("resumed: {} points reused, {computed} computed", done.len());
            }
            written.push(dir.join(TABLE));
            // A shard holds part of the grid: merge draws the pictures.
            if shard.is_none_or(|s| s.count == 1) {
                written.extend(write_sweep_plots(dir, axes, sweep.min_lift_n(), &table)?);
            }
            (table, written)
        }
        None => {
            let progress = Progress::points(sweep.indices().len(), visible);
            let rows = Mutex::new(Vec::new());
            let outcome = sweep.run(threads, &|p| {
                progress.point(p.outcome.is_err());
                rows.lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .push(StringRecord::from(sweep_row(&p)));
                Ok::<(), std::convert::Infallible>(())
            });
            progress.finish();
            outcome?.unwrap_or_else(|never| match never {});
            let rows = rows.into_inner().unwrap_or_else(|e| e.into_inner());
            (SweepTable::new(sweep_header(axes), rows), Vec::new())
        }
    };
    let what = match shard {
        Some(s) => {
            let own = s.points(sweep.grid.points());
            format!(
                "shard {}/{} (points {}..{} of {})",
                s.index,
                s.count,
                own.start,
                own.end,
                sweep.grid.points()
            )
        }
        None => format!("{} points", sweep.grid.points()),
    };
    let title = format!(
        "flapopt {VERSION} sweep: {}, {what}, {} failed, {:.1} s on {threads} thread{}",
        sweep.origin,
        table.failed(),
        started.elapsed().as_secs_f64(),
        if threads == 1 { "" } else { "s" },
    );
    report(
        stdout,
        args.problem.format,
        &title,
        axes,
        &table,
        &written,
        started,
    )
}

/// Print a sweep's (or merge's) result: the table when nothing was written,
/// else a summary with the files.
pub(super) fn report(
    stdout: &mut dyn Write,
    format: Format,
    title: &str,
    axes: &[Axis],
    table: &SweepTable,
    written: &[PathBuf],
    started: Instant,
) -> Result<(), CliError> {
    let text = match (format, written.is_empty()) {
        (Format::Json, true) => to_json(&sweep_json(table))?,
        (Format::Json, false) => to_json(&json!({
            "points": table.rows.len(),
            "failed": table.failed(),
            "seconds": started.elapsed().as_secs_f64(),
            "files": written,
            "version": VERSION,
        }))?,
        (Format::Text, true) => format!("{title}\n{}", sweep_text(axes, table)),
        (Format::Text, false) => {
            let mut t = format!("{title}\n");
            for path in written {
                t.push_str(&format!("  wrote {}\n", path.display()));
            }
            t
        }
    };
    stdout.write_all(text.as_bytes())?;
    Ok(())
}
