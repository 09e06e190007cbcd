//! Problem files, overrides, and the JSON/CSV/plot outputs.

pub mod fields;
pub mod history;
pub mod opt_report;
pub mod opt_run;
pub mod output;
pub mod plot;
pub mod problem;

pub use opt_run::{OptRecord, OptRun};
pub use problem::{parse_overrides, Override, ProblemError, ProblemFile};
