//! Problem files: the one place that turns a problem file (and `--set`
//! overrides) into a model's parameters, its design problem and its vehicle,
//! and the problem of each point of a sweep.

pub mod fields;
pub mod file;
mod error;
mod keys;
mod overrides;
pub mod sweep;

pub use error::ProblemError;
pub use file::{ProblemFile, BEETLE_VALIDATION, DEFAULT_ORIGIN, HAWKMOTH_BENCHMARK};
pub use overrides::{parse_overrides, Override};
