//! Problem files, overrides, and the JSON/CSV/plot outputs.

pub mod fields;
#[cfg(test)]
mod fixtures;
pub mod format;
pub mod gradient;
pub mod front;
pub mod history;
pub mod journal;
pub mod map_plot;
pub mod opt_report;
pub mod output;
pub mod plot;
pub mod problem;
pub mod sweep_merge;
pub mod sweep_problem;
pub mod sweep_table;
pub mod timeseries_plot;
pub mod vehicle;

pub use problem::{parse_overrides, Override, ProblemError, ProblemFile};
