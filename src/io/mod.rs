//! Problem files, overrides, and the JSON/CSV/plot outputs.

pub mod fields;
pub mod output;
pub mod problem;

pub use problem::{parse_overrides, Override, ProblemError, ProblemFile};
