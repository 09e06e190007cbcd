//! What the long-running commands (`optimize`, `sweep`, `front`) share:
//! `--threads`, `--resume`, and stopping on Ctrl-C with a resume hint.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

use clap::Args;
use serde_json::Value;

use super::CliError;
use crate::output::create_out_dir;
use crate::table::journal::{Journal, Stamp};

/// `--threads` and `--resume`.
#[derive(Debug, Args)]
pub struct Control {
    /// Worker threads (default: one per core); the results are the same,
    /// bit for bit, on any number.
    #[arg(long, value_name = "N", value_parser = super::number::<usize>(THREADS_RULE))]
    pub threads: Option<usize>,
    /// Continue the run recorded in --out DIR: reuse every finished
    /// evaluation there and compute only the rest (refused when DIR was run
    /// with another problem or other arguments). Without it, --out DIR
    /// starts afresh.
    #[arg(long, requires = "out")]
    pub resume: bool,
}

/// The most worker threads `--threads` accepts.
const MAX_THREADS: usize = 1024;
/// What `--threads` accepts, in words.
const THREADS_RULE: &str = "an integer in [1, 1024]";

/// Exit code of a run stopped by Ctrl-C (128 + SIGINT).
pub const EXIT_INTERRUPTED: u8 = 130;

impl Control {
    /// The checked thread count (default: one per core).
    pub fn threads(&self) -> Result<usize, CliError> {
        match self.threads {
            Some(n) if !(1..=MAX_THREADS).contains(&n) => Err(CliError::Usage(format!(
                "--threads {n}: must be {THREADS_RULE}"
            ))),
            Some(n) => Ok(n),
            None => Ok(rayon::current_num_threads()),
        }
    }

    /// A pool of `threads` workers, for `pool.install`.
    pub fn pool(threads: usize) -> Result<rayon::ThreadPool, CliError> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| {
                CliError::Sweep(
                    crate::study::ThreadsError {
                        threads,
                        reason: e.to_string(),
                    }
                    .into(),
                )
            })
    }
}

/// The output directory of an `optimize` or `front` run: its stamp and
/// its journal of evaluations (see `table::journal`).
pub struct RunDir {
    pub dir: PathBuf,
    stamp: Stamp,
    pub journal: Journal,
}

impl RunDir {
    /// Create `dir`, check or write its stamp (`resume`), open its journal,
    /// and let Ctrl-C stop the run cleanly.
    pub fn begin(
        dir: &Path,
        command: &str,
        fingerprint: Value,
        resume: bool,
    ) -> Result<RunDir, CliError> {
        let stamp = begin_stamp(dir, command, fingerprint, resume)?;
        let journal = Journal::open(dir, stamp.1)?;
        if stamp.1 {
            eprintln!(
                "resuming: {} evaluations recorded in {}",
                journal.recorded(),
                dir.display()
            );
        }
        Ok(RunDir {
            dir: dir.to_path_buf(),
            stamp: stamp.0,
            journal,
        })
    }

    /// Record in the stamp how the run ended: `reused` evaluations taken
    /// from the directory, and those computed (journaled) by this run.
    pub fn finish(self, finished: bool, reused: usize) -> Result<(), CliError> {
        let computed = self.journal.appended();
        Ok(self.stamp.finish(&self.dir, finished, reused, computed)?)
    }
}

/// Create `dir` and check or write its stamp (see [`Stamp::begin`]);
/// from then on Ctrl-C stops the run cleanly.
pub fn begin_stamp(
    dir: &Path,
    command: &str,
    fingerprint: Value,
    resume: bool,
) -> Result<(Stamp, bool), CliError> {
    create_out_dir(dir)?;
    let (stamp, resuming) = Stamp::begin(dir, command, fingerprint, resume)?;
    if resume && !resuming {
        eprintln!(
            "note: {} holds no run to resume: starting afresh",
            dir.display()
        );
    }
    catch_ctrl_c();
    Ok((stamp, resuming))
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static HANDLER: Once = Once::new();

/// From now on, Ctrl-C sets [`interrupted`] (the run stops after the
/// evaluations in flight); a second Ctrl-C ends the process at once.
pub fn catch_ctrl_c() {
    HANDLER.call_once(|| {
        let installed = ctrlc::set_handler(|| {
            if INTERRUPTED.swap(true, Ordering::SeqCst) {
                std::process::exit(i32::from(EXIT_INTERRUPTED));
            }
            eprintln!(
                "\ninterrupted: finishing the evaluations in flight (Ctrl-C again to stop at once)"
            );
        });
        if let Err(e) = installed {
            eprintln!("note: Ctrl-C will not stop cleanly ({e})");
        }
    });
}

/// True once Ctrl-C was pressed.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// The error of an interrupted run: what was kept, and the command line
/// that continues it (this one with `--resume`).
pub fn interruption(kept: String) -> CliError {
    let mut args: Vec<String> = std::env::args().map(|a| shell_word(&a)).collect();
    if !args.iter().any(|a| a == "--resume") {
        args.push("--resume".to_string());
    }
    CliError::Interrupted {
        kept,
        resume: args.join(" "),
    }
}

/// `word` quoted for a POSIX shell when it needs it.
fn shell_word(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if plain {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resume_lines_quote_what_a_shell_would_split() {
        assert_eq!(shell_word("--set"), "--set");
        assert_eq!(shell_word("numerics.strips=12"), "numerics.strips=12");
        assert_eq!(shell_word("a b"), "'a b'");
        assert_eq!(shell_word("it's"), "'it'\\''s'");
        assert_eq!(shell_word(""), "''");
    }

    #[test]
    fn the_threads_rule_states_the_checked_range() {
        assert_eq!(THREADS_RULE, format!("an integer in [1, {MAX_THREADS}]"));
    }
}
