//! `flapopt simulate`.

use std::io::Write;

use clap::Args;

use super::{CliError, Format, ProblemArgs};
use crate::design::gradient::{check_gradient, simulate_with_gradient, CHECK_STEPS};
use crate::output::{create_out_dir, to_json};
use crate::plot::timeseries::write_timeseries_pngs;
use crate::report::gradient::{check_text, gradient_text, GradientReport};
use crate::report::simulate::{simulate_text, write_simulate_outputs, SimulateReport};
use crate::simulate::simulate;

#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// With --out: also draw the final cycle as PNGs (angles, deformation, lift, power).
    #[arg(long)]
    pub plot: bool,
    /// Also report the exact derivatives of the cycle means, PL and the peaks in
    /// k_alpha, k_phi, amplitude and frequency at the periodic orbit.
    #[arg(long)]
    pub gradient: bool,
    /// Check those derivatives: each beside central differences of simulate at
    /// relative steps 1e-3, 1e-4, 1e-5 (24 more simulations).
    #[arg(long)]
    pub check_gradient: bool,
}

pub(super) fn run(args: &SimulateArgs, stdout: &mut dyn Write) -> Result<(), CliError> {
    let (plot, gradient, check) = (args.plot, args.gradient, args.check_gradient);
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
    let differentiate = gradient || check;
    let (result, derivative) = if differentiate {
        let (r, g, rows) = if check {
            check_gradient(&problem.params, &[], &CHECK_STEPS)?
        } else {
            let (r, g) = simulate_with_gradient(&problem.params, &[])?;
            (r, g, Vec::new())
        };
        (r, Some((g, rows)))
    } else {
        (simulate(&problem.params)?, None)
    };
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
        Format::Json => {
            let report = SimulateReport::new(&result, &problem.params);
            match &derivative {
                Some((g, rows)) => {
                    let rows = check.then_some(rows.as_slice());
                    to_json(&GradientReport::new(report, g, rows))?
                }
                None => to_json(&report)?,
            }
        }
        Format::Text => {
            let mut text = simulate_text(&args.origin(), &result);
            if let Some((g, rows)) = &derivative {
                text.push_str(&gradient_text(g));
                if check {
                    text.push_str(&check_text(rows));
                }
            }
            for path in written {
                text.push_str(&format!("  wrote {}\n", path.display()));
            }
            text
        }
    };
    stdout.write_all(report.as_bytes())?;
    Ok(())
}
