//! `flapopt simulate`.

use std::io::Write;

use clap::Args;

use super::{CliError, Format, ProblemArgs};
use crate::output::{create_out_dir, to_json};
use crate::plot::timeseries::write_timeseries_pngs;
use crate::report::simulate::{simulate_text, write_simulate_outputs, SimulateReport};
use crate::simulate::simulate;

#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// With --out: also draw the final cycle as PNGs (angles, deformation, lift, power).
    #[arg(long)]
    pub plot: bool,
}

pub(super) fn run(args: &SimulateArgs, stdout: &mut dyn Write) -> Result<(), CliError> {
    let plot = args.plot;
    let args = &args.problem;
    if plot && args.out.is_none() {
        return Err(CliError::Usage(
            "--plot needs --out DIR (the pictures are files)".to_string(),
        ));
    }
    let problem = args.load()?;
    // Fail on an unusable output directory before spending the simulation.
    if let Some(dir) = &args.out {
        create_out_dir(dir)?;
    }
    let result = simulate(&problem.params)?;
    let written = match &args.out {
        Some(dir) => {
            let mut files = write_simulate_outputs(dir, &result, &problem.params)?;
            if plot {
                files.extend(write_timeseries_pngs(
                    dir,
                    &result.final_cycle,
                    &args.short_name(),
                )?);
            }
            files
        }
        None => Vec::new(),
    };
    let report = match args.format {
        Format::Json => to_json(&SimulateReport::new(&result, &problem.params))?,
        Format::Text => {
            let mut text = simulate_text(&args.origin(), &result);
            for path in written {
                text.push_str(&format!("  wrote {}\n", path.display()));
            }
            text
        }
    };
    stdout.write_all(report.as_bytes())?;
    Ok(())
}
