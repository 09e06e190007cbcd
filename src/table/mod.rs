//! Tables of results, as CSV files and as stdout tables (`timeseries.csv`,
//! `history.csv`, `front.csv`, `sweep.csv`), and what `--resume` and
//! `flapopt merge` read back: the run stamp, the journal of evaluations and
//! the sweep's shards.

pub mod front;
pub mod history;
pub mod journal;
pub mod merge;
pub mod sweep;
pub mod timeseries;
