//! `flapopt merge`: join the shards of a sweep into the whole, with its
//! pictures.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use super::sweep::report;
use super::{CliError, Format};
use crate::output::{create_out_dir, VERSION};
use crate::plot::map::write_sweep_plots;
use crate::table::merge::{merge_shards, TABLE};

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Shard directories written by `flapopt sweep --shard I/N --out DIR`.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Where the merged sweep.json, sweep.csv and pictures go.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Output format on stdout.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

pub(super) fn run(args: &MergeArgs, stdout: &mut dyn Write) -> Result<(), CliError> {
    let started = Instant::now();
    // Everything is checked before anything is written.
    let merged = merge_shards(&args.dirs)?;
    create_out_dir(&args.out)?;
    let d = &merged.descriptor;
    let mut written = vec![d.write(&args.out)?];
    let csv = args.out.join(TABLE);
    merged.table.write_atomic(&csv)?;
    written.push(csv);
    written.extend(write_sweep_plots(
        &args.out,
        &d.axes,
        d.min_lift_n,
        &merged.table,
    )?);
    let title = format!(
        "flapopt {VERSION} merge: {} shard{} of {}, {} points, {} failed",
        args.dirs.len(),
        if args.dirs.len() == 1 { "" } else { "s" },
        d.origin,
        d.points,
        merged.table.failed()
    );
    report(
        stdout,
        args.format,
        &title,
        &d.axes,
        &merged.table,
        &written,
        started,
    )
}
