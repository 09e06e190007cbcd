//! `flapopt init`: write a commented problem file to start from, the
//! benchmark or a vehicle skeleton.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;

use super::CliError;
use crate::output::{write_text, OutputError};
use crate::problem::{HAWKMOTH_BENCHMARK, VEHICLE_TEMPLATE};

#[derive(Debug, Args)]
pub struct InitArgs {
    /// Where to write the problem file (TOML).
    pub file: PathBuf,
    /// Write a vehicle skeleton (wings, mass, lift requirement, stroke, wing
    /// planform and material, every assumption marked) instead of the benchmark.
    #[arg(long)]
    pub vehicle: bool,
    /// Overwrite FILE if it exists.
    #[arg(long)]
    pub force: bool,
}

pub(super) fn run(args: &InitArgs, stdout: &mut dyn Write) -> Result<(), CliError> {
    let (text, what) = if args.vehicle {
        (
            VEHICLE_TEMPLATE,
            "a vehicle skeleton (replace every value marked \"assumed\")",
        )
    } else {
        (HAWKMOTH_BENCHMARK, "the hawkmoth benchmark")
    };
    let path = &args.file;
    if !args.force && std::fs::symlink_metadata(path).is_ok() {
        return Err(CliError::Usage(format!(
            "{} already exists; pass --force to overwrite it",
            path.display()
        )));
    }
    if path.is_dir() {
        return Err(CliError::Usage(format!(
            "{} is a directory; give the problem file's name",
            path.display()
        )));
    }
    write_text(path, text).map_err(|e| match e {
        // The temporary file beside FILE is an implementation detail: name FILE.
        OutputError::Write { reason, .. } => OutputError::write(path, reason),
        e => e,
    })?;
    let p = path.display();
    writeln!(
        stdout,
        "wrote {p}: {what}\nnext: flapopt simulate {p}, then flapopt optimize {p}"
    )?;
    Ok(())
}
