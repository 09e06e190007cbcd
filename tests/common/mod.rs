//! Running the `flapopt` binary from integration tests.
#![allow(dead_code)] // each test binary uses a subset

use std::path::PathBuf;
use std::process::Command;

/// Exit status, stdout and stderr of one run.
pub struct Run {
    pub success: bool,
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

pub fn flapopt(args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_flapopt"))
        .args(args)
        .output()
        .expect("the flapopt binary runs");
    Run {
        success: out.status.success(),
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Small numerics for runs that test the plumbing, not the physics.
pub const SMALL: [&str; 4] = [
    "--set",
    "numerics.strips=10",
    "--set",
    "numerics.steps_per_cycle=100",
];

/// Run `flapopt` with `args`, which must succeed.
pub fn run_ok(args: &[&str]) -> Run {
    let run = flapopt(args);
    assert!(run.success, "{args:?}: {}", run.stderr);
    run
}

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flapopt-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

/// The shipped problem file `name`.
pub fn problem_path(name: &str) -> String {
    format!("{}/problems/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The benchmark file's text.
pub fn benchmark_text() -> String {
    std::fs::read_to_string(problem_path("hawkmoth_benchmark.toml")).expect("benchmark file")
}

/// A small two-lift PSO front; append the budget.
pub const SMALL_FRONT: [&str; 6] = [
    "front",
    "--min-lift",
    "0.015..0.02:2",
    "--method",
    "pso",
    "--budget",
];
