use std::process::ExitCode;

use clap::Parser;
use flapopt::cli::{run, Cli};

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: anyhow::Result<()> = run(&cli, &mut std::io::stdout().lock()).map_err(Into::into);
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
