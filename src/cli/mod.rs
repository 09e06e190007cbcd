//! The `flapopt` command line: argument definitions and the commands.

mod control;
mod front;
mod init;
mod merge;
mod optimize;
pub mod progress;
mod simulate;
mod sweep;

pub use front::FrontArgs;
pub use init::InitArgs;
pub use merge::MergeArgs;
pub use optimize::OptimizeArgs;
pub use simulate::SimulateArgs;
pub use sweep::SweepArgs;

use std::io::Write;
use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::design::DesignError;
use crate::output::OutputError;
use crate::problem::sweep::SweepError;
use crate::problem::DEFAULT_ORIGIN;
use crate::problem::{parse_overrides, ProblemError, ProblemFile};
use crate::simulate::SimError;

/// Spring design for flexible flapping wings.
#[derive(Debug, Parser)]
#[command(
    name = "flapopt",
    version,
    about,
    after_help = "Exit codes: 0 success, 2 bad input (problem file, --set, flags, a --resume with other inputs), 1 run failure (no simulation result, unwritable output), 130 stopped by Ctrl-C (finished evaluations kept; the message says how to resume)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// clap's parser for a number whose allowed values are `rule` (checked later
/// with the other values): text that is no such number gets the rule in its
/// error too, e.g. `invalid value '1.5' for '--budget <N>': must be an
/// integer >= 1 (simulations)`.
fn number<T: std::str::FromStr>(
    rule: &'static str,
) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static {
    move |s: &str| s.trim().parse().map_err(|_| format!("must be {rule}"))
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one problem to its periodic steady state and report the cycle means.
    Simulate(SimulateArgs),
    /// Optimise the springs: maximise lift per power under the problem's [optimize] section.
    Optimize(OptimizeArgs),
    /// Simulate every point of a 1-D or 2-D grid over design variables or problem fields.
    Sweep(SweepArgs),
    /// Join the shards of a sweep (`sweep --shard I/N`) into one.
    Merge(MergeArgs),
    /// The lift-constrained efficiency front: best lift per power against the
    /// required lift, for the problem's thorax and the rigid one.
    Front(FrontArgs),
    /// Write a commented problem file to start from: the benchmark, or with
    /// --vehicle a vehicle skeleton with every assumption marked.
    Init(InitArgs),
}

/// What every command takes: the problem, overrides, and where results go.
#[derive(Debug, Args)]
pub struct ProblemArgs {
    /// Problem file (TOML); the built-in hawkmoth benchmark when omitted.
    pub problem: Option<PathBuf>,
    /// Override one value before validation, e.g. --set wing.span_m=0.05 (repeatable).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub set: Vec<String>,
    /// Output format on stdout.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Also write the result files into this directory (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A short human summary.
    Text,
    /// One JSON object.
    Json,
}

/// Why a command failed (printed as one `error: ...` line).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Problem(#[from] ProblemError),
    #[error("simulation failed: {0}")]
    Simulation(#[from] SimError),
    #[error("design gradient: {0}")]
    Gradient(#[from] crate::design::GradientError),
    #[error("{origin}: {error}")]
    Design { origin: String, error: DesignError },
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error("optimizer: {0}")]
    Optimizer(#[from] crate::optimize::OptError),
    #[error(transparent)]
    Grid(#[from] crate::study::GridError),
    #[error(transparent)]
    Sweep(#[from] SweepError),
    #[error(transparent)]
    Merge(#[from] crate::table::merge::MergeError),
    #[error(transparent)]
    Resume(#[from] crate::table::journal::ResumeError),
    /// Stopped by Ctrl-C, with what was kept and how to continue.
    #[error("interrupted: {kept}; continue with: {resume}")]
    Interrupted { kept: String, resume: String },
    /// A missing or contradictory argument.
    #[error("{0}")]
    Usage(String),
    #[error("cannot write to stdout: {0}")]
    Stdout(#[from] std::io::Error),
}

/// Exit code of a run that stopped on bad input (a problem file, an
/// override, a flag or a setting the user can fix); clap uses the same code
/// for malformed command lines.
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit code of a run that failed while running (a simulation without a
/// result, a file that could not be written).
pub const EXIT_RUN_FAILURE: u8 = 1;

impl CliError {
    /// [`EXIT_BAD_INPUT`] or [`EXIT_RUN_FAILURE`].
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Problem(_)
            | CliError::Design { .. }
            | CliError::Grid(_)
            | CliError::Sweep(SweepError::Axis { .. })
            | CliError::Merge(_)
            | CliError::Usage(_)
            | CliError::Resume(_)
            | CliError::Output(OutputError::CreateDir { .. }) => EXIT_BAD_INPUT,
            CliError::Interrupted { .. } => control::EXIT_INTERRUPTED,
            CliError::Sweep(_) => EXIT_RUN_FAILURE,
            CliError::Optimizer(crate::optimize::OptError::Solver(_)) => EXIT_RUN_FAILURE,
            CliError::Optimizer(_) => EXIT_BAD_INPUT,
            CliError::Simulation(_)
            | CliError::Gradient(_)
            | CliError::Output(_)
            | CliError::Stdout(_) => EXIT_RUN_FAILURE,
        }
    }
}

impl ProblemArgs {
    /// How the problem is named in messages.
    pub fn origin(&self) -> String {
        self.problem
            .as_ref()
            .map_or_else(|| DEFAULT_ORIGIN.to_string(), |p| p.display().to_string())
    }

    /// The problem's file name (or `hawkmoth_benchmark.toml`), for picture titles.
    pub fn short_name(&self) -> String {
        self.problem
            .as_ref()
            .and_then(|p| p.file_name())
            .map_or_else(
                || "hawkmoth_benchmark.toml".to_string(),
                |n| n.to_string_lossy().into_owned(),
            )
    }

    /// Load the problem with its overrides.
    pub fn load(&self) -> Result<ProblemFile, ProblemError> {
        ProblemFile::load(self.problem.as_deref(), &parse_overrides(&self.set)?)
    }
}

/// Run the parsed command, writing its report to `stdout`.
pub fn run(cli: &Cli, stdout: &mut dyn Write) -> Result<(), CliError> {
    match &cli.command {
        Command::Simulate(args) => simulate::run(args, stdout),
        Command::Optimize(args) => optimize::run(args, stdout),
        Command::Sweep(args) => sweep::run(args, stdout),
        Command::Merge(args) => merge::run(args, stdout),
        Command::Front(args) => front::run(args, stdout),
        Command::Init(args) => init::run(args, stdout),
    }
}
