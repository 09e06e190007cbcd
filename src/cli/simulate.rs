//! `flapopt simulate`.

use std::io::Write;

use super::{CliError, Format, ProblemArgs};
use crate::io::output::{
    create_out_dir, simulate_text, to_json, write_simulate_outputs, SimulateReport,
};
use crate::simulate::simulate;

pub(super) fn run(args: &ProblemArgs, stdout: &mut dyn Write) -> Result<(), CliError> {
    let problem = args.load()?;
    // Fail on an unusable output directory before spending the simulation.
    if let Some(dir) = &args.out {
        create_out_dir(dir)?;
    }
    let result = simulate(&problem.params)?;
    let written = match &args.out {
        Some(dir) => write_simulate_outputs(dir, &result, &problem.params)?,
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
