//! Problems with known answers, shared by tests, benches and examples. They
//! are the shipped problem files (embedded), so there is one source of truth.

use crate::io::problem::{ProblemFile, BEETLE_VALIDATION, HAWKMOTH_BENCHMARK};
use crate::params::Params;

fn embedded(text: &str, name: &str) -> Params {
    match ProblemFile::from_toml(text, name, &[]) {
        Ok(p) => p.params,
        Err(e) => panic!("shipped problem {name} does not load: {e}"),
    }
}

/// The hawkmoth-like benchmark of MODEL.md §6 (compliant thorax), with the
/// readings of the doubtful printed values used by the shipped problem file.
pub fn hawkmoth() -> Params {
    embedded(HAWKMOTH_BENCHMARK, "problems/hawkmoth_benchmark.toml")
}

/// The rhinoceros-beetle validation case of MODEL.md §6.
pub fn beetle() -> Params {
    embedded(BEETLE_VALIDATION, "problems/beetle_validation.toml")
}
