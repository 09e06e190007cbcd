//! Reports of a run, for people and for programs: the text summaries on
//! stdout and the `summary.json` files of `simulate` and `optimize`, with
//! the vehicle's view of a design and the design gradient's tables.

#[cfg(test)]
pub(crate) mod fixtures;
pub mod gradient;
pub mod optimize;
pub mod simulate;
pub mod vehicle;
